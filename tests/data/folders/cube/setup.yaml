# A test task folder in the reference format: a cube rolled over by one sphere fingertip,
# quasidynamic; 150 candidate points in the file, at most 60 kept.

box_object:
  shape: [1,1,1]
  contact_file: "assets/cube_grid.csv"
  negate_contact_normal: false

maximum_surface_contact_points: 60

environment:
  block_1:
    dimension: [8,8,0.5]
    location: [0,0,-0.25]

characteristic_length: 1

robot_object_friction_coefficient: 0.8
environment_object_friction_coefficient: 0.5

task_dynamics: "quasidynamic"
object_weight: [0,0,-0.5,0,0,0]
object_inertia:
  [ 1, 0, 0, 0, 0, 0,
    0, 1, 0, 0, 0, 0,
    0, 0, 1, 0, 0, 0,
    0, 0, 0, 0.167, 0, 0,
    0, 0, 0, 0, 0.167, 0,
    0, 0, 0, 0, 0, 0.167 ]

free_sphere_robot:
  number_of_contacts: 1
  radius: 0.1
  patch_contact: false

object_start_pose: [0,0,0.5,0,0,0,1]
object_goal_pose: [0,0,0.5,0,0.7071,0,0.7071]

random_seed: 0

refine_object_trajectory:
  enabled: false
  distance: 0.1

transition_pruning: false

rrt_options:
  max_samples: 30
  goal_biased_prob: 0.8
  goal_thr: 0.2
  extend_epsilon:
    translation: 0.3
    rotation_degree: 45
  weight:
    rotation: 1
    translation: 1
  sample:
    position_upper_bound: [1,0,1]
    position_lower_bound: [-1,0,0.5]
    rotation:
      SO3_enabled: false
      axis: [0,1,0]

mcts_options:
  max_time: 5
  l1_1st_max_iterations: 5
  l1_max_iterations: 1
  l2_1st_max_iterations: 10
  l2_max_iterations: 2
  final_l2_1st_max_iterations: 15
  final_l2_max_iterations: 4

grasp_measure_charac_length: -1

level_1_reward: "CMGLevel1Reward"
level_2_reward: "CMGLevel2Reward"
action_probability_L2: "env"

visualize_option: "csv"
