# passage_2 (scenarios/passage_2.yaml, which extends passage_6.yaml) written in millimetres, as a
# user on a rig might: every length times 10. The pose metric is kept by characteristic_length 0.1.
format: hidex/1
name: passage_2_mm
description: passage_2 in millimetres.
units: mm

object:
  shape: {box: {size: [90, 90, 30]}}
  surface_points:
    file: ../../../scenarios/assets/box_xy_grid.csv
    coordinates: unit_shape
    disabled_normals: [[0, 0, -1], [0, 0, 1]]
  weight: [0, 0, -1, 0, 0, 0]
  inertia: {diagonal: [1, 1, 1, 16.7, 16.7, 16.7]}

environment:
  - {name: table, box: {size: [1000, 1000, 10]}, pose: [0, 0, -4.999, 0, 0, 0, 1]}

friction: {environment: 0.2, robot: 0.5}
dynamics: quasistatic

robot:
  delta_array:
    finger_radius: 7.5
    workspace_radius: 24
    workspace_height: 60
    patch_contact: true
    locations:
      - [0, -96.65, 0]
      - [86.602, -96.65, 0]

start: [43.301, -68.349, 15, 0, 0, 0, 1]
goal: {pose: [43.301, -150, 15, 0, 0, 0, 1], tolerance: 0.2}

planner:
  characteristic_length: 0.1
  edge_clearance: 1
  refine_enabled: true
  refine_distance: 1.0
  transition_pruning: false
  grasp_measure_length: 90
  level_1_reward: CMGLevel1Reward
  level_2_reward: CMGLevel2Reward
  level_2_sampler: inhand
  rrt:
    max_samples: 50
    goal_bias: 1.0
    extend_translation: 30
    extend_rotation_deg: 50
    weight_translation: 1
    weight_rotation: 1
    search_with_manipulator_config: false
    sampling: {position_lower: [30, -150, 15], position_upper: [60, -60, 15], so3: false, axis: [0, 0, 1]}
  mcts:
    max_time: 5
    l1_first_iterations: 10
    l1_iterations: 1
    l2_first_iterations: 10
    l2_iterations: 1
    final_l2_first_iterations: 20
    final_l2_iterations: 5
