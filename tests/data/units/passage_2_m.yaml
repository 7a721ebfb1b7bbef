# passage_2 in metres: passage_2_mm.yaml with every length divided by 1000, and
# characteristic_length 100 to keep the pose metric (extends replaces whole sections but planner).
format: hidex/1
extends: passage_2_mm.yaml
name: passage_2_m
description: passage_2 in metres.
units: m

object:
  shape: {box: {size: [0.09, 0.09, 0.03]}}
  surface_points:
    file: ../../../scenarios/assets/box_xy_grid.csv
    coordinates: unit_shape
    disabled_normals: [[0, 0, -1], [0, 0, 1]]
  weight: [0, 0, -1, 0, 0, 0]
  inertia: {diagonal: [1, 1, 1, 0.0000167, 0.0000167, 0.0000167]}

environment:
  - {name: table, box: {size: [1, 1, 0.01]}, pose: [0, 0, -0.004999, 0, 0, 0, 1]}

robot:
  delta_array:
    finger_radius: 0.0075
    workspace_radius: 0.024
    workspace_height: 0.06
    patch_contact: true
    locations:
      - [0, -0.09665, 0]
      - [0.086602, -0.09665, 0]

start: [0.043301, -0.068349, 0.015, 0, 0, 0, 1]
goal: {pose: [0.043301, -0.15, 0.015, 0, 0, 0, 1], tolerance: 0.2}

planner:
  characteristic_length: 100
  grasp_measure_length: 0.09
  rrt:
    extend_translation: 0.03
    sampling: {position_lower: [0.03, -0.15, 0.015], position_upper: [0.06, -0.06, 0.015], so3: false, axis: [0, 0, 1]}
