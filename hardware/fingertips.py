"""Fingertip trajectory of a plan: contacts carried along the dense object path, plus relocations.

While the object moves from step i−1 to step i, the fingers of step i−1 stay on their
object-frame contacts, so each finger's world reference point follows the dense poses of
step i's path. At step i's pose, every finger whose contact changes relocates along the
robot model's ``relocation_path`` (one finger at a time, the others holding). A finger
without a contact holds its last position; one that never had any sits at its park point
(a NaN row, which the robot models' IK sends to the park point). This module is the one
place where plan units become SI.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hidex.errors import HidexError
from hidex.geometry.pose import rotate_vectors
from hidex.plan import FingerContact, Plan
from hidex.robots.base import RobotModel, SceneQueries
from hidex.scenario.model import METRES_PER_UNIT

OBJECT_MOTION = 0
RELOCATION = 1


class PlanExecutionError(HidexError):
    """A plan that cannot be executed on this robot (unreachable, no relocation path, wrong robot)."""


@dataclass(frozen=True)
class FingertipPath:
    points: np.ndarray  # (K, F, 3) world reference points, metres; NaN = parked
    step: np.ndarray  # (K,) plan step each waypoint belongs to
    kind: np.ndarray  # (K,) OBJECT_MOTION or RELOCATION
    object_poses: np.ndarray  # (K, 7) object pose at each waypoint, as in the plan (plan units)

    def __len__(self) -> int:
        return len(self.points)


def _contact_arrays(fingers: list[FingerContact | None]) -> tuple[np.ndarray, np.ndarray]:
    n = len(fingers)
    points, normals = np.full((n, 3), np.nan), np.zeros((n, 3))
    for k, f in enumerate(fingers):
        if f is not None:
            points[k], normals[k] = f.point, f.normal
    return points, normals


def _same(a: FingerContact | None, b: FingerContact | None) -> bool:
    if a is None or b is None:
        return a is b
    return bool(np.allclose(a.point, b.point, atol=1e-9) and np.allclose(a.normal, b.normal, atol=1e-9))


def fingertip_path(plan: Plan, robot: RobotModel, scene: SceneQueries | None, preload: float = 0.0) -> FingertipPath:
    """The world fingertip waypoints (metres) a robot follows to execute ``plan``.

    ``preload`` (plan units): fingers holding the object are commanded this far into it along
    the contact's inward normal while the object moves, so a position-controlled finger
    presses with its servo's stiffness × preload (docs/simulation.md: grip preload).
    """

    def gripping(pose: np.ndarray, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        tips = np.asarray(robot.fingertip_positions(pose, points, normals), dtype=float)
        return tips + preload * rotate_vectors(pose, normals) if preload else tips

    if plan.units not in METRES_PER_UNIT:
        raise PlanExecutionError(f"plan: unknown length unit '{plan.units}'")
    metres = METRES_PER_UNIT[plan.units]
    if robot.finger_count != plan.finger_count:
        raise PlanExecutionError(f"plan has {plan.finger_count} fingers, the {robot.kind} has {robot.finger_count}")
    first = plan.steps[0]
    tips = gripping(first.pose, *_contact_arrays(first.fingers))
    rows, steps, kinds, poses = [], [], [], []

    def add(step: int, kind: int, pose: np.ndarray) -> None:
        rows.append(tips.copy())
        steps.append(step)
        kinds.append(kind)
        poses.append(pose)

    add(0, OBJECT_MOTION, first.pose)
    for i in range(1, len(plan.steps)):
        held = plan.steps[i - 1].fingers
        points, normals = _contact_arrays(held)
        active = np.array([f is not None for f in held])
        for pose in plan.steps[i].path[1:]:
            moved = gripping(pose, points, normals)
            tips[active] = moved[active]
            add(i, OBJECT_MOTION, pose)
        pose = plan.steps[i].pose
        for f, (before, after) in enumerate(zip(held, plan.steps[i].fingers)):
            if _same(before, after):
                continue
            start = None if before is None else (before.point, before.normal)
            end = None if after is None else (after.point, after.normal)
            free = tips[f].copy() if before is None and np.isfinite(tips[f]).all() else None
            path = robot.relocation_path(pose, f, start, end, scene, free_position=free)
            if path is None:
                raise PlanExecutionError(f"plan step {i}: no feasible relocation path for finger {f + 1}")
            for waypoint in np.asarray(path, dtype=float)[1:]:
                tips[f] = waypoint
                add(i, RELOCATION, pose)
    return FingertipPath(np.array(rows) * metres, np.array(steps), np.array(kinds), np.array(poses, dtype=float))
