# In-hand reorientation (paper §V-C, Table II) with the reference's active 4-finger hand: one
# finger per side of a ±0.75 cage, z in [-0.625, 0.625] (docs/tasks.md). No environment (the
# reference parks a dummy block at z = -1000).
format: hidex/1
name: inhand_4
description: Flip a cube 180 degrees about y inside a 4-finger cage by finger gaiting.
units: unitless

object:
  shape: {box: {size: [1, 1, 1]}}
  surface_points:
    sample: {count: 100, seed: 0}
  weight: [0, 0, -0.1, 0, 0, 0]
  inertia: {diagonal: [1, 1, 1, 0.167, 0.167, 0.167]}

friction: {environment: 0.3, robot: 0.8}
dynamics: quasistatic

robot:
  free_spheres:
    count: 4
    radius: 0.1
    patch_contact: true
    workspaces:   # world-frame boxes [xmin, xmax, ymin, ymax, zmin, zmax]
      - [-0.75, -0.25, -0.625, 0.625, -0.625, 0.625]
      - [0.25, 0.75, -0.625, 0.625, -0.625, 0.625]
      - [-0.625, 0.625, -0.75, -0.25, -0.625, 0.625]
      - [-0.625, 0.625, 0.25, 0.75, -0.625, 0.625]

start: [0, 0, 0.1, 0, 0, 0, 1]
goal: {pose: [0, 0, 0.1, 0, -1, 0, 0], tolerance: 0.08}   # 180° about y, in place

planner:
  refine_enabled: false
  refine_distance: 0.1
  transition_pruning: false
  grasp_measure_length: -1
  level_1_reward: InhandLevel1Reward
  level_2_reward: InhandLevel2Reward
  level_2_sampler: inhand
  rrt:
    max_samples: 100
    goal_bias: 0.8
    extend_translation: 0.2
    extend_rotation_deg: 20
    weight_translation: 1
    weight_rotation: 1
    # The reference's sampling box, kept as is although wider than each hand's workspace.
    sampling: {position_lower: [-3, -1, 0], position_upper: [4, 1, 4], so3: true}
  mcts:
    max_time: 5
    l1_first_iterations: 10
    l1_iterations: 1
    l2_first_iterations: 10
    l2_iterations: 1
    final_l2_first_iterations: 20
    final_l2_iterations: 5
