# Ours, not in the paper: a tall box (0.6 × 0.6 × 1.6) is held up in the air in a two-finger pinch
# on opposite sides; the fingers must lower it onto the table and lay it down on its side, 1
# further along x. Hard: the box has to be set down and turned 90° onto its side with only two
# fingertips, a pinch released and re-placed while the box rests on the table on one edge.
# Quasidynamic mechanics, as block_flip.
format: hidex/1
name: lay_down
description: Lower a tall box held in a pinch onto the table and lay it down on its side.
units: unitless
object:
  shape: {box: {size: [0.6, 0.6, 1.6]}}
  surface_points:
    file: assets/box_xz_grid.csv
    coordinates: unit_shape
  weight: [0, 0, -0.1, 0, 0, 0]
  inertia: {diagonal: [1, 1, 1, 0.167, 0.167, 0.167]}
environment:
  - {name: table, box: {size: [10, 10, 1]}, pose: [0, 0, -0.4999, 0, 0, 0, 1]}
friction: {environment: 0.5, robot: 0.8}
dynamics: quasidynamic
robot:
  free_spheres: {count: 2, radius: 0.12, patch_contact: true}
initial_contacts:
  - {point: [-0.3, 0, 0.5], normal: [1, 0, 0]}
  - {point: [0.3, 0, 0.5], normal: [-1, 0, 0]}
start: [0, 0, 1.5, 0, 0, 0, 1]
goal: {pose: [1.0, 0, 0.3, 0, 0.7071, 0, 0.7071], tolerance: 0.3}
planner:
  refine_enabled: true
  refine_distance: 0.2
  grasp_measure_length: -1
  rrt:
    max_samples: 100
    goal_bias: 0.7
    extend_translation: 0.5
    extend_rotation_deg: 45
    sampling: {position_lower: [-0.5, 0, 0.3], position_upper: [1.5, 0, 1.0], so3: false, axis: [0, 1, 0]}
  mcts: {l1_first_iterations: 5, l1_iterations: 3, l2_first_iterations: 20, l2_iterations: 5, final_l2_first_iterations: 50, final_l2_iterations: 5}
