# Our format with a mesh and a points file, for the fuzz tests (tests/test_fuzz_inputs.py).
format: hidex/1
name: fuzz_mesh_cube
units: unitless
object:
  shape: {mesh: {file: cube.stl, scale: 1}}
  surface_points: {file: cube_points.csv, coordinates: object}
  weight: [0, 0, -0.1, 0, 0, 0]
environment:
  - {name: table, box: {size: [4, 4, 0.2]}, pose: [0, 0, -0.0999, 0, 0, 0, 1]}
robot:
  free_spheres: {count: 2, radius: 0.15, patch_contact: true}
start: [0, 0, 0.5, 0, 0, 0, 1]
goal: {pose: [1, 0, 0.5, 0, 0, 0, 1], tolerance: 0.3}
planner:
  rrt:
    sampling: {position_lower: [-1, -1, 0], position_upper: [2, 1, 1]}
