# Delta array "planar reorientation" with 5 fingers (paper §V-D2, Fig. 7): the reference task
# delta_array_tasks/planar_reorient in our format. Lengths in cm. A long bar lying along y is turned
# -90° about z in place by robots on both sides of it.
format: hidex/1
extends: passage_6.yaml
name: planar_reorient_5
description: Turn a long bar 90 degrees in the plane on a 5-robot delta array.

object:
  shape: {box: {size: [20, 2.5, 2.5]}}
  surface_points:
    file: assets/box_xy_grid.csv
    coordinates: unit_shape
    disabled_normals: [[0, 0, -1], [0, 0, 1]]
  weight: [0, 0, -1, 0, 0, 0]
  inertia: {diagonal: [1, 1, 1, 0.167, 0.167, 0.167]}

robot:
  delta_array:
    finger_radius: 0.75
    workspace_radius: 2.4
    workspace_height: 6
    patch_contact: true
    locations:   # three robots on the bar's -x side (x = 4.33), two on its +x side (x = 8.66)
      - [4.3301, -3.75, 0]
      - [4.3301, -7.5, 0]
      - [4.3301, -11.25, 0]
      - [8.6602, -5.915, 0]
      - [8.6602, -9.665, 0]

start: [6.06214, -7.616, 1.25, 0, 0, 0.7071, 0.7071]                # long axis along y
goal: {pose: [6.06214, -7.616, 1.25, 0, 0, 0, 1], tolerance: 0.2}  # long axis along x

planner:
  grasp_measure_length: -1
  max_finger_force: 2.0   # N: a delta presses with at most 2 N (hardware grip limit); passage_6 stays unbounded, the bound measured 4x slower there
  # The bar turns on four sliding corners: their friction opposes each corner's own velocity
  # (the reference's quadrant lets it act across the motion), and sticking contacts keep 40 % of
  # μ in hand, since the table, not the fingers' friction, carries the bar in execution. In
  # physics, seeds 0–19: 19/20 reach the goal (planar_reorient_6: 16/20) instead of 7/10 (13/20).
  friction_margin: 0.6
  sliding_friction: coulomb
