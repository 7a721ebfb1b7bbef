# DDHand "sideway peg-in-hole" (paper §V-D, Fig. 6): the reference task ddhand_peg_in_hole_side in
# our format. Lengths in cm. Gravity along +x models a hole whose axis is horizontal: the
# scenario's -z is the real, sideways insertion direction.
format: hidex/1
name: peg_in_hole_side
description: Push a half-inserted peg fully into a sideways hole with the DDHand, starting from a pinch.
units: cm

object:
  shape: {box: {size: [1, 3.4, 3.4]}}   # thin in x
  surface_points:
    file: assets/box_xz_grid.csv
    coordinates: unit_shape
  weight: [0.1, 0, 0, 0, 0, 0]           # "gravity" along +x
  inertia: {diagonal: [0.1, 0.1, 0.1, 0.0167, 0.0167, 0.0167]}

environment:   # a hole 3.4 deep with 0.05 clearance per side, in a slab whose top is at 1e-5
  - {name: wall_left, box: {size: [1, 5.4, 3.4]}, pose: [-1.05, 0, 1.7, 0, 0, 0, 1]}
  - {name: wall_right, box: {size: [1, 5.4, 3.4]}, pose: [1.05, 0, 1.7, 0, 0, 0, 1]}
  - {name: wall_back, box: {size: [3, 1, 3.4]}, pose: [0, 2.25, 1.7, 0, 0, 0, 1]}
  - {name: wall_front, box: {size: [3, 1, 3.4]}, pose: [0, -2.25, 1.7, 0, 0, 0, 1]}
  - {name: ground, box: {size: [20, 20, 3.4]}, pose: [0, 0, -1.69999, 0, 0, 0, 1]}

friction: {environment: 0.8, robot: 0.8}
dynamics: quasistatic

robot:
  ddhand:
    hand_pose: [0, 0, 11, 0, 0, 0, 1]
    finger_type: horizontal
    scale: 100
    relocation_distance: 0.8
    calibration_location: [-1, 0, 0.75]
    default_locations: [[-1, 0, 0.75], [1, 0, 0.75]]

initial_contacts:   # a pinch on the two thin faces near the top (also added as candidate points)
  - {point: [-0.5, 0, 1.275], normal: [1, 0, 0]}
  - {point: [0.5, 0, 1.275], normal: [-1, 0, 0]}

start: [0, 0, 3.4, 0, 0, 0, 1]                             # bottom half in the hole
goal: {pose: [0, 0, 1.7, 0, 0, 0, 1], tolerance: 0.174}   # fully inserted

planner:
  seed: 1
  refine_enabled: true
  refine_distance: 0.1
  transition_pruning: false
  grasp_measure_length: -1
  max_finger_force: 1.0   # N: the DDHand execution presses with at most 1 N (hardware grip limit)
  level_1_reward: CMGLevel1Reward
  level_2_reward: CMGLevel2Reward
  level_2_sampler: env
  rrt:
    max_samples: 50
    goal_bias: 0.7
    extend_translation: 0.5
    extend_rotation_deg: 30
    weight_translation: 1
    weight_rotation: 0.1
    search_with_manipulator_config: false
    sampling: {position_lower: [-2, 0, 1], position_upper: [2, 0, 3.5], so3: false, axis: [0, 1, 0]}
  mcts:
    max_time: 5
    l1_first_iterations: 10
    l1_iterations: 1
    l2_first_iterations: 20
    l2_iterations: 5
    final_l2_first_iterations: 20
    final_l2_iterations: 5
