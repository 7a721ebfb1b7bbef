# The inhand_5 hand with the YCB toy airplane part b (paper Table II). Mesh and points come from
# ${assets}: the shipped scenarios/assets/ycb folder (or --assets DIR, or HIDEX_ASSETS).
# Scale 1.6 is our choice (the reference records only the banana's): it fits the object to
# this hand's workspace boxes; every finger's box holds surface points at start and goal.
# The start turns it 90° about y so its longest axis lies along the fingers (x).
format: hidex/1
extends: inhand_5.yaml
name: inhand_5_airplanetoy_b
description: Flip the YCB toy airplane part b 180 degrees about y inside the 5-finger hand.

object:
  shape: {mesh: {file: "${assets}/airplanetoy_b.stl", scale: 1.6}}
  surface_points:
    file: "${assets}/airplanetoy_b.csv"
    coordinates: unit_shape   # mesh file units, multiplied by the scale
    max_count: 100
  weight: [0, 0, -0.1, 0, 0, 0]

start: [0, 0, 0.1, 0, 0.7071, 0, 0.7071]
goal: {pose: [0, 0, 0.1, 0, -0.7071, 0, 0.7071], tolerance: 0.08}   # 180° about world y from the start
