# A test task folder in the reference planner's format: a peg standing in a square hole too tight
# for a fingertip beside it (0.15 around the peg; the fingertip radius 0.18 is a clearance around
# the contact point, as the reference means it), to be lifted out. The contact file's last point
# lies 1 above the peg's top face, as in the reference's peg_out_hole.

box_object:
  shape: [1,1,2]
  contact_file: "assets/well_points.csv"
  negate_contact_normal: false
  disabled_normal_directions: [[0,0,1]]

environment:
  block_1:
    dimension: [0.5,2,2]
    location: [-0.9,0,1]
  block_2:
    dimension: [0.5,2,2]
    location: [0.9,0,1]
  block_3:
    dimension: [2,0.5,2]
    location: [0,0.9,1]
  block_4:
    dimension: [2,0.5,2]
    location: [0,-0.9,1]
  block_5:
    dimension: [5,5,0.5]
    location: [0,0,-0.2499]

characteristic_length: 1

robot_object_friction_coefficient: 0.8
environment_object_friction_coefficient: 0.1

task_dynamics: "quasistatic"
object_weight: [0,0,-0.1,0,0,0]
object_inertia:
  [ 1, 0, 0, 0, 0, 0,
    0, 1, 0, 0, 0, 0,
    0, 0, 1, 0, 0, 0,
    0, 0, 0, 0.167, 0, 0,
    0, 0, 0, 0, 0.167, 0,
    0, 0, 0, 0, 0, 0.167 ]

free_sphere_robot:
  number_of_contacts: 3
  radius: 0.18
  patch_contact: true

object_start_pose: [0,0,1,0,0,0,1]
object_goal_pose: [-0.2,-0.3,4,0,0,0,1]

random_seed: 0

refine_object_trajectory:
  enabled: true
  distance: 1.0

transition_pruning: false

rrt_options:
  max_samples: 100
  goal_biased_prob: 0.7
  goal_thr: 0.5
  extend_epsilon:
    translation: 4
    rotation_degree: 35
  weight:
    rotation: 1
    translation: 1
  sample:
    position_upper_bound: [1,1,4]
    position_lower_bound: [-1,-1,0]
    rotation:
      SO3_enabled: true
      axis: [0,0,1]

mcts_options:
  max_time: 5
  l1_1st_max_iterations: 5
  l1_max_iterations: 3
  l2_1st_max_iterations: 20
  l2_max_iterations: 5
  final_l2_1st_max_iterations: 50
  final_l2_max_iterations: 5

grasp_measure_charac_length: 1.0

level_1_reward: "CMGLevel1Reward"
level_2_reward: "CMGLevel2Reward"
action_probability_L2: "env"

visualize_option: "csv"
