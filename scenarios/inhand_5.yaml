# In-hand reorientation (paper §V-C, Table II) with the reference's 5-finger hand: four fingers
# side by side on the +y side (x from -3 to 3) and a thumb on the -y side (docs/tasks.md).
# No environment.
format: hidex/1
name: inhand_5
description: Flip a long bar 180 degrees about y in a 5-finger hand by finger gaiting.
units: unitless

object:
  shape: {box: {size: [4, 1.2, 1]}}
  surface_points:
    sample: {count: 100, seed: 0}
  weight: [0, 0, -0.1, 0, 0, 0]
  inertia: {diagonal: [1, 1, 1, 0.167, 0.167, 0.167]}

friction: {environment: 0.3, robot: 0.8}
dynamics: quasistatic

robot:
  free_spheres:
    count: 5
    radius: 0.1
    patch_contact: true
    workspaces:   # world-frame boxes [xmin, xmax, ymin, ymax, zmin, zmax]
      - [-3, 0, 0, 1.5, -1, 1]
      - [-2, 1, 0, 1.5, -1, 1]
      - [-1, 2, 0, 1.5, -1, 1]
      - [0, 3, 0, 1.5, -1, 1]
      - [0, 3.5, -1.5, 1, -1, 1]   # thumb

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
