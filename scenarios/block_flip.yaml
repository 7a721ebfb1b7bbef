# Scenario 4 of the paper, "block flipping" (Fig. 3, Table I): the reference task reorient in our
# format. Like the reference folder it uses one fingertip and quasidynamic mechanics (the paper's
# Table I text says two fingertips and quasi-static; docs/tasks.md).
format: hidex/1
name: block_flip
description: Push a cube along the table and tip it 90 degrees over an edge with one fingertip.
units: unitless

object:
  shape: {box: {size: [1, 1, 1]}}
  surface_points:
    sample: {count: 100, seed: 0}   # the reference keeps a random 100 of 400 points on all faces
  weight: [0, 0, -0.1, 0, 0, 0]
  inertia: {diagonal: [1, 1, 1, 0.167, 0.167, 0.167]}

environment:
  - {name: table, box: {size: [10, 10, 1]}, pose: [0, 0, -0.4999, 0, 0, 0, 1]}   # top at 1e-4

friction: {environment: 0.3, robot: 0.8}
dynamics: quasidynamic

robot:
  free_spheres: {count: 1, radius: 0.2, patch_contact: true}

start: [0, 0, 0.5, 0, 0, 0, 1]
goal: {pose: [-0.5, 0, 0.5, 0, 0.7071, 0, 0.7071], tolerance: 0.1}   # 0.5 along -x, +90° about y

planner:
  refine_enabled: true
  refine_distance: 0.1
  transition_pruning: false
  grasp_measure_length: -1
  level_1_reward: CMGLevel1Reward
  level_2_reward: CMGLevel2Reward
  level_2_sampler: env
  rrt:
    max_samples: 100
    goal_bias: 0.7
    extend_translation: 1
    extend_rotation_deg: 120
    weight_translation: 1
    weight_rotation: 1
    sampling: {position_lower: [-2.5, -2.5, 0], position_upper: [2.5, 2.5, 1], so3: true}
  mcts:
    max_time: 5
    l1_first_iterations: 5
    l1_iterations: 3
    l2_first_iterations: 20
    l2_iterations: 5
    final_l2_first_iterations: 20
    final_l2_iterations: 5
