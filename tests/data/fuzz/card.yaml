# A frozen copy of the shipped pick_card for the fuzz tests (card_plan.json was planned for it: seed 1).
format: hidex/1
name: fuzz_card
description: Pull a thin card to the table edge until it overhangs, then pinch it and lift it upright.
units: unitless

object:
  shape: {box: {size: [2, 2, 0.5]}}
  surface_points:
    # Top and bottom faces just inside the +x edge: a pinch only works once that edge overhangs.
    points:
      - [0.75, 0, 0.25, 0, 0, -1]
      - [0.75, 0, -0.25, 0, 0, 1]
      - [0.85, 0, 0.25, 0, 0, -1]
      - [0.85, 0, -0.25, 0, 0, 1]
  weight: [0, 0, -0.1, 0, 0, 0]
  inertia: {diagonal: [1, 1, 1, 0.167, 0.167, 0.167]}

environment:
  - {name: table, box: {size: [4, 4, 0.2]}, pose: [0, 0, -0.0999, 0, 0, 0, 1]}   # top at 1e-4

friction: {environment: 0.2, robot: 0.7}
dynamics: quasistatic

robot:
  free_spheres: {count: 2, radius: 0.15, patch_contact: true}

start: [0, 0, 0.25, 0, 0, 0, 1]
goal: {pose: [2.5, 0, 1.5, 0, -0.7071, 0, 0.7071], tolerance: 0.35}   # upright, past the table edge

planner:
  characteristic_length: 1
  refine_enabled: false
  refine_distance: 0.5
  transition_pruning: false
  grasp_measure_length: 0.25
  level_1_reward: CMGLevel1Reward
  level_2_reward: CMGLevel2Reward
  level_2_sampler: env
  rrt:
    max_samples: 50
    goal_bias: 0.7
    extend_translation: 0.75
    extend_rotation_deg: 35
    weight_translation: 1
    weight_rotation: 0.4
    sampling: {position_lower: [-1, -1, 0], position_upper: [5, 1, 0.5], so3: true}
  mcts:
    max_time: 5
    l1_first_iterations: 5
    l1_iterations: 3
    l2_first_iterations: 20
    l2_iterations: 5
    final_l2_first_iterations: 50
    final_l2_iterations: 5
