"""The robot model a calibrated rig executes with: ``calibrated_robot(scenario, calibration)``.

The plan lives in the world; calibration only changes how world fingertips become joints.
So the planner side (fingertip positions, relocation paths, workspace checks) stays the
scenario's nominal model, and the execution side — ``inverse_kinematics``,
``forward_kinematics``, ``joint_limits`` — goes through the rig: the measured hand pose or
delta base poses (full rotations), the rig's fingertip geometry, and the joint map, so joints
are in the **drive frame** (``drive = sign · model + zero_offset``) the device speaks. The
kinematics are the ones the fits use (``kinematics.py``), so what calibration measured is
exactly what execution applies. Keeping the nominal model for the planner side matters: its
relocation walk fails for a hand yawed by as little as 0.01 rad, and its delta model refuses
a base more than ~1.5 mm off its nominal axis (the whole cylinder no longer reachable), while
the pre-flight IK on every waypoint is the real test of whether this rig can execute the plan.
"""

from __future__ import annotations

import numpy as np

from hidex.calibration.kinematics import RobotKinematics, local_points, rig_kinematics, world_points
from hidex.hardware.rig_model import RigCalibration
from hidex.errors import HidexError
from hidex.robots import make_robot
from hidex.robots.base import IKResult, RobotModel
from hidex.scenario.model import Scenario


class CalibratedRobot:
    """``nominal`` for planning, the rig's kinematics (``kin`` with its frames) for the joints."""

    def __init__(self, nominal: RobotModel, kin: RobotKinematics, frames: np.ndarray):
        self.nominal = nominal
        self.kin = kin
        self.frames = frames  # (F, 7) per-finger robot frames in the world, metres
        self._park = nominal.park_positions() * nominal.metres_per_unit  # world, metres

    def __getattr__(self, name: str):
        return getattr(self.nominal, name)

    def joint_limits(self) -> tuple[np.ndarray, np.ndarray]:
        return self.kin.joint_map.drive_limits(*self.kin.model_limits())

    def inverse_kinematics(self, fingertips: np.ndarray) -> IKResult:
        """Drive-frame joints for world fingertips (T, F, 3) in metres; NaN rows go to the park points."""
        tips = np.asarray(fingertips, dtype=float).reshape(-1, self.kin.fingers, 3)
        tips = np.where(np.isfinite(tips).all(axis=-1, keepdims=True), tips, self._park)
        joints, ok = self.kin.local_ik(local_points(self.kin, self.frames, tips))
        reasons = [""] * len(tips)
        for t in np.flatnonzero(~ok.all(axis=1)):
            f = int(np.argmin(ok[t]))
            reasons[t] = (f"finger {f + 1}: {np.round(tips[t, f] * 1e3, 2).tolist()} mm (world) is outside the "
                          "calibrated rig's reach or joint limits")
        return IKResult(self.kin.joint_map.to_drive(joints), ok.all(axis=1), tuple(reasons))

    def forward_kinematics(self, joints: np.ndarray) -> np.ndarray:
        """World fingertips (T, F, 3) in metres for drive-frame joints (T, J)."""
        return world_points(self.kin, self.frames, self.kin.local_fk(self.kin.joint_map.to_model(joints)))


def calibrated_robot(scenario: Scenario, calibration: RigCalibration | None) -> RobotModel:
    """The execution model of ``scenario``'s robot on a rig with ``calibration`` (None: nominal).

    A rig without frames takes them from the scenario (hand pose; the model's default delta rig).
    """
    nominal = make_robot(scenario)
    if calibration is None:
        return nominal
    if scenario.robot.kind != calibration.kind:
        raise HidexError(f"{calibration.label}: the rig is calibrated for a {calibration.kind}, scenario {scenario.name} uses a "
                         f"{scenario.robot.kind}")
    kin = rig_kinematics(calibration, nominal.finger_count)
    if kin.joint_map.count != len(nominal.joint_names):
        raise HidexError(f"{calibration.label}: joints: the rig's joints list {kin.joint_map.count} joints, scenario {scenario.name}'s robot has "
                         f"{len(nominal.joint_names)}")
    measured = calibration.hand is not None or calibration.deltas is not None
    return CalibratedRobot(nominal, kin, kin.frame_poses() if measured else nominal_frames(nominal, kin))


def nominal_frames(nominal: RobotModel, kin: RobotKinematics) -> np.ndarray:
    """The scenario's frames (F, 7) in metres: the hand pose, or each robot's default base."""
    if kin.kind == "ddhand":
        pose = np.asarray(nominal.spec.hand_pose, dtype=float).copy()
        pose[:3] /= nominal.scale
        return np.repeat(pose[None], 2, axis=0)
    origins = nominal.locations * nominal.metres_per_unit + np.array([r.base_offset for r in nominal.rigs])
    return np.column_stack((origins, np.tile([0.0, 0.0, 0.0, 1.0], (len(origins), 1))))
