"""A randomly miscalibrated copy of a rig: the hidden truth of a mock rig.

Joint zeros get Gaussian offsets (signs kept), every frame a Gaussian shift and a rotation
by a Gaussian rotation vector. Calibrating against a mock with this truth must recover it;
executing with the unperturbed rig shows what the miscalibration does.
"""

from __future__ import annotations


import numpy as np
from scipy.spatial.transform import Rotation

from hidex.calibration.kinematics import HandKinematics, RobotKinematics
from hidex.hardware.rig_model import DeltaFrames, FingertipGeometry, HandFrame, JointMap, RigCalibration

DEFAULT_JOINT_OFFSET = {"ddhand": 0.03, "delta_array": 0.002}  # rad (≈ 1.7°), m
# Frame shifts: the delta's is small because a base more than ~1.5 mm off its nominal axis no
# longer reaches the whole planner cylinder (R 2.4 cm) and the robot model refuses the rig.
DEFAULT_SHIFT = {"ddhand": 0.003, "delta_array": 0.001}  # m
DEFAULT_TILT = 0.01  # rad


def perturb_pose(pose: np.ndarray, shift: float, tilt: float, rng: np.random.Generator) -> np.ndarray:
    rotation = Rotation.from_rotvec(rng.normal(0.0, tilt, 3)) * Rotation.from_quat(pose[3:])
    return np.concatenate((pose[:3] + rng.normal(0.0, shift, 3), rotation.as_quat()))


def perturbed(kin: RobotKinematics, rng: np.random.Generator, joint_offset: float | None = None,
              shift: float | None = None, tilt: float = DEFAULT_TILT) -> RigCalibration:
    c = kin.calibration
    m = kin.joint_map
    std = DEFAULT_JOINT_OFFSET[kin.kind] if joint_offset is None else joint_offset
    shift = DEFAULT_SHIFT[kin.kind] if shift is None else shift
    joints = JointMap(m.sign, m.zero_offset + rng.normal(0.0, std, m.count), m.lower, m.upper)
    frames = np.array([perturb_pose(p, shift, tilt, rng) for p in kin.frame_poses()[: 1 if kin.kind == "ddhand" else None]])
    if isinstance(kin, HandKinematics):
        tip = c.hand.fingertip if c.hand is not None else FingertipGeometry()
        return RigCalibration(c.kind, joints, hand=HandFrame(frames[0], tip))
    return RigCalibration(c.kind, joints, deltas=DeltaFrames(frames, kin.fingertip_length))
