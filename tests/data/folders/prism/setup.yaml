# A test task folder in the reference format: a hexagonal prism (a mesh) turned in the air by four
# sphere fingertips, each in its own workspace box; the point file's normals point outward.

mesh_object:
  mesh_file: "assets/prism.stl"
  contact_file: "assets/prism.csv"
  negate_contact_normal: true # the file's normals point out of the prism
  scale: 0.5

maximum_surface_contact_points: 100

characteristic_length: 1

robot_object_friction_coefficient: 0.7
environment_object_friction_coefficient: 0.3

task_dynamics: "quasistatic"
object_weight: [0,0,-0.1,0,0,0]
object_inertia:
  [ 1, 0, 0, 0, 0, 0,
    0, 1, 0, 0, 0, 0,
    0, 0, 1, 0, 0, 0,
    0, 0, 0, 0.1, 0, 0,
    0, 0, 0, 0, 0.1, 0,
    0, 0, 0, 0, 0, 0.1 ]

free_sphere_robot:
  number_of_contacts: 4
  radius: 0.08
  patch_contact: true
  workspace_limits:
    box_1: [-0.7, -0.2, -0.6, 0.6, -0.6, 0.6]
    box_2: [0.2, 0.7, -0.6, 0.6, -0.6, 0.6]
    box_3: [-0.6, 0.6, -0.7, -0.2, -0.6, 0.6]
    box_4: [-0.6, 0.6, 0.2, 0.7, -0.6, 0.6]

environment: # one block far below: the reference's way of "no environment"
  block_1:
    dimension: [4, 4, 0.2]
    location: [0,0,-500]

transition_pruning: false

object_start_pose: [0,0,0.1,0,0,0,1]
object_goal_pose: [0,0,0.1,0.7071,0,0,0.7071]

random_seed: 3

refine_object_trajectory:
  enabled: false
  distance: 0.1

rrt_options:
  max_samples: 80
  goal_biased_prob: 0.7
  goal_thr: 0.1
  extend_epsilon:
    translation: 0.2
    rotation_degree: 15
  weight:
    rotation: 1
    translation: 1
  sample:
    position_upper_bound: [0.1,0.1,0.2]
    position_lower_bound: [-0.1,-0.1,0]
    rotation:
      SO3_enabled: true
      axis: [0,0,1]

mcts_options:
  max_time: 5
  l1_1st_max_iterations: 10
  l1_max_iterations: 1
  l2_1st_max_iterations: 10
  l2_max_iterations: 1
  final_l2_1st_max_iterations: 20
  final_l2_max_iterations: 5

grasp_measure_charac_length: 0.5

level_1_reward: "InhandLevel1Reward"
level_2_reward: "CMGLevel2Reward"
action_probability_L2: "inhand"

visualize_option: "setup"
