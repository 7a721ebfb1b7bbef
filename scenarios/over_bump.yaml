# Ours, not in the paper: one fingertip tumbles a unit cube over a bump (0.3 high, 0.3 wide) lying
# across the table, so that it lands on the far side turned 90° about y. Hard: a long horizon with a
# single finger (plans of 24–25 steps): the cube has to be pushed to the bump, tipped over its
# edge and set down beyond it, each stage in other contact modes with the table and the bump, with
# the finger relocating between them. Quasidynamic mechanics, as block_flip.
format: hidex/1
name: over_bump
description: Tumble a cube over a low bump on the table with one fingertip.
units: unitless
object:
  shape: {box: {size: [1, 1, 1]}}
  surface_points:
    points:
      - [-0.5, 0, -0.4, 1, 0, 0]
      - [-0.5, 0, -0.24, 1, 0, 0]
      - [-0.5, 0, -0.08, 1, 0, 0]
      - [-0.5, 0, 0.08, 1, 0, 0]
      - [-0.5, 0, 0.24, 1, 0, 0]
      - [-0.5, 0, 0.4, 1, 0, 0]
      - [0.5, 0, -0.4, -1, 0, 0]
      - [0.5, 0, -0.24, -1, 0, 0]
      - [0.5, 0, -0.08, -1, 0, 0]
      - [0.5, 0, 0.08, -1, 0, 0]
      - [0.5, 0, 0.24, -1, 0, 0]
      - [0.5, 0, 0.4, -1, 0, 0]
      - [-0.4, 0, -0.5, 0, 0, 1]
      - [-0.24, 0, -0.5, 0, 0, 1]
      - [-0.08, 0, -0.5, 0, 0, 1]
      - [0.08, 0, -0.5, 0, 0, 1]
      - [0.24, 0, -0.5, 0, 0, 1]
      - [0.4, 0, -0.5, 0, 0, 1]
      - [-0.4, 0, 0.5, 0, 0, -1]
      - [-0.24, 0, 0.5, 0, 0, -1]
      - [-0.08, 0, 0.5, 0, 0, -1]
      - [0.08, 0, 0.5, 0, 0, -1]
      - [0.24, 0, 0.5, 0, 0, -1]
      - [0.4, 0, 0.5, 0, 0, -1]
    coordinates: unit_shape
  weight: [0, 0, -0.1, 0, 0, 0]
  inertia: {diagonal: [1, 1, 1, 0.167, 0.167, 0.167]}
environment:
  - {name: table, box: {size: [10, 10, 1]}, pose: [0, 0, -0.4999, 0, 0, 0, 1]}
  - {name: bump, box: {size: [0.3, 4, 0.3]}, pose: [0.85, 0, 0.15, 0, 0, 0, 1]}   # x in [0.7, 1.0]
friction: {environment: 0.5, robot: 0.8}
dynamics: quasidynamic
robot:
  free_spheres: {count: 1, radius: 0.2, patch_contact: true}
start: [0, 0, 0.5, 0, 0, 0, 1]
goal: {pose: [1.7, 0, 0.5, 0, 0.7071, 0, 0.7071], tolerance: 0.2}
planner:
  refine_enabled: true
  refine_distance: 0.1
  rrt:
    max_samples: 100
    goal_bias: 0.7
    extend_translation: 1
    extend_rotation_deg: 120
    sampling: {position_lower: [-0.5, 0, 0], position_upper: [2.5, 0, 1.5], so3: false, axis: [0, 1, 0]}
  mcts: {l1_first_iterations: 5, l1_iterations: 3, l2_first_iterations: 20, l2_iterations: 5, final_l2_first_iterations: 20, final_l2_iterations: 5}
