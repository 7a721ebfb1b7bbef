"""Shared helpers for the execution-stack tests: a stand-in DDHand kinematics and reference paths.

The stand-in implements the execution half of ``RobotModel`` (robots.md §2.4–2.5) on the
linkage end points E1, E2 (metres, hand frame): that is what the reference DDHand plans
store in their first four columns, so their joint paths can be built without the
planner-side robot model.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hidex.hardware.retiming import KinematicLimits
from hidex.hardware.config import default_config
from hidex.robots.base import IKResult

LINK_A, LINK_B, HALF_SPACING = 0.050, 0.030, 0.037
THETA1_MIN = np.deg2rad(-140.0)
THETA2_RANGE = np.deg2rad([-27.8, 87.8])
DDHAND_TASKS = ("ddhand_flip_pinch", "ddhand_occluded_grasp", "ddhand_peg_in_hole_side",
                "ddhand_peg_in_hole_upward", "ddhand_push_reorient")


class EndPointHand:
    """Two mirrored 2-link fingers; 'fingertips' are the linkage end points (x, 0, z) in metres."""

    finger_count = 2
    joint_names = ("f1_theta1", "f1_theta2", "f2_theta1", "f2_theta2")

    def joint_limits(self) -> tuple[np.ndarray, np.ndarray]:
        lo = np.array([THETA1_MIN, THETA2_RANGE[0], THETA1_MIN, THETA2_RANGE[0]])
        hi = np.array([0.0, THETA2_RANGE[1], 0.0, THETA2_RANGE[1]])
        return lo, hi

    def inverse_kinematics(self, fingertips: np.ndarray) -> IKResult:
        tips = np.asarray(fingertips, dtype=float)
        qx = np.stack([tips[:, 0, 0] + HALF_SPACING, HALF_SPACING - tips[:, 1, 0]], axis=1)
        qz = tips[:, :, 2]
        rho2 = qx**2 + qz**2
        ok = ((rho2 > (LINK_A - LINK_B) ** 2) & (rho2 < (LINK_A + LINK_B) ** 2)).all(axis=1)
        phi = np.arccos(np.clip((rho2 - LINK_A**2 - LINK_B**2) / (2 * LINK_A * LINK_B), -1, 1))
        t1 = np.arctan2(qz, qx) - np.arctan2(LINK_B * np.sin(phi), LINK_A + LINK_B * np.cos(phi))
        joints = np.stack([t1[:, 0], t1[:, 0] + phi[:, 0], t1[:, 1], t1[:, 1] + phi[:, 1]], axis=1)
        return IKResult(joints, ok, tuple("" if k else "unreachable" for k in ok))

    def forward_kinematics(self, joints: np.ndarray) -> np.ndarray:
        j = np.asarray(joints, dtype=float)
        x = LINK_A * np.cos(j[:, [0, 2]]) + LINK_B * np.cos(j[:, [1, 3]])
        z = LINK_A * np.sin(j[:, [0, 2]]) + LINK_B * np.sin(j[:, [1, 3]])
        out = np.zeros((len(j), 2, 3))
        out[:, 0, 0] = x[:, 0] - HALF_SPACING
        out[:, 1, 0] = HALF_SPACING - x[:, 1]
        out[:, :, 2] = z
        return out


def reference_end_points(reference_data: Path, task: str) -> np.ndarray:
    """(K, 2, 3) linkage end points of a reference DDHand plan (output.csv columns 1-4), metres."""
    rows = np.loadtxt(reference_data / "ddhand_tasks" / task / "output.csv", delimiter=",", usecols=(0, 1, 2, 3))
    tips = np.zeros((len(rows), 2, 3))
    tips[:, 0, 0], tips[:, 0, 2], tips[:, 1, 0], tips[:, 1, 2] = rows.T
    return tips


def reference_joint_path(reference_data: Path, task: str) -> np.ndarray:
    ik = EndPointHand().inverse_kinematics(reference_end_points(reference_data, task))
    assert ik.ok.all()
    return ik.joints


def ddhand_limits() -> KinematicLimits:
    lo, hi = EndPointHand().joint_limits()
    return KinematicLimits.build(lo, hi, default_config("ddhand").limits)


def delta_joint_path(robots: int = 6, waypoints: int = 12, seed: int = 0) -> np.ndarray:
    """A smooth random carriage-height path (K, 3·robots) inside the actuator stroke, metres."""
    rng = np.random.default_rng(seed)
    base = rng.uniform(0.03, 0.07, size=3 * robots)
    phase = rng.uniform(0, 2 * np.pi, size=3 * robots)
    s = np.linspace(0, 1, waypoints)[:, None]
    return base + 0.01 * np.sin(2 * np.pi * s + phase) - 0.01 * np.sin(phase)


def test_end_point_hand_round_trips_every_reference_plan(reference_data):
    hand = EndPointHand()
    lo, hi = hand.joint_limits()
    for task in DDHAND_TASKS:
        tips = reference_end_points(reference_data, task)
        ik = hand.inverse_kinematics(tips)
        assert ik.ok.all(), task
        assert np.allclose(hand.forward_kinematics(ik.joints), tips, atol=1e-12)
        assert np.all(ik.joints >= lo) and np.all(ik.joints <= hi), task
