# DDHand flip-and-pinch: the reference task ddhand_flip_pinch in our format (not named in the
# paper's figures; docs/tasks.md). Lengths in cm. Quasidynamic: the plate may be tossed over.
format: hidex/1
name: flip_pinch
description: Flip a flat plate 180 degrees about y in place with the DDHand and pinch it.
units: cm

object:
  shape: {box: {size: [3.4, 3.4, 1]}}
  surface_points:
    file: assets/box_xz_grid.csv
    coordinates: unit_shape
  weight: [0, 0, -0.1, 0, 0, 0]
  inertia: {diagonal: [0.1, 0.1, 0.1, 0.0167, 0.0167, 0.0167]}

environment:
  - {name: table, box: {size: [20, 20, 1]}, pose: [0, 0, -0.5, 0, 0, 0, 1]}   # top at 0

friction: {environment: 0.4, robot: 0.8}
dynamics: quasidynamic

robot:
  ddhand:
    hand_pose: [0, 0, 8.3, 0, 0, 0, 1]
    finger_type: horizontal
    scale: 100
    relocation_distance: 0.8
    calibration_location: [-1.7, 0, 0.5]
    default_locations: [[-1, 0, 1], [1, 0, 1]]

start: [0, 0, 0.5, 0, 0, 0, 1]
goal: {pose: [0, 0, 0.5, 0, -1, 0, 0], tolerance: 0.5}   # flipped 180° about y in place

planner:
  refine_enabled: true
  refine_distance: 0.1
  transition_pruning: false
  grasp_measure_length: -1
  max_finger_force: 1.0   # N: the DDHand execution presses with at most 1 N (hardware grip limit)
  edge_clearance: 1       # contacts a rod radius inside the faces' edges (the plate is 1 cm thick): in physics 1/10 instead of 0/10
  level_1_reward: CMGLevel1Reward
  level_2_reward: CMGLevel2Reward
  level_2_sampler: env
  rrt:
    max_samples: 50
    goal_bias: 0.8
    extend_translation: 0.5
    extend_rotation_deg: 120
    weight_translation: 0.5
    weight_rotation: 1
    search_with_manipulator_config: false
    sampling: {position_lower: [-1.7, 0, 0], position_upper: [1, 0, 3.5], so3: false, axis: [0, 1, 0]}
  mcts:
    max_time: 5
    l1_first_iterations: 10
    l1_iterations: 1
    l2_first_iterations: 20
    l2_iterations: 5
    final_l2_first_iterations: 20
    final_l2_iterations: 5
