# Example DDHand rig (format: docs/calibration.md). Nominal values: replace them by running
# hidex-calibrate joint-zeros, record, frames and verify on the real hand.
robot: ddhand
can:                            # the link (docs/execution.md)
  interface: socketcan
  channel: can0
  fd: true
  nominal_bitrate: 1000000
  data_bitrate: 5000000
  node_id: 0
joints:                         # drive angle = sign * model angle + zero_offset (rad), joint order:
  sign: [1, 1, 1, 1]            # finger1_theta1, finger1_theta2, finger2_theta1, finger2_theta2
  zero_offset: [0.0, 0.0, 0.0, 0.0]
  lower: [-2.4434, -0.4846, -2.4434, -0.4846]   # rig joint limits (model angles, rad): the measured stops;
  upper: [1.3610, 1.5318, 1.3610, 1.5318]       # they narrow the model's own (here: equal to them)
hand:
  pose: [-0.01, 0.0, 0.083, 0.0, 0.0, 0.0, 1.0]   # hand frame in the planner world, metres (occluded_grasp mounting)
  fingertip:                    # docs/robots.md (Constants), metres
    end_offset_x: 0.01564
    end_offset_z: 0.02863
    tip_radius: 0.002
    rod_length: 0.02
