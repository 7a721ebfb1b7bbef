# Delta array "planar block passing" with 6 fingers (paper §V-D2, Fig. 7): the reference task
# delta_array_tasks/passage in our format. Lengths in cm. Two columns of delta robots pinch the
# block's side faces and hand it along -y row by row; each robot reaches 2.4 cm from its axis.
format: hidex/1
name: passage_6
description: Pass a block 8 cm along a 6-robot delta array by pinching its sides and handing it over.
units: cm

object:
  shape: {box: {size: [9, 9, 3]}}
  surface_points:
    file: assets/box_xy_grid.csv     # 10 points per side face at mid-height
    coordinates: unit_shape
    disabled_normals: [[0, 0, -1], [0, 0, 1]]   # never the top or bottom face
  weight: [0, 0, -1, 0, 0, 0]
  inertia: {diagonal: [1, 1, 1, 0.167, 0.167, 0.167]}

environment:
  - {name: table, box: {size: [100, 100, 1]}, pose: [0, 0, -0.4999, 0, 0, 0, 1]}   # top at 1e-4

friction: {environment: 0.2, robot: 0.5}
dynamics: quasistatic

robot:
  delta_array:
    finger_radius: 0.75
    workspace_radius: 2.4   # the paper says 2 cm; the reference yaml uses 2.4
    workspace_height: 6
    patch_contact: true
    locations:   # bottom centre of each workspace cylinder (two columns, x = 0 and x = 8.66)
      - [0, -2.165, 0]
      - [8.6602, -2.165, 0]
      - [0, -9.665, 0]
      - [8.6602, -9.665, 0]
      - [0, -5.914, 0]
      - [8.6602, -5.914, 0]

start: [4.3301, -6.8349, 1.5, 0, 0, 0, 1]                     # straddling the two columns
goal: {pose: [4.3301, -15, 1.5, 0, 0, 0, 1], tolerance: 0.2}  # 8.17 along -y

planner:
  refine_enabled: true
  refine_distance: 1.0
  transition_pruning: false
  grasp_measure_length: 9
  level_1_reward: CMGLevel1Reward
  level_2_reward: CMGLevel2Reward
  level_2_sampler: inhand
  rrt:
    max_samples: 50
    goal_bias: 1.0
    extend_translation: 3
    extend_rotation_deg: 50
    weight_translation: 1
    weight_rotation: 1
    search_with_manipulator_config: false
    sampling: {position_lower: [3, -15, 1.5], position_upper: [6, -6, 1.5], so3: false, axis: [0, 0, 1]}
  mcts:
    max_time: 5
    l1_first_iterations: 10
    l1_iterations: 1
    l2_first_iterations: 10
    l2_iterations: 1
    final_l2_first_iterations: 20
    final_l2_iterations: 5
