# The inhand_3 hand with the YCB tuna fish can (paper Table II). Mesh and points come from
# ${assets}: the shipped scenarios/assets/ycb folder (or --assets DIR, or HIDEX_ASSETS).
# Scale 1.5 is our choice (the reference records only the banana's): it fits the object to
# this hand's workspace boxes; every finger's box holds surface points at start and goal.
format: hidex/1
extends: inhand_3.yaml
name: inhand_3_tuna_fish_can
description: Flip the YCB tuna fish can 180 degrees about y inside the 3-finger hand.

object:
  shape: {mesh: {file: "${assets}/tuna_fish_can.stl", scale: 1.5}}
  surface_points:
    file: "${assets}/tuna_fish_can.csv"
    coordinates: unit_shape   # mesh file units, multiplied by the scale
    max_count: 100
  weight: [0, 0, -0.1, 0, 0, 0]

start: [0, 0, 1, 0, 0, 0, 1]
goal: {pose: [0, 0, 1, 0, -1, 0, 0], tolerance: 0.08}   # 180° about world y from the start
