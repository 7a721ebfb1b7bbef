# A test task folder in the reference format: a DDHand lowering a peg into a hole, starting from
# given initial contacts; rotations sampled about y only, quasidynamic.

box_object:
  shape: [1,2,2.6]
  contact_file: "assets/outline.csv"
  negate_contact_normal: false

maximum_surface_contact_points: 100

environment:
  block_1:
    dimension: [1,4,2.6]
    location: [-1.05,0,1.3]
  block_2:
    dimension: [1,4,2.6]
    location: [1.05,0,1.3]
  block_3:
    dimension: [3,1,2.6]
    location: [0,1.6,1.3]
  block_4:
    dimension: [3,1,2.6]
    location: [0,-1.6,1.3]
  block_5:
    dimension: [20,20,2]
    location: [0,0,-1]

characteristic_length: 1

robot_object_friction_coefficient: 0.8
environment_object_friction_coefficient: 0.6

task_dynamics: "quasidynamic"
object_weight: [0,0,-0.1,0,0,0]
object_inertia:
  [ 0.1, 0, 0, 0, 0, 0,
    0, 0.1, 0, 0, 0, 0,
    0, 0, 0.1, 0, 0, 0,
    0, 0, 0, 0.02, 0, 0,
    0, 0, 0, 0, 0.02, 0,
    0, 0, 0, 0, 0, 0.02 ]

fixed_ddhand:
  hand_pose: [0,0,10,0,0,0,1]
  finger_type: "vertical"
  scale: 100
  initial_contact_locations:
    finger_1: [-0.5, 0, 1.0, 2, 0, 0] # the normal need not be of unit length
    finger_2: [0.5, 0, 1.0, -1, 0, 0]
  relocation_distance_to_surface: 0.6

object_start_pose: [0,0,3.2,0,0,0,1]
object_goal_pose: [0,0,1.3,0,0,0,1]

random_seed: 1

refine_object_trajectory:
  enabled: true
  distance: 0.1

transition_pruning: false

rrt_options:
  max_samples: 50
  goal_biased_prob: 0.7
  goal_thr: 0.15
  extend_epsilon:
    translation: 0.5
    rotation_degree: 30
  weight:
    rotation: 0.2
    translation: 0.5
  sample:
    position_upper_bound: [1.5,0,3.5]
    position_lower_bound: [-1.5,0,1]
    rotation:
      SO3_enabled: false
      axis: [0,1,0]

mcts_options:
  max_time: 5
  l1_1st_max_iterations: 10
  l1_max_iterations: 1
  l2_1st_max_iterations: 10
  l2_max_iterations: 1
  final_l2_1st_max_iterations: 20
  final_l2_max_iterations: 5

grasp_measure_charac_length: -1

level_1_reward: "CMGLevel1Reward"
level_2_reward: "CMGLevel2Reward"
action_probability_L2: "env"

visualize_option: "csv"
