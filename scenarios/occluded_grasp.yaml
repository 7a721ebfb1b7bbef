# DDHand "occluded grasp" (paper §V-D1, Fig. 6): the reference task ddhand_occluded_grasp in our
# format. Lengths in cm. The fixed block and the table rule out a direct grasp: the hand pivots
# the plate on its corner against the block, then regrasps from the far side.
format: hidex/1
name: occluded_grasp
description: Stand a flat plate on its edge against a fixed block with the DDHand, then grasp it.
units: cm

object:
  shape: {box: {size: [3.4, 3.4, 1]}}
  surface_points:
    file: assets/box_xz_grid.csv     # 10 points per side face in the x-z plane
    coordinates: unit_shape
    disabled_normals: [[-1, 0, 0]]    # drops the +x face, which touches the block: 30 points remain
  weight: [0, 0, -0.1, 0, 0, 0]
  inertia: {diagonal: [0.1, 0.1, 0.1, 0.0167, 0.0167, 0.0167]}

environment:
  - {name: table, box: {size: [20, 20, 1]}, pose: [0, 0, -0.5, 0, 0, 0, 1]}        # top at 0
  - {name: block, box: {size: [1.5, 1.5, 1.5]}, pose: [0.75, 0, 0.75, 0, 0, 0, 1]}  # x in [0, 1.5]

friction: {environment: 0.4, robot: 0.8}
dynamics: quasistatic

robot:
  ddhand:
    hand_pose: [-1, 0, 8.3, 0, 0, 0, 1]
    finger_type: horizontal
    scale: 100                       # cm per metre
    relocation_distance: 0.8
    calibration_location: [-1.7, 0, 0.5]            # object frame at the start pose
    default_locations: [[-1.7, 0, 1], [1.7, 0, 1]]  # object frame at the start pose

start: [-1.6999, 0, 0.4999, 0, 0, 0, 1]                            # flat, +x face against the block
goal: {pose: [-0.5, 0, 1.7, 0, 0.7071, 0, 0.7071], tolerance: 0.5}  # on edge against the block

planner:
  refine_enabled: true
  refine_distance: 0.1
  transition_pruning: false
  grasp_measure_length: -1
  max_finger_force: 1.0   # N: the DDHand execution presses with at most 1 N (hardware grip limit)
  edge_clearance: 1       # contacts a rod radius inside the faces' edges (the plate is 1 cm thick): in physics 8/10 seeds reach the goal instead of 5/10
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
    search_with_manipulator_config: true
    sampling: {position_lower: [-1.7, 0, 0], position_upper: [1, 0, 3.5], so3: true, axis: [0, 1, 0]}
  mcts:
    max_time: 5
    l1_first_iterations: 10
    l1_iterations: 2
    l2_first_iterations: 20
    l2_iterations: 5
    final_l2_first_iterations: 20
    final_l2_iterations: 5
