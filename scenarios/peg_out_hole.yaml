# Scenario 3 of the paper (Fig. 4, Table I): the reference task peg_out_hole in our format.
format: hidex/1
name: peg_out_hole
description: Lift a peg out of a hole too tight for a direct grasp, using the hole walls.
units: unitless

object:
  shape: {box: {size: [2, 2, 4]}}
  surface_points:
    points:   # the four side faces, 0.5 and 0.25 below the top face, and the top centre
      - [0, 1, 1.5, 0, -1, 0]
      - [0, -1, 1.5, 0, 1, 0]
      - [0, 1, 1.75, 0, -1, 0]
      - [0, -1, 1.75, 0, 1, 0]
      - [1, 0, 1.5, -1, 0, 0]
      - [-1, 0, 1.5, 1, 0, 0]
      - [1, 0, 1.75, -1, 0, 0]
      - [-1, 0, 1.75, 1, 0, 0]
      # Deliberate fix: the reference's ninth point is (0, 0, 4), 2 above the top face (at z = 2);
      # a contact must lie on the surface, so ours is the top centre.
      - [0, 0, 2, 0, 0, -1]
    disabled_normals: [[0, 0, 1]]   # never the bottom face
  weight: [0, 0, -0.1, 0, 0, 0]
  inertia: {diagonal: [1, 1, 1, 0.167, 0.167, 0.167]}

environment:   # a square hole, inner faces at ±1.3 (0.3 clearance), walls up to z = 4
  - {name: wall_left, box: {size: [1, 4, 4]}, pose: [-1.8, 0, 2, 0, 0, 0, 1]}
  - {name: wall_right, box: {size: [1, 4, 4]}, pose: [1.8, 0, 2, 0, 0, 0, 1]}
  - {name: wall_back, box: {size: [4, 1, 4]}, pose: [0, 1.8, 2, 0, 0, 0, 1]}
  - {name: wall_front, box: {size: [4, 1, 4]}, pose: [0, -1.8, 2, 0, 0, 0, 1]}
  - {name: floor, box: {size: [10, 10, 1]}, pose: [0, 0, -0.4999, 0, 0, 0, 1]}   # top at 1e-4

friction: {environment: 0.1, robot: 0.8}
dynamics: quasistatic

robot:
  # Deliberate change: the reference's 0.36 is a clearance radius around the contact point (its sphere
  # is centred on the point). Our fingertip spheres sit outside the surface, so they need 2r of room
  # along the normal: r = 0.18 keeps the task's logic — 0.36 > the 0.3 gap, so no direct grasp; a peg
  # pushed against one wall leaves 0.6 on the other side, where a finger fits.
  free_spheres: {count: 3, radius: 0.18, patch_contact: true}

start: [0, 0, 2, 0, 0, 0, 1]
goal: {pose: [-0.45, -0.6, 8, 0, 0, 0, 1], tolerance: 1}

planner:
  refine_enabled: true
  refine_distance: 2.0
  transition_pruning: false
  grasp_measure_length: 1.0
  level_1_reward: CMGLevel1Reward
  level_2_reward: CMGLevel2Reward
  level_2_sampler: env
  rrt:
    max_samples: 100
    goal_bias: 0.7
    extend_translation: 8
    extend_rotation_deg: 35
    weight_translation: 1
    weight_rotation: 1
    sampling: {position_lower: [-2, -2, 0], position_upper: [2, 2, 8], so3: true}
  mcts:
    max_time: 5
    l1_first_iterations: 5
    l1_iterations: 3
    l2_first_iterations: 20
    l2_iterations: 5
    final_l2_first_iterations: 50
    final_l2_iterations: 5
