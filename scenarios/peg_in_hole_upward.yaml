# DDHand "upward peg-in-hole" (paper §V-D1, Fig. 6): the reference task ddhand_peg_in_hole_upward
# in our format. Lengths in cm. As peg_in_hole_side, but "gravity" is +z: in reality the hole opens
# downward and the peg is pushed up into it, so one finger presses the peg against the hole wall
# while the other relocates underneath.
format: hidex/1
extends: peg_in_hole_side.yaml
name: peg_in_hole_upward
description: Push a half-inserted peg up into a downward-facing hole with the DDHand, starting from a pinch.

object:
  shape: {box: {size: [1, 3.4, 3.4]}}
  surface_points:
    file: assets/box_xz_grid.csv
    coordinates: unit_shape
  weight: [0, 0, 0.1, 0, 0, 0]           # "gravity" along +z
  inertia: {diagonal: [0.1, 0.1, 0.1, 0.0167, 0.0167, 0.0167]}

planner:
  seed: 0   # the reference seeds this task from the clock (-1)
  rrt:
    sampling: {position_lower: [-1, 0, 1.7], position_upper: [1, 0, 3.5], so3: true}
