# A test task folder in the reference format: six delta robots pushing a box turned a quarter turn
# about z; two fingers start on given contacts. Top and bottom faces are disabled.

box_object:
  shape: [6,2,2]
  contact_file: "assets/sides.csv"
  negate_contact_normal: false
  disabled_normal_directions: [[0,0,-1], [0,0,1]]

maximum_surface_contact_points: 100

environment:
  block_1:
    dimension: [50,50,1]
    location: [0,0,-0.4999]

characteristic_length: 1

robot_object_friction_coefficient: 0.5
environment_object_friction_coefficient: 0.25
task_dynamics: "quasistatic"
object_weight: [0,0,-1,0,0,0]
object_inertia:
  [ 1, 0, 0, 0, 0, 0,
    0, 1, 0, 0, 0, 0,
    0, 0, 1, 0, 0, 0,
    0, 0, 0, 0.167, 0, 0,
    0, 0, 0, 0, 0.167, 0,
    0, 0, 0, 0, 0, 0.167 ]

delta_array:
  finger_radius: 0.6
  workspace_radius: 2.2
  workspace_height: 5
  patch_contact: true
  locations: # the bottom of each robot's workspace cylinder
    robot_1: [-2, -3, 0]
    robot_2: [2, -3, 0]
    robot_3: [-2, 0, 0]
    robot_4: [2, 0, 0]
    robot_5: [-2, 3, 0]
    robot_6: [2, 3, 0]
  initial_contact_locations: # fingers 2 and 5 only
    finger_2: [0, -1, 0, 0, 1, 0]
    finger_5: [0, 1, 0, 0, -1, 0]

object_start_pose: [0,0,1,0,0,0.7071068,0.7071068]
object_goal_pose: [0,-4,1,0,0,0.7071068,0.7071068]

random_seed: -1

refine_object_trajectory:
  enabled: true
  distance: 1.0

transition_pruning: false

rrt_options:
  max_samples: 50
  goal_biased_prob: 1.0
  goal_thr: 0.2
  extend_epsilon:
    translation: 2
    rotation_degree: 45
  weight:
    rotation: 1.0
    translation: 1.0
  sample:
    position_upper_bound: [1, 1, 1]
    position_lower_bound: [-1, -5, 1]
    rotation:
      SO3_enabled: false
      axis: [0,0,1]
  search_with_manipulator_config: false

mcts_options:
  max_time: 5
  l1_1st_max_iterations: 10
  l1_max_iterations: 1
  l2_1st_max_iterations: 10
  l2_max_iterations: 1
  final_l2_1st_max_iterations: 20
  final_l2_max_iterations: 5

grasp_measure_charac_length: 6

level_1_reward: "CMGLevel1Reward"
level_2_reward: "CMGLevel2Reward"
action_probability_L2: "env"

visualize_option: "csv"
