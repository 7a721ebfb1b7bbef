# Delta array "planar reorientation" with 6 fingers (paper Fig. 7; the reference ships only the
# 5-finger layout). Our design: planar_reorient_5 plus a robot at (8.6602, -13.415), the next
# lattice site down the +x column (row pitch 3.75 cm). The bar turns clockwise seen from above, so
# its lower half moves toward -x: this robot reaches the bar's +x face at the start (1.35 cm away)
# 5.8 cm below the centre and pushes that half the right way, with a longer lever arm than robot 5.
format: hidex/1
extends: planar_reorient_5.yaml
name: planar_reorient_6
description: Turn a long bar 90 degrees in the plane on a 6-robot delta array.

robot:
  delta_array:
    finger_radius: 0.75
    workspace_radius: 2.4
    workspace_height: 6
    patch_contact: true
    locations:
      - [4.3301, -3.75, 0]
      - [4.3301, -7.5, 0]
      - [4.3301, -11.25, 0]
      - [8.6602, -5.915, 0]
      - [8.6602, -9.665, 0]
      - [8.6602, -13.415, 0]
