# A test task folder in the reference format: a box between shelf boards, three sphere fingertips
# with workspace limits; two normal directions disabled; environment blocks listed out of order.

box_object:
  shape: [1,3,2]
  contact_file: "assets/face_centres.csv"
  negate_contact_normal: false
  disabled_normal_directions: [[0,0,1], [0,-1,0]] # inward normals: the bottom face and the +y face

maximum_surface_contact_points: 100

environment:
  block_3:
    dimension: [4,0.2,4]
    location: [0,-2,2]
  block_1:
    dimension: [10,10,1]
    location: [0,0,-0.4999]
  block_2:
    dimension: [4,0.2,4]
    location: [0,2,2]

characteristic_length: 1.5

robot_object_friction_coefficient: 0.9
environment_object_friction_coefficient: 0.15

task_dynamics: "quasistatic"
object_weight: [0,0,-1,0,0,0]
object_inertia:
  [ 1, 0, 0, 0, 0, 0,
    0, 1, 0, 0, 0, 0,
    0, 0, 1, 0, 0, 0,
    0, 0, 0, 0.2, 0, 0,
    0, 0, 0, 0, 0.2, 0,
    0, 0, 0, 0, 0, 0.2 ]

free_sphere_robot:
  number_of_contacts: 3
  radius: 0.2
  patch_contact: false
  workspace_limits:
    box_1: [-3,3,-3,3,0,5]
    box_2: [-3,3,-3,3,0,5]
    box_3: [-3,0,-3,3,0,5]

object_start_pose: [0,0,1,0,0,0,1]
object_goal_pose: [2,0,1.5,0,0,0,1]

random_seed: 5

refine_object_trajectory:
  enabled: true
  distance: 1.5

transition_pruning: true

rrt_options:
  max_samples: 60
  goal_biased_prob: 0.9
  goal_thr: 0.25
  extend_epsilon:
    translation: 1
    rotation_degree: 25
  weight:
    rotation: 1
    translation: 1
  sample:
    position_upper_bound: [3,1,3]
    position_lower_bound: [-1,-1,0.5]
    rotation:
      SO3_enabled: true
      axis: [0,0,1]

mcts_options:
  max_time: 6
  l1_1st_max_iterations: 8
  l1_max_iterations: 2
  l2_1st_max_iterations: 12
  l2_max_iterations: 3
  final_l2_1st_max_iterations: 25
  final_l2_max_iterations: 6

grasp_measure_charac_length: -1

level_1_reward: "CMGLevel1Reward"
level_2_reward: "CMGLevel2Reward"
action_probability_L2: "env"

visualize_option: "save"
