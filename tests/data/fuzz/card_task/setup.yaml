# A reference-style task folder for the fuzz tests (tests/test_fuzz_inputs.py): a card on a table,
# the reference's pick_card keys and values, with its own small points file.
box_object:
  shape: [2, 2, 0.5]
  contact_file: "assets/cube_points.csv"   # unit-cube points, scaled by shape
  negate_contact_normal: false

maximum_surface_contact_points: 20

environment:
  block_1:
    dimension: [4, 4, 0.2]
    location: [0, 0, -0.0999]

characteristic_length: 1
robot_object_friction_coefficient: 0.7
environment_object_friction_coefficient: 0.2
task_dynamics: "quasistatic"
object_weight: [0, 0, -0.1, 0, 0, 0]
object_inertia:
  [ 1, 0, 0, 0, 0, 0,
    0, 1, 0, 0, 0, 0,
    0, 0, 1, 0, 0, 0,
    0, 0, 0, 0.167, 0, 0,
    0, 0, 0, 0, 0.167, 0,
    0, 0, 0, 0, 0, 0.167 ]

free_sphere_robot:
  number_of_contacts: 2
  radius: 0.15
  patch_contact: true

object_start_pose: [0, 0, 0.25, 0, 0, 0, 1]
object_goal_pose: [2.5, 0, 1.5, 0, -0.7071, 0, 0.7071]
random_seed: -1

refine_object_trajectory:
  enabled: false
  distance: 0.5
transition_pruning: false

rrt_options:
  max_samples: 50
  goal_biased_prob: 0.7
  goal_thr: 0.35
  extend_epsilon: {translation: 0.75, rotation_degree: 35}
  weight: {rotation: 0.4, translation: 1}
  sample:
    position_upper_bound: [5, 1, 0.5]
    position_lower_bound: [-1, -1, 0]
    rotation: {SO3_enabled: true, axis: [0, 0, 1]}

mcts_options:
  max_time: 5
  l1_1st_max_iterations: 5
  l1_max_iterations: 3
  l2_1st_max_iterations: 20
  l2_max_iterations: 5
  final_l2_1st_max_iterations: 50
  final_l2_max_iterations: 5

grasp_measure_charac_length: 0.25
level_1_reward: "CMGLevel1Reward"
level_2_reward: "CMGLevel2Reward"
action_probability_L2: "env"
visualize_option: "csv"
