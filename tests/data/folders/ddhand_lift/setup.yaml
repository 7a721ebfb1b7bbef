# A test task folder in the reference format: a DDHand lifting a box beside a block. The +x face
# (against the block) is disabled; calibration and default finger locations are given.

box_object:
  shape: [3,3,1]
  contact_file: "assets/outline.csv"
  negate_contact_normal: false
  disabled_normal_directions: [[-1,0,0]] # inward normal -x: the +x face

maximum_surface_contact_points: 100

environment:
  block_1:
    dimension: [20,20,1]
    location: [0,0,-0.5]
  block_2:
    dimension: [1.5,1.5,1.5]
    location: [0.8,0,0.75]

characteristic_length: 1

robot_object_friction_coefficient: 0.75
environment_object_friction_coefficient: 0.35
task_dynamics: "quasistatic"
object_weight: [0,0,-0.1,0,0,0]
object_inertia:
  [ 0.2, 0, 0, 0, 0, 0,
    0, 0.2, 0, 0, 0, 0,
    0, 0, 0.2, 0, 0, 0,
    0, 0, 0, 0.03, 0, 0,
    0, 0, 0, 0, 0.03, 0,
    0, 0, 0, 0, 0, 0.03 ]

fixed_ddhand:
  hand_pose: [-0.5,0,8,0,0,0,1]
  finger_type: "horizontal"
  scale: 100
  relocation_distance_to_surface: 0.7
  calibration_location: [-1.6, 0, 0.4] # an offset from the object's start pose (the reference says "world frame")
  default_locations:
    finger_1: [-1.6, 0, 0.9]
    finger_2: [1.6, 0, 0.9]

object_start_pose: [-1.5,0,0.4999,0,0,0,1]
object_goal_pose: [-0.6,0,1.6,0,0.7071,0,0.7071]

random_seed: 2

refine_object_trajectory:
  enabled: true
  distance: 0.2

transition_pruning: false

rrt_options:
  max_samples: 50
  goal_biased_prob: 0.8
  goal_thr: 0.4
  extend_epsilon:
    translation: 0.5
    rotation_degree: 90
  weight:
    rotation: 1
    translation: 1
  sample:
    position_upper_bound: [1,0,3]
    position_lower_bound: [-1.6,0,0]
    rotation:
      SO3_enabled: true
      axis: [0,1,0]
  search_with_manipulator_config: true

mcts_options:
  max_time: 5
  l1_1st_max_iterations: 10
  l1_max_iterations: 2
  l2_1st_max_iterations: 20
  l2_max_iterations: 5
  final_l2_1st_max_iterations: 20
  final_l2_max_iterations: 5

grasp_measure_charac_length: -1

level_1_reward: "CMGLevel1Reward"
level_2_reward: "CMGLevel2Reward"
action_probability_L2: "env"

visualize_option: "csv"
