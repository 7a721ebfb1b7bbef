"""Level 3: check the mechanics of the final trajectory step by step and compute the controls.

The paper's Level 3 outputs, per step, the robot positions and optimal contact forces as
the control u(t); the reference only checks feasibility. Here each step gets the
fingertip reference points from the robot model and the most interior contact forces of the
fingers on the object (``mechanics.interior.interior_forces``: the least fraction of friction
on every sticking contact, within the scenario's ``max_finger_force``), in the world frame;
and where fingers relocate, the forces the fingers that stay press with meanwhile (the
relocation check's balance).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hidex.geometry.pose import rotate_vectors
from hidex.mechanics.forces import ForceProblem, optimal_forces
from hidex.mechanics.interior import interior_forces
from hidex.plan import FingerContact, Plan, PlanStep
from hidex.search.fingers import FingerSet, is_free, relocating, staying
from hidex.search.level2 import L2Node, Level2, fingers_per_step
from hidex.search.states import ObjectState
from hidex.search.task import Task


# Without a finger force bound (planner.max_finger_force 0) the controls squeeze with at most this
# many object weights per finger: friction room is bought with squeeze, and an unbounded squeeze
# would buy it with forces no robot presses.
SQUEEZE_WEIGHTS = 2.0


def squeeze_bound(task: Task) -> float:
    """The most one finger presses in the controls: the scenario's bound, else SQUEEZE_WEIGHTS weights."""
    if task.max_finger_force > 0:
        return task.max_finger_force
    return SQUEEZE_WEIGHTS * float(np.linalg.norm(task.scenario.object.weight[:3]))


@dataclass(frozen=True)
class StepCheck:
    t: int
    ok: bool
    reason: str = ""


def history_of(fingers: list[FingerSet], n: int) -> list[tuple[int, FingerSet]]:
    """The actions [(t, fingers), …] from all-free that produce a per-step finger sequence of n fingers."""
    out: list[tuple[int, FingerSet]] = [(0, (-1,) * n)]
    for t, f in enumerate(fingers):
        if f != out[-1][1]:
            out.append((t, f))
    return out


def check_steps(l2: Level2, path: list[L2Node]) -> list[StepCheck]:
    """Re-check every step: the fingers hold the object from t to t+1, and every relocation is valid."""
    T = l2.T
    fingers = fingers_per_step(path, T)
    out = []
    for t in range(T):
        if not l2.finger_valid(fingers[t], t):
            out.append(StepCheck(t, False, f"fingers {fingers[t]} cannot hold the object at step {t}"))
            continue
        free = l2.free_positions(history_of(fingers[:t], l2.task.n_fingers))
        before = fingers[t - 1] if t > 0 else l2.root.fingers
        if fingers[t] != before and not l2.transition_valid(before, fingers[t], t, free):
            out.append(StepCheck(t, False, f"relocation {before} → {fingers[t]} infeasible at step {t}"))
            continue
        out.append(StepCheck(t, True))
    return out


def _finger_forces(task: Task, fingers: FingerSet, state: ObjectState, mode: tuple[int, ...],
                   twist: np.ndarray) -> list[np.ndarray | None]:
    """World-frame net force of each finger on the object (None for free fingers or when none balances)."""
    out: list[np.ndarray | None] = [None] * task.n_fingers
    if is_free(fingers):
        return out
    a = task.assignment(fingers)
    pts, nrm, owner = task.point_contacts(state.pose, a.points, a.normals)
    problem = ForceProblem(state.contacts, mode, pts, nrm, task.external_wrench(state.pose), task.mu_env,
                           task.mu_robot, task.sliding_twist(mode, twist, len(state.contacts)))
    forces = interior_forces(problem, np.asarray(owner), squeeze_bound(task)) or optimal_forces(problem)
    if forces is None:
        return out
    world = rotate_vectors(state.pose, forces.robot)
    for k in range(task.n_fingers):
        if fingers[k] >= 0:
            out[k] = world[np.asarray(owner) == k].sum(axis=0)
    return out


def _holding_forces(task: Task, before: FingerSet, after: FingerSet,
                    state: ObjectState) -> list[np.ndarray | None] | None:
    """While fingers relocate from ``before`` to ``after`` at ``state``: the force each finger that
    stays presses to hold the object still with the environment sticking (None for the others);
    None when no finger relocates. The execution presses with them while the others move."""
    if not relocating(before, after):
        return None
    sticking = (0,) * (3 * len(state.contacts))
    return _finger_forces(task, staying(before, after), state, sticking, np.zeros(6))


def _margins(l2: Level2, fingers: FingerSet, t: int, before: FingerSet | None) -> dict[str, float | None]:
    """The step's friction margins (``hidex.search.margins``) as the plan file records them."""
    m = l2.margins.step(fingers, t, before if before is not None and before != fingers else None)
    return {"friction": m.friction, "holding_friction": m.holding_friction}


def build_steps(task: Task, l2: Level2, path: list[L2Node]) -> list[PlanStep]:
    traj = l2.traj
    fingers = fingers_per_step(path, len(traj))
    steps = []
    for t, state in enumerate(traj):
        f = fingers[t]
        a = task.assignment(f)
        tips = task.fingertip_positions(state.pose, a.points, a.normals)
        check = l2.steps[t]
        steps.append(
            PlanStep(
                pose=state.pose,
                env_contacts=state.contacts.to_json(),
                env_mode=list(state.mode) if state.mode is not None else None,
                fingers=[
                    None if i < 0 else FingerContact(task.surface_points[i], task.surface_normals[i]) for i in f
                ],
                fingertips=[None if i < 0 else tips[k] for k, i in enumerate(f)],
                forces=_finger_forces(task, f, state, check.qs_mode, check.twist),
                path=np.asarray(state.path).reshape(-1, 7),
                holding_forces=None if t == 0 else _holding_forces(task, fingers[t - 1], f, state),
                margins=_margins(l2, f, t, fingers[t - 1] if t > 0 else None),
            )
        )
    return steps


def make_plan(task: Task, l2: Level2, path: list[L2Node], seed: int, planner: dict, statistics: dict) -> Plan:
    scn = task.scenario
    return Plan(
        scenario_name=scn.name,
        scenario_hash=scn.content_hash,
        robot=scn.robot.kind,
        units=scn.units,
        finger_count=task.n_fingers,
        seed=seed,
        steps=build_steps(task, l2, path),
        planner=planner,
        statistics=statistics,
    )
