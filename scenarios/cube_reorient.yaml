# DDHand cube re-orientation (most likely the "cube re-orientation" keyframes of the paper's Fig. 6;
# docs/tasks.md): the reference task ddhand_push_reorient in our format. Lengths in cm.
format: hidex/1
name: cube_reorient
description: Tip a cube 90 degrees about y on the table with the DDHand.
units: cm

object:
  shape: {box: {size: [2, 2, 2]}}
  surface_points:
    file: assets/box_xz_grid.csv
    coordinates: unit_shape
  weight: [0, 0, -0.1, 0, 0, 0]
  inertia: {diagonal: [0.1, 0.1, 0.1, 0.0167, 0.0167, 0.0167]}

environment:
  - {name: table, box: {size: [20, 20, 0.2]}, pose: [0, 0, -0.1, 0, 0, 0, 1]}   # top at 0

friction: {environment: 0.4, robot: 0.7}
dynamics: quasistatic

robot:
  ddhand:
    hand_pose: [0, 0, 8.6, 0, 0, 0, 1]
    finger_type: horizontal
    scale: 100
    relocation_distance: 0.8
    calibration_location: [-1, 0, 1]
    default_locations: [[-2.5, 0, 2], [2.5, 0, 2]]

start: [0, 0, 0.99999, 0, 0, 0, 1]
goal: {pose: [0.1, 0, 0.99999, 0, 0.7071, 0, 0.7071], tolerance: 0.174}   # +90° about y

planner:
  seed: 1
  refine_enabled: true
  refine_distance: 0.05
  transition_pruning: false
  grasp_measure_length: -1
  max_finger_force: 1.0   # N: the DDHand execution presses with at most 1 N (hardware grip limit)
  level_1_reward: CMGLevel1Reward
  level_2_reward: CMGLevel2Reward
  level_2_sampler: env
  rrt:
    max_samples: 50
    goal_bias: 0.8
    extend_translation: 0.5
    extend_rotation_deg: 120
    weight_translation: 1
    weight_rotation: 1
    search_with_manipulator_config: false
    sampling: {position_lower: [-1, 0, 0], position_upper: [1, 0, 1.5], so3: true, axis: [0, 1, 0]}
  mcts:
    max_time: 5
    l1_first_iterations: 10
    l1_iterations: 1
    l2_first_iterations: 10
    l2_iterations: 1
    final_l2_first_iterations: 20
    final_l2_iterations: 5
