# Ours, not in the paper: one fingertip brings a flat box (0.4 thick) onto a step 0.5 high — taller
# than the box — and leaves it there upside down (180° about y). Hard: a box thinner than the step
# cannot slide up onto it; one finger has to tip it and tumble it over the step's edge, a long
# sequence of contact modes (plans of 35–49 steps) with the finger relocating between them.
# Quasidynamic mechanics, as block_flip.
format: hidex/1
name: step_up
description: Stand a flat box up against a step taller than it and tumble it onto the step with one fingertip.
units: unitless
object:
  shape: {box: {size: [1.2, 1, 0.4]}}
  surface_points:
    file: assets/box_xz_grid.csv
    coordinates: unit_shape
  weight: [0, 0, -0.1, 0, 0, 0]
  inertia: {diagonal: [1, 1, 1, 0.167, 0.167, 0.167]}
environment:
  - {name: table, box: {size: [10, 10, 1]}, pose: [0, 0, -0.4999, 0, 0, 0, 1]}
  - {name: step, box: {size: [3, 4, 0.5]}, pose: [2.4, 0, 0.25, 0, 0, 0, 1]}   # x in [0.9, 3.9], top at 0.5
friction: {environment: 0.5, robot: 0.8}
dynamics: quasidynamic
robot:
  free_spheres: {count: 1, radius: 0.15, patch_contact: true}
start: [0, 0, 0.2, 0, 0, 0, 1]
goal: {pose: [1.6, 0, 0.7, 0, 1, 0, 0], tolerance: 0.3}   # on the step, upside down (180° about y)
planner:
  refine_enabled: true
  refine_distance: 0.1
  rrt:
    max_samples: 100
    goal_bias: 0.7
    extend_translation: 1
    extend_rotation_deg: 120
    sampling: {position_lower: [-0.5, 0, 0], position_upper: [2, 0, 1.5], so3: false, axis: [0, 1, 0]}
  mcts: {l1_first_iterations: 5, l1_iterations: 3, l2_first_iterations: 20, l2_iterations: 5, final_l2_first_iterations: 20, final_l2_iterations: 5}
