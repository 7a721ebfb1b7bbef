# Example delta-array rig for the six robots of passage_6 (format: docs/calibration.md).
# Nominal values: replace them by running hidex-calibrate carriage-offsets, record, frames and verify.
robot: delta_array
serial:
  port: /dev/ttyUSB0
  baudrate: 57600
stream:
  module_ids: [1, 2]            # robots 1-4 on module 1, robots 5-6 on module 2
joints:                         # drive height = sign * model height + zero_offset (m), 3 carriages per robot
  sign: [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]
  zero_offset: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
deltas:
  fingertip_length: 0.0         # fingertip sphere centre above the platform centre, m
  base_poses:                   # each robot's local frame in the planner world, metres (plan robot order)
    - [0.0, -0.02165, -0.0543953, 0.0, 0.0, 0.0, 1.0]
    - [0.086602, -0.02165, -0.0543953, 0.0, 0.0, 0.0, 1.0]
    - [0.0, -0.09665, -0.0543953, 0.0, 0.0, 0.0, 1.0]
    - [0.086602, -0.09665, -0.0543953, 0.0, 0.0, 0.0, 1.0]
    - [0.0, -0.05914, -0.0543953, 0.0, 0.0, 0.0, 1.0]
    - [0.086602, -0.05914, -0.0543953, 0.0, 0.0, 0.0, 1.0]
