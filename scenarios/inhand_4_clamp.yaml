# The inhand_4 hand with the YCB clamp (paper Table II). Mesh and points come from
# ${assets}: the shipped scenarios/assets/ycb folder (or --assets DIR, or HIDEX_ASSETS).
# Scale 0.65 is our choice (the reference records only the banana's): it fits the object to
# this hand's workspace boxes; every finger's box holds surface points at start and goal.
# The start turns it 90° about y so its thin side faces up and all four fingers reach it.
format: hidex/1
extends: inhand_4.yaml
name: inhand_4_clamp
description: Flip the YCB clamp 180 degrees about y inside the 4-finger hand.

object:
  shape: {mesh: {file: "${assets}/clamp.stl", scale: 0.65}}
  surface_points:
    file: "${assets}/clamp.csv"
    coordinates: unit_shape   # mesh file units, multiplied by the scale
    max_count: 100
  weight: [0, 0, -0.1, 0, 0, 0]

start: [0, 0, 0.1, 0, 0.7071, 0, 0.7071]
goal: {pose: [0, 0, 0.1, 0, -0.7071, 0, 0.7071], tolerance: 0.08}   # 180° about world y from the start
