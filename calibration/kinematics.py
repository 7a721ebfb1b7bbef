"""Robot-frame kinematics for calibration: no scenario needed, only the rig.

Calibration works in each robot's own frame — the DDHand's hand frame H (both fingers), each
delta robot's local frame — because that is what the joints determine; the rig's frames then
carry robot-frame points into the world. The formulas are the robot models' own
(``hidex.robots.ddhand_kinematics``, ``hidex.robots.linear_delta``) with the rig's geometry.
Every finger gets a frame pose (F, 7): the hand pose twice for the DDHand, the base poses for
the delta array, so the world mapping is one expression for both robots.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from hidex.calibration.fitting import apply_pose, inverse_pose
from hidex.hardware.rig_model import JointMap, RigCalibration
from hidex.errors import HidexError
from hidex.robots.ddhand import DDHandModel
from hidex.robots.ddhand_kinematics import OK as HAND_OK
from hidex.robots.ddhand_kinematics import DDHandGeometry, base_targets, end_points_from_joints, finger_joints
from hidex.robots.linear_delta import LIMIT_SLACK
from hidex.robots.linear_delta import OK as DELTA_OK
from hidex.robots.linear_delta import LinearDeltaGeometry, delta_fk, delta_ik


class HandKinematics:
    """Both DDHand fingers in the hand frame H (metres, hand y = 0 on the rod centre plane)."""

    kind = "ddhand"
    joint_names = DDHandModel.joint_names
    min_spread = 0.05  # rad: a joint moved this much between poses has a measurable sign

    def __init__(self, calibration: RigCalibration):
        self.calibration = calibration
        tip = calibration.hand.fingertip if calibration.hand is not None else None
        base = DDHandGeometry()
        self.geometry = base if tip is None else dataclasses.replace(base, **dataclasses.asdict(tip))
        self.fingers = 2

    @property
    def joint_map(self) -> JointMap:
        return self.calibration.joint_map(4)

    def model_limits(self) -> tuple[np.ndarray, np.ndarray]:
        return self.joint_map.model_limits(*self.geometry.joint_box())

    def local_fk(self, joints: np.ndarray) -> np.ndarray:
        """(T, 2, 3) hand-frame contact points for model joints (T, 4)."""
        g = self.geometry
        end_x, end_z = end_points_from_joints(g, joints)
        x = end_x - g.end_offsets_x
        return np.stack((x, np.zeros_like(x), end_z - g.end_offset_z), axis=-1)

    def local_ik(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Model joints (T, 4) and a per-finger feasibility mask (T, 2) for hand-frame points (T, 2, 3)."""
        g = self.geometry
        p = np.asarray(points, dtype=float).reshape(-1, 2, 3)
        qx, qz = base_targets(g, p[..., 0] + g.end_offsets_x, p[..., 2] + g.end_offset_z)
        theta1, theta2, codes = finger_joints(g, qx, qz)
        joints = np.stack((theta1[:, 0], theta2[:, 0], theta1[:, 1], theta2[:, 1]), axis=1)
        return joints, (codes == HAND_OK) & _within(joints, *self.model_limits(), 2)

    def frame_poses(self) -> np.ndarray:
        hand = self.calibration.hand
        if hand is None:
            raise HidexError(f"{self.calibration.label}: hand.pose: missing; calibrate the hand frame first "
                             "(hidex-calibrate frames)")
        return np.repeat(hand.pose[None], 2, axis=0)


class DeltaKinematics:
    """Each delta robot's fingertip sphere centre in its local frame (metres)."""

    kind = "delta_array"
    min_spread = 0.005  # m

    def __init__(self, calibration: RigCalibration, robots: int):
        self.calibration = calibration
        self.geometry = LinearDeltaGeometry()
        self.fingers = robots
        self.fingertip_length = calibration.deltas.fingertip_length if calibration.deltas is not None else 0.0
        self.joint_names = tuple(f"robot{i + 1}_carriage{k + 1}" for i in range(robots) for k in range(3))

    @property
    def joint_map(self) -> JointMap:
        return self.calibration.joint_map(3 * self.fingers)

    def model_limits(self) -> tuple[np.ndarray, np.ndarray]:
        n = 3 * self.fingers
        g = self.geometry
        return self.joint_map.model_limits(np.full(n, g.carriage_min), np.full(n, g.carriage_max))

    def local_fk(self, joints: np.ndarray) -> np.ndarray:
        """(T, N, 3) local fingertip centres for carriage heights (T, 3N)."""
        platforms = delta_fk(self.geometry, np.asarray(joints, dtype=float).reshape(-1, 3))
        return platforms.reshape(-1, self.fingers, 3) + np.array([0.0, 0.0, self.fingertip_length])

    def local_ik(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p = np.asarray(points, dtype=float).reshape(-1, self.fingers, 3) - np.array([0.0, 0.0, self.fingertip_length])
        heights, code, _ = delta_ik(self.geometry, p.reshape(-1, 3))
        joints = heights.reshape(len(p), -1)
        return joints, (code.reshape(len(p), -1) == DELTA_OK) & _within(joints, *self.model_limits(), self.fingers)

    def frame_poses(self) -> np.ndarray:
        deltas = self.calibration.deltas
        if deltas is None:
            raise HidexError(f"{self.calibration.label}: deltas.base_poses: missing; calibrate the delta frames first "
                             "(hidex-calibrate frames)")
        if deltas.count != self.fingers:
            raise HidexError(f"{self.calibration.label}: deltas.base_poses: {deltas.count} delta base poses, the "
                             f"measurements {self.fingers} robots")
        return deltas.base_poses


RobotKinematics = HandKinematics | DeltaKinematics


def _within(joints: np.ndarray, lower: np.ndarray, upper: np.ndarray, fingers: int) -> np.ndarray:
    """(T, F): every joint of each finger inside its limits."""
    inside = (joints >= lower - LIMIT_SLACK) & (joints <= upper + LIMIT_SLACK)
    return inside.reshape(len(joints), fingers, -1).all(axis=2)


def rig_kinematics(calibration: RigCalibration, robots: int | None = None) -> RobotKinematics:
    """The robot-frame kinematics of a rig (the delta array needs its robot count)."""
    if calibration.kind == "ddhand":
        return HandKinematics(calibration)
    if robots is None:
        robots = calibration.deltas.count if calibration.deltas is not None else (
            calibration.joints.count // 3 if calibration.joints is not None else None)
    if robots is None:
        raise HidexError(f"{calibration.label}: a delta rig without deltas or joints sections does not say how many "
                         "robots it has (give --robots N)")
    return DeltaKinematics(calibration, robots)


def world_points(kin: RobotKinematics, frames: np.ndarray, local: np.ndarray) -> np.ndarray:
    """World points (T, F, 3) from robot-frame points (T, F, 3) and per-finger frames (F, 7)."""
    local = np.asarray(local, dtype=float).reshape(-1, kin.fingers, 3)
    return np.stack([apply_pose(frames[f], local[:, f]) for f in range(kin.fingers)], axis=1)


def local_points(kin: RobotKinematics, frames: np.ndarray, world: np.ndarray) -> np.ndarray:
    """Robot-frame points (T, F, 3) of world points (T, F, 3): the inverse of ``world_points``."""
    world = np.asarray(world, dtype=float).reshape(-1, kin.fingers, 3)
    return np.stack([apply_pose(inverse_pose(frames[f]), world[:, f]) for f in range(kin.fingers)], axis=1)


def readings_to_world(kin: RobotKinematics, readings: np.ndarray) -> np.ndarray:
    """Where the rig says the fingertips are (T, F, 3) for drive-frame joint readings (T, J)."""
    return world_points(kin, kin.frame_poses(), kin.local_fk(kin.joint_map.to_model(readings)))
