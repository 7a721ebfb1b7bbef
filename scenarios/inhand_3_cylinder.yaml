# The inhand_3 hand with the reference's cylinder mesh (paper Table II; radius 1 and length 3 in
# the file despite its name). Mesh and points come from ${assets}: the shipped
# scenarios/assets/ycb folder (or --assets DIR, or HIDEX_ASSETS).
# Scale 0.6 is our choice (the reference records only the banana's): it fits the object to
# this hand's workspace boxes; every finger's box holds surface points at start and goal.
format: hidex/1
extends: inhand_3.yaml
name: inhand_3_cylinder
description: Flip a cylinder mesh 180 degrees about y inside the 3-finger hand.

object:
  shape: {mesh: {file: "${assets}/cylindar_l_2_r_1.stl", scale: 0.6}}
  surface_points:
    file: "${assets}/cylindar_l_2_r_1.csv"
    coordinates: unit_shape   # mesh file units, multiplied by the scale
    normals: outward          # this file's normals point out of the object
    max_count: 100
  weight: [0, 0, -0.1, 0, 0, 0]

start: [0, 0, 1, 0, 0, 0, 1]
goal: {pose: [0, 0, 1, 0, -1, 0, 0], tolerance: 0.08}   # 180° about world y from the start
