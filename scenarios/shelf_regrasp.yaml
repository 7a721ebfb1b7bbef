# Ours, not in the paper: a box stands at the back of a shelf niche, against the back wall, with
# side walls 0.1 away on both sides (too close for a fingertip) and the upper shelf 0.6 above it
# (walls and upper shelf 0.8 deep, from the back wall to 0.3 in front of the box's centre).
# Three fingertips must drag it forward by its top face until it clears the niche, re-grasp it in a
# pinch on its freed sides and lift it out turned 90° about z. Hard: inside the niche only the top
# and front faces are reachable and no pinch holds it, so the search must find the drag, then a
# relocation of the fingers to a pinch, with the upper shelf in the way of lifting early.
format: hidex/1
name: shelf_regrasp
description: Drag a box out of a tight shelf niche by its top, re-grasp it in a pinch and lift it out turned 90 degrees.
units: unitless

object:
  shape: {box: {size: [1.2, 1, 0.8]}}
  surface_points:
    sample: {count: 100, seed: 0}
    disabled_normals: [[0, 0, 1], [0, -1, 0]]   # never the bottom or the face against the back wall
  weight: [0, 0, -0.1, 0, 0, 0]
  inertia: {diagonal: [1, 1, 1, 0.167, 0.167, 0.167]}

environment:
  - {name: shelf, box: {size: [6, 3, 0.2]}, pose: [0, -0.5, -0.0999, 0, 0, 0, 1]}     # top at 1e-4, front edge y = -2
  - {name: back, box: {size: [6, 0.4, 2]}, pose: [0, 0.7, 1, 0, 0, 0, 1]}             # y in [0.5, 0.9]
  - {name: left_wall, box: {size: [0.4, 0.8, 1.2]}, pose: [-0.9, 0.1, 0.6, 0, 0, 0, 1]}   # x in [-1.1, -0.7], y from -0.3
  - {name: right_wall, box: {size: [0.4, 0.8, 1.2]}, pose: [0.9, 0.1, 0.6, 0, 0, 0, 1]}   # x in [0.7, 1.1], y from -0.3
  - {name: upper_shelf, box: {size: [6, 0.8, 0.2]}, pose: [0, 0.1, 1.5, 0, 0, 0, 1]}      # z in [1.4, 1.6], y from -0.3

friction: {environment: 0.3, robot: 0.8}
dynamics: quasistatic

robot:
  free_spheres: {count: 3, radius: 0.15, patch_contact: true}

start: [0, 0, 0.4, 0, 0, 0, 1]
goal: {pose: [0, -1.8, 1.0, 0, 0, 0.7071, 0.7071], tolerance: 0.35}   # out in front, 0.6 higher, 90° about z

planner:
  grasp_measure_length: 0.5
  rrt:
    max_samples: 50
    goal_bias: 0.7
    extend_translation: 0.5
    extend_rotation_deg: 35
    sampling: {position_lower: [-0.5, -2.5, 0.4], position_upper: [0.5, 0, 1.5], so3: true}
  mcts: {l1_first_iterations: 5, l1_iterations: 3, l2_first_iterations: 20, l2_iterations: 5, final_l2_first_iterations: 50, final_l2_iterations: 5}
