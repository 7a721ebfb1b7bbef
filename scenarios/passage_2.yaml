# Delta array "planar block passing" with 2 fingers (paper Fig. 7; the reference ships only the
# 6-finger layout). Our design: the middle row of passage_6 (robots 3 and 4, one per column, on the
# x = 0 and x = 8.66 side faces). The pair pinches the block, slides it up to 4.8 cm (their reach
# along y), releases, regrasps further along the faces and repeats, inchworm style. Every block
# position from start to goal keeps both side faces within 2.4 cm of the robots (the grasped points
# span ±4.41 cm along the face), and the table holds the block while both fingers relocate.
format: hidex/1
extends: passage_6.yaml
name: passage_2
description: Pass a block 8 cm along two delta robots by repeated pinch, slide and regrasp.

robot:
  delta_array:
    finger_radius: 0.75
    workspace_radius: 2.4
    workspace_height: 6
    patch_contact: true
    locations:
      - [0, -9.665, 0]
      - [8.6602, -9.665, 0]

planner:
  # Contacts a fingertip radius inside the faces' edges: a fingertip centred 0.09 cm from the
  # block's edge rolled off it in physics (seed 4). 9/10 seeds reach the goal instead of 8/10;
  # passage_6 keeps every point (with the clearance its hand-overs failed in physics, 2/10).
  edge_clearance: 1
