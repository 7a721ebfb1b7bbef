# Ours, not in the paper: a flat plate (2 × 1 × 0.8) lies on the table with one end against a fixed
# block as high as the plate is thick; one large fingertip (radius 0.35) must pivot it up until it
# stands on its short edge beside the block, leaning on the block's face. Hard: a single finger
# drives a 90° pivot in which the plate keeps sliding contacts with both the table and the block,
# and the big fingertip reaches only the plate's free faces (the face against the block has no
# candidate points) and must be moved as the plate rises. Quasidynamic mechanics, as block_flip.
format: hidex/1
name: pivot_against_block
description: Pivot a flat plate up on edge against a fixed block with one large fingertip.
units: unitless
object:
  shape: {box: {size: [2, 1, 0.8]}}
  surface_points:
    file: assets/box_xz_grid.csv
    coordinates: unit_shape
    disabled_normals: [[-1, 0, 0]]
  weight: [0, 0, -0.1, 0, 0, 0]
  inertia: {diagonal: [1, 1, 1, 0.167, 0.167, 0.167]}
environment:
  - {name: table, box: {size: [10, 10, 1]}, pose: [0, 0, -0.4999, 0, 0, 0, 1]}
  - {name: block, box: {size: [1, 3, 0.8]}, pose: [0.5, 0, 0.4, 0, 0, 0, 1]}   # x in [0, 1]
friction: {environment: 0.4, robot: 0.8}
dynamics: quasidynamic
robot:
  free_spheres: {count: 1, radius: 0.35, patch_contact: true}
start: [-1.0, 0, 0.4, 0, 0, 0, 1]
goal: {pose: [-0.4, 0, 1.0, 0, 0.7071, 0, 0.7071], tolerance: 0.3}
planner:
  refine_enabled: true
  refine_distance: 0.1
  rrt:
    max_samples: 50
    goal_bias: 0.8
    extend_translation: 0.3
    extend_rotation_deg: 60
    sampling: {position_lower: [-2, 0, 0], position_upper: [0, 0, 2], so3: false, axis: [0, 1, 0]}
  mcts: {l1_first_iterations: 10, l1_iterations: 2, l2_first_iterations: 20, l2_iterations: 5, final_l2_first_iterations: 20, final_l2_iterations: 5}
