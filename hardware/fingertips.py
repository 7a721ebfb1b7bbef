"""Fingertip trajectory of a plan: contacts carried along the dense object path, plus relocations.

While the object moves from step i−1 to step i, the fingers of step i−1 stay on their
object-frame contacts, so each finger's world reference point follows the dense poses of
step i's path. At step i's pose, every finger whose contact changes relocates along the
robot model's ``relocation_path`` (one finger at a time, the others holding — pressed first
with the largest of their step i−1 and step i grips and the plan's holding force plus the
rig's hold margin: the load
of a finger that leaves is theirs, seen in physics as occluded_grasp's plate falling back
while the finger that stayed still pressed with its planned 0 N; where two or more leave,
they first ease to their planned forces). A finger
without a contact holds its last position; one that never had any sits at its park point
(a NaN row, which the robot models' IK sends to the park point). With a ``Grip``, held
fingers (and arriving ones, at the end of their approach) are commanded into the object so
that they press with the plan's force. This module is the one place where plan units
become SI.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from hidex.errors import HidexError
from hidex.geometry.pose import rotate_vectors
from hidex.plan import FingerContact, Plan, contact_arrays
from hidex.hardware.config import Grip
from hidex.robots.base import RobotModel, SceneQueries
from hidex.units import METRES_PER_UNIT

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


def _same(a: FingerContact | None, b: FingerContact | None) -> bool:
    if a is None or b is None:
        return a is b
    return bool(np.allclose(a.point, b.point, atol=1e-9) and np.allclose(a.normal, b.normal, atol=1e-9))


def squeezing(points: np.ndarray, normals: np.ndarray, friction: float,
              env_normals: np.ndarray | None = None) -> np.ndarray:
    """(F,) bool: which held fingers can squeeze the object against another held finger or the environment.

    Against a finger: the line between the two contacts lies in both friction cones (inward
    normals, half-angle atan μ), so pushing along it the extra forces cancel and friction holds
    them. Against the environment: one of its contacts faces the finger (inward normals
    opposed within the cone), so the object is pinned between them (a plate pressed on the
    table). Fingers pushing one face of a block across the table have neither: an extra press
    there is a net force the plan does not have (seen in physics: passage_6's block pushed
    ahead of its two pushers until neither touched it). ``env_normals``: inward normals of
    the environment's contacts on the object (object frame). Free fingers (NaN points): False.
    """
    held = np.isfinite(points).all(axis=1)
    cos_cone = float(np.cos(np.arctan(friction))) - 1e-9
    out = np.zeros(len(points), dtype=bool)
    if env_normals is not None and len(env_normals):
        out = held & ((np.nan_to_num(normals) @ np.asarray(env_normals, dtype=float).T) <= -cos_cone).any(axis=1)
    for k in np.flatnonzero(held & ~out):
        line = points[held] - points[k]
        length = np.linalg.norm(line, axis=1)
        apart = length > 1e-9
        line, others = line[apart] / length[apart, None], normals[held][apart]
        out[k] = bool(((line @ normals[k] >= cos_cone) & (np.einsum("ij,ij->i", line, others) <= -cos_cone)).any())
    return out


def _staying(env_mode: list[int] | None, count: int) -> np.ndarray:
    """(count,) bool: the step's environment contacts the object keeps (cs mode 0; all without a mode)."""
    if env_mode is None or len(env_mode) != count:
        return np.ones(count, dtype=bool)
    return np.asarray(env_mode) == 0


def grip_depths(plan: Plan, robot: RobotModel, grip: Grip | None, friction: float | None = None) -> np.ndarray:
    """(T, F) plan units: how far each finger held from step t on is commanded into the object
    along its contact's inward normal (negative: held off it), so that it presses with the plan's force.

    depth = min(max(f·n, floor), max_force) / stiffness − contact_overlap, with f the finger's
    planned force (world, at step t) and n its inward normal there. The planned forces have room in
    the friction cones, but a force of almost nothing has no room to give, so a grasp gets a floor: while two or more
    fingers hold the object, each that can squeeze it (``squeezing`` with the fingertip
    friction ``friction``: against another finger or the environment) presses with at least
    ``grip.min_force``; so does a lone finger that pins the object against an environment
    contact the step keeps (cs mode 0; occluded_grasp's plate lifted by one finger's friction
    against the block, both cones at their boundary, slid out under the planned force). A lone
    finger with no such contact, or one pushing beside another, presses with its planned
    force only, since pressing harder pushes the object off its plan (seen in physics: a plate
    pivoting on its edge, a block pushed ahead). ``friction=None``: every finger of a grasp of
    two or more squeezes. Only the normal part is commanded: a tangential offset would drag the object
    along with a sticking finger. Without a grip: 0, the plan's own reference points.
    """
    depths = np.zeros((len(plan.steps), plan.finger_count))
    if grip is None:
        return depths
    metres = METRES_PER_UNIT[plan.units]
    overlap = float(getattr(robot, "contact_overlap", 0.0))
    for t, st in enumerate(plan.steps):
        points, normals = contact_arrays(st.fingers)
        held = np.isfinite(points).all(axis=1)
        env_normals = np.array([c["normal"] for c in st.env_contacts], dtype=float).reshape(-1, 3)
        if friction is None:
            grasp = held & (held.sum() >= 2)
        elif held.sum() >= 2:
            grasp = squeezing(points, normals, friction, env_normals)
        else:  # a lone finger pins the object only against environment contacts that stay
            grasp = squeezing(points, normals, friction, env_normals[_staying(st.env_mode, len(env_normals))])
        floors = np.where(grasp, grip.min_force, 0.0)
        for k, (contact, force) in enumerate(zip(st.fingers, st.forces)):
            if contact is None:
                continue
            pressing = min(max(normal_force(st.pose, contact, force), floors[k]), grip.max_force)
            depths[t, k] = pressing / grip.stiffness / metres - overlap
    return depths


def holding_depths(plan: Plan, robot: RobotModel, grip: Grip | None) -> np.ndarray:
    """(T, F) plan units: how far each finger that stays while others relocate into step t is
    commanded into the object so that it presses with the plan's holding force (``holding_forces``)
    and ``grip.hold_margin`` more, at most ``grip.max_force``; −inf where the plan has none (the
    step grips apply alone). The margin: open loop the object has drifted from its planned pose by
    then, and a finger it drifted away from loses its press first (docs/execution.md, Grip)."""
    depths = np.full((len(plan.steps), plan.finger_count), -np.inf)
    if grip is None:
        return depths
    metres = METRES_PER_UNIT[plan.units]
    overlap = float(getattr(robot, "contact_overlap", 0.0))
    for t, st in enumerate(plan.steps):
        if st.holding_forces is None or t == 0:
            continue
        for k, (contact, force) in enumerate(zip(plan.steps[t - 1].fingers, st.holding_forces)):
            if contact is not None and force is not None:
                pressing = min(normal_force(st.pose, contact, force) + grip.hold_margin, grip.max_force)
                depths[t, k] = pressing / grip.stiffness / metres - overlap
    return depths


def normal_force(pose: np.ndarray, contact: FingerContact, force: np.ndarray | None) -> float:
    """The part of a world-frame finger force along the contact's inward normal at ``pose``."""
    return 0.0 if force is None else float(np.dot(force, rotate_vectors(pose, contact.normal)))


def fingertip_path(plan: Plan, robot: RobotModel, scene: SceneQueries | None, grip: Grip | None = None,
                   friction: float | None = None) -> FingertipPath:
    """The world fingertip waypoints (metres) a robot follows to execute ``plan``.

    ``grip``: held fingers press as ``grip_depths`` says with the fingertip friction ``friction``
    (None: on the planned reference points).
    """

    def gripping(pose: np.ndarray, points: np.ndarray, normals: np.ndarray, depth: np.ndarray):
        """Commanded reference points (F, 3) and the grip's shift in them."""
        tips = np.asarray(robot.fingertip_positions(pose, points, normals), dtype=float)
        shift = np.nan_to_num(depth[:, None] * rotate_vectors(pose, normals))
        return tips + shift, shift

    if plan.units not in METRES_PER_UNIT:
        raise PlanExecutionError(f"plan: unknown length unit '{plan.units}'")
    metres = METRES_PER_UNIT[plan.units]
    if robot.finger_count != plan.finger_count:
        raise PlanExecutionError(f"plan has {plan.finger_count} fingers, the {robot.kind} has {robot.finger_count}")
    depths = grip_depths(plan, robot, grip, friction)
    planned = grip_depths(plan, robot, None if grip is None else replace(grip, min_force=0.0), friction)
    holds = holding_depths(plan, robot, grip)
    first = plan.steps[0]
    tips, shift = gripping(first.pose, *contact_arrays(first.fingers), depths[0])
    rows, shifts, steps, kinds, poses = [], [], [], [], []

    def add(step: int, kind: int, pose: np.ndarray) -> None:
        rows.append(tips.copy())
        shifts.append(shift.copy())
        steps.append(step)
        kinds.append(kind)
        poses.append(pose)

    add(0, OBJECT_MOTION, first.pose)
    for i in range(1, len(plan.steps)):
        held = plan.steps[i - 1].fingers
        points, normals = contact_arrays(held)
        active = np.array([f is not None for f in held])
        for pose in plan.steps[i].path[1:]:
            moved, moved_shift = gripping(pose, points, normals, depths[i - 1])
            tips[active], shift[active] = moved[active], moved_shift[active]
            add(i, OBJECT_MOTION, pose)
        pose = plan.steps[i].pose
        changing = [not _same(before, after) for before, after in zip(held, plan.steps[i].fingers)]
        staying = active & ~np.array(changing)
        leaving = active & np.array(changing)
        # the fingers that stay take over the load first; where two or more leave, one by one, the
        # leavers first ease to their planned forces: a floor pressed on alone pushes the object away
        # (docs/execution.md, Grip)
        target = np.where(staying, np.maximum.reduce([depths[i - 1], depths[i], holds[i]]), depths[i - 1])
        if leaving.sum() >= 2:
            target = np.where(leaving, np.minimum(depths[i - 1], planned[i - 1]), target)
        adjust = active & (np.abs(target - depths[i - 1]) > 1e-12)
        if any(changing) and adjust.any():
            pressed, pressed_shift = gripping(pose, points, normals, target)
            tips[adjust], shift[adjust] = pressed[adjust], pressed_shift[adjust]
            add(i, RELOCATION, pose)
        for f, (before, after) in enumerate(zip(held, plan.steps[i].fingers)):
            if not changing[f]:
                continue
            start = None if before is None else (before.point, before.normal)
            end = None if after is None else (after.point, after.normal)
            free = tips[f] - shift[f] if before is None and np.isfinite(tips[f]).all() else None
            path = robot.relocation_path(pose, f, start, end, scene, free_position=free)
            if path is None:
                raise PlanExecutionError(f"plan step {i}: no feasible relocation path for finger {f + 1}")
            path = np.array(path, dtype=float)
            shift[f] = 0.0
            for waypoint in path[1:-1]:
                tips[f] = waypoint
                add(i, RELOCATION, pose)
            tips[f] = path[-1]
            if after is not None:  # the approach ends pressing like the held fingers
                arrived, arrived_shift = gripping(pose, *contact_arrays(plan.steps[i].fingers), depths[i])
                tips[f], shift[f] = arrived[f], arrived_shift[f]
            if len(path) > 1:
                add(i, RELOCATION, pose)
    points = _reachable_grip(robot, np.array(rows) * metres, np.array(shifts) * metres)
    return FingertipPath(points, np.array(steps), np.array(kinds), np.array(poses, dtype=float))


def _reachable_grip(robot: RobotModel, points: np.ndarray, shifts: np.ndarray) -> np.ndarray:
    """``points`` (K, F, 3) m, with the grip's ``shifts`` taken back wherever a shifted fingertip is
    out of the robot's reach (the planner checked the reference points; the grip is a bonus)."""
    shifted = np.flatnonzero(np.abs(shifts).sum(axis=2).ravel() > 0)
    if shifted.size == 0:
        return points
    K, F, _ = points.shape
    alone = np.full((shifted.size, F, 3), np.nan)  # each shifted fingertip alone, the others parked
    alone[np.arange(shifted.size), shifted % F] = points.reshape(-1, 3)[shifted]
    out = points.reshape(-1, 3).copy()
    bad = shifted[~robot.inverse_kinematics(alone).ok]
    out[bad] -= shifts.reshape(-1, 3)[bad]
    return out.reshape(K, F, 3)
