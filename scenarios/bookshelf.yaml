# Scenario 2 of the paper (Fig. 4, Table I): the reference task bookshelf in our format.
format: hidex/1
name: bookshelf
description: Pull a book out from between its neighbours on a shelf, then lift it clear.
units: unitless

object:
  shape: {box: {size: [1, 4, 4]}}          # thin in x, like a book
  surface_points:
    points:
      - [0.5, -1.5, 1.0, -1, 0, 0]          # +x face, front top
      - [-0.5, -1.5, 1.0, 1, 0, 0]          # -x face, front top
      - [0, -1.5, 2, 0, 0, -1]              # top, front
      - [0, 0, 2, 0, 0, -1]                 # top, centre
    disabled_normals: [[0, 0, 1], [0, -1, 0]]   # never the bottom face or the face toward the back wall
  weight: [0, 0, -1, 0, 0, 0]
  inertia: {diagonal: [1, 1, 1, 0.167, 0.167, 0.167]}

environment:
  - {name: left_book, box: {size: [1, 4, 4]}, pose: [-1.1, 0, 2, 0, 0, 0, 1]}    # 0.1 gap each side
  - {name: right_book, box: {size: [1, 4, 4]}, pose: [1.1, 0, 2, 0, 0, 0, 1]}
  - {name: back_wall, box: {size: [4, 1, 4]}, pose: [0, 2.6, 2, 0, 0, 0, 1]}     # 0.1 gap behind
  - {name: shelf, box: {size: [10, 10, 1]}, pose: [0, 0, -0.4999, 0, 0, 0, 1]}  # top at 1e-4

friction: {environment: 0.1, robot: 0.9}
dynamics: quasistatic

robot:
  free_spheres: {count: 3, radius: 0.15, patch_contact: true}

start: [0, 0, 2, 0, 0, 0, 1]
goal: {pose: [0, -4, 4, 0, 0, 0, 1], tolerance: 0.7}   # out toward -y and 2 higher

planner:
  refine_enabled: false
  refine_distance: 0.05
  transition_pruning: false
  grasp_measure_length: 1.0
  level_1_reward: CMGLevel1Reward
  level_2_reward: CMGLevel2Reward
  level_2_sampler: env
  rrt:
    max_samples: 50
    goal_bias: 0.7
    extend_translation: 1.0
    extend_rotation_deg: 35
    weight_translation: 1
    weight_rotation: 1
    sampling: {position_lower: [-1, -6, 0], position_upper: [1, 1, 12], so3: true}
  mcts:
    max_time: 5
    l1_first_iterations: 5
    l1_iterations: 3
    l2_first_iterations: 20
    l2_iterations: 5
    final_l2_first_iterations: 50
    final_l2_iterations: 5
