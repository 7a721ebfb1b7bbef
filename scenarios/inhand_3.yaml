# In-hand reorientation (paper §V-C, Table II) with the reference's 3-finger hand: three finger
# workspaces 120° apart around the z axis, z in [0, 2] (docs/tasks.md). No palm, no environment.
# The object sits at the middle of the workspace height (z = 1); the reference yaml's start
# z = 0.1 belongs to its 4-finger hand.
format: hidex/1
name: inhand_3
description: Flip a cylinder 180 degrees about y inside a 3-finger hand by finger gaiting.
units: unitless

object:
  shape: {cylinder: {radius: 0.7, height: 1.4}}
  surface_points:
    sample: {count: 100, seed: 0}
  weight: [0, 0, -0.1, 0, 0, 0]
  inertia: {diagonal: [1, 1, 1, 0.167, 0.167, 0.167]}

friction: {environment: 0.3, robot: 0.8}
dynamics: quasistatic

robot:
  free_spheres:
    count: 3
    radius: 0.1
    patch_contact: true
    workspaces:   # world-frame boxes [xmin, xmax, ymin, ymax, zmin, zmax]
      - [-0.8, 0.8, 0.2, 1.8, 0, 2]
      - [0.065, 1.665, -1.3, 0.3, 0, 2]
      - [-1.665, -0.065, -1.3, 0.3, 0, 2]

start: [0, 0, 1, 0, 0, 0, 1]
goal: {pose: [0, 0, 1, 0, -1, 0, 0], tolerance: 0.08}   # 180° about y, in place

planner:
  refine_enabled: false
  refine_distance: 0.1
  # The reference sets true for its 3-finger hand; measured here (shipped start/goal, seeds 0-2,
  # 10 s) it solves 0/3 with it and 3/3 without (first solution 1.1-6 s): each extension searches
  # 50 x 50 finger sets, and Level 2 already makes the regrasps feasible.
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
