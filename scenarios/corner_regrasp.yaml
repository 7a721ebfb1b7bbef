# Ours, not in the paper: a cube sits in a corner between two walls, with clutter boxes nearby. Two
# fingertips must slide it out of the corner along the table (it cannot be pinched there: two of
# its sides are against the walls), re-grasp it in a pinch once it is clear, and lift it turned 90°
# about z above the clutter. Hard: the walls remove most pinch pairs, so the search must find the
# slide first, then a finger relocation to a free pair of faces.
format: hidex/1
name: corner_regrasp
description: Slide a cube out of a cluttered corner, pinch it and lift it turned 90 degrees.
units: unitless
object:
  shape: {box: {size: [1, 1, 1]}}
  surface_points:
    sample: {count: 100, seed: 0}
    disabled_normals: [[0, 0, 1]]
  weight: [0, 0, -0.1, 0, 0, 0]
  inertia: {diagonal: [1, 1, 1, 0.167, 0.167, 0.167]}
environment:
  - {name: table, box: {size: [10, 10, 1]}, pose: [0, 0, -0.4999, 0, 0, 0, 1]}
  - {name: wall_x, box: {size: [0.4, 4, 2]}, pose: [0.7, 0, 1, 0, 0, 0, 1]}      # x in [0.5, 0.9]
  - {name: wall_y, box: {size: [4, 0.4, 2]}, pose: [-1.3, 0.7, 1, 0, 0, 0, 1]}   # y in [0.5, 0.9]
  - {name: clutter_1, box: {size: [0.6, 0.6, 0.8]}, pose: [-1.8, -0.6, 0.4, 0, 0, 0, 1]}
  - {name: clutter_2, box: {size: [0.6, 0.6, 0.5]}, pose: [0.1, -1.8, 0.25, 0, 0, 0, 1]}
friction: {environment: 0.3, robot: 0.8}
dynamics: quasistatic
robot:
  free_spheres: {count: 2, radius: 0.15, patch_contact: true}
start: [0, 0, 0.5, 0, 0, 0, 1]
goal: {pose: [-0.8, -0.8, 1.8, 0, 0, 0.7071, 0.7071], tolerance: 0.35}
planner:
  grasp_measure_length: 0.5
  rrt:
    max_samples: 50
    goal_bias: 0.7
    extend_translation: 0.5
    extend_rotation_deg: 35
    sampling: {position_lower: [-1.5, -1.5, 0.5], position_upper: [0, 0, 2], so3: true}
  mcts: {l1_first_iterations: 5, l1_iterations: 3, l2_first_iterations: 20, l2_iterations: 5, final_l2_first_iterations: 50, final_l2_iterations: 5}
