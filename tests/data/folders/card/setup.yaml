# A test task folder in the reference planner's format: a flat box on a table, two sphere fingertips.
# Every planner option is written out (the loader tests read each back).

box_object:
  shape: [2,1,0.4]
  contact_file: "assets/edge_points.csv" # unit-cube points, scaled by the shape
  negate_contact_normal: false

maximum_surface_contact_points: 50

environment:
  block_1:
    dimension: [5,3,0.2]
    location: [0,0,-0.0999]

characteristic_length: 1

robot_object_friction_coefficient: 0.6
environment_object_friction_coefficient: 0.3

task_dynamics: "quasistatic"
object_weight: [0,0,-0.2,0,0,0]
object_inertia:
  [ 1, 0, 0, 0, 0, 0,
    0, 1, 0, 0, 0, 0,
    0, 0, 1, 0, 0, 0,
    0, 0, 0, 0.1, 0, 0,
    0, 0, 0, 0, 0.1, 0,
    0, 0, 0, 0, 0, 0.1 ]

free_sphere_robot:
  number_of_contacts: 2
  radius: 0.12
  patch_contact: true

object_start_pose: [0,0,0.2,0,0,0,1]
object_goal_pose: [2,0,1.2,0,0.7071,0,0.7071]

random_seed: -1 # the clock in the reference; our default seed 0

refine_object_trajectory:
  enabled: false
  distance: 0.4

transition_pruning: false

rrt_options:
  max_samples: 40
  goal_biased_prob: 0.6
  goal_thr: 0.3
  extend_epsilon:
    translation: 0.6
    rotation_degree: 40
  weight:
    rotation: 0.5
    translation: 1
  sample:
    position_upper_bound: [4,1,0.6]
    position_lower_bound: [-1,-1,0]
    rotation:
      SO3_enabled: true
      axis: [0,0,1]

mcts_options:
  max_time: 4
  l1_1st_max_iterations: 6
  l1_max_iterations: 2
  l2_1st_max_iterations: 15
  l2_max_iterations: 4
  final_l2_1st_max_iterations: 30
  final_l2_max_iterations: 3

grasp_measure_charac_length: 0.3

level_1_reward: "CMGLevel1Reward"
level_2_reward: "CMGLevel2Reward"
action_probability_L2: "env"

visualize_option: "csv"
