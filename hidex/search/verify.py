"""Re-check a plan against its scenario from scratch (``hidex-plan --verify``, ``hidex-run``'s preflight).

Nothing of the planner's state is reused: contacts and modes are recomputed from the
plan's poses, and every step's fingers are checked again for reach, collision,
relocation and the task mechanics. Then what the execution stack acts on is checked
against them: the commanded fingertips, each finger's force (finite, inside its friction
cone, within the robot's force bound) and, with the environment forces the step's mode
allows, the balance of the object; the holding forces of relocations likewise; the stored
environment contacts against the scene's; the mode against the motion. Any forces that
satisfy the mechanics pass, not only the ones the planner would compute. Every plan the
planner returns must pass (docs/plan-format.md, "What --verify checks").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import nnls

from hidex.contact.frames import contact_frames
from hidex.contact.modes import cs_modes
from hidex.geometry.pose import rotate_vectors, transform_points, world_wrench_in_object
from hidex.geometry.rotation import quat_to_rot
from hidex.mechanics.constraints import cross_rows, environment_generators, velocity_constraints
from hidex.mechanics.forces import H_TIME, RELAXED_BALANCE, _follows, _solve_clarabel
from hidex.plan import FingerContact, Plan, contact_arrays, plan_in_units
from hidex.scenario.model import Scenario
from hidex.scenario.working_units import length_in, unit_label
from hidex.scene.scene import MAX_TOUCH_DISTANCE
from hidex.scene.types import Contacts
from hidex.search.level2 import Level2
from hidex.search.level3 import history_of
from hidex.search.margins import Margins, StepMargin
from hidex.search.problem import Problem
from hidex.search.states import ObjectState, SearchSettings
from hidex.search.mechanics_model import RELOCATION_H_TIME
from hidex.search.task import Task
from hidex.tolerances import CONE_SIDES, PENETRATION

CONTINUITY = 0.5  # largest pose-metric jump between consecutive dense poses (snapping included)
SAME_POINT = 1e-9
UNIT_LENGTH = 1e-6  # |‖q‖ - 1| and |‖n‖ - 1| allowed for quaternions and normals
SAME_POSE = 1e-6  # pose metric: where a path must start and end
GEOMETRY = 1e-6  # working units: stored environment contacts and fingertips against recomputed ones
FORCE_TOLERANCE = 1e-6  # relative (and absolute, in force units): friction cones and force bounds
BALANCE = 1e-4  # NNLS residual relative to 1 + |f_ext| + Σ|F|: the planner's forces balance to 1e-5
PROJECTION = MAX_TOUCH_DISTANCE  # the planner's projection tolerance: how far a kept contact may drift off


def replayed_level2(task: Task, plan: Plan, settings: SearchSettings | None = None) -> Level2:
    """A Level 2 over the plan's own poses, with contacts and modes recomputed from the scene
    (``plan`` in the task's working units): the questions the planner asked, asked again."""
    traj = []
    for step in plan.steps:
        c = task.contacts(step.pose)
        modes = cs_modes(c)
        index = modes.index(tuple(step.env_mode)) if step.env_mode is not None and tuple(step.env_mode) in modes else -1
        traj.append(ObjectState(step.pose, c, modes, index, step.path))
    return Level2(task, traj, settings or SearchSettings())


def finger_indices(task: Task, plan: Plan) -> tuple[list[tuple[int, ...]], list[str]]:
    """Each step's finger set as candidate-point indices, and a problem line per finger that is
    on no candidate point (its index is then its nearest point's)."""
    problems, out = [], []
    for t, step in enumerate(plan.steps):
        f = []
        for k, fc in enumerate(step.fingers):
            if fc is None:
                f.append(-1)
                continue
            d = np.linalg.norm(task.surface_points - fc.point, axis=1) + np.linalg.norm(
                task.surface_normals - fc.normal, axis=1
            )
            i = int(np.argmin(d))
            if not d[i] <= SAME_POINT:
                problems.append(f"step {t}: finger {k + 1} is not on a surface point of the object")
            f.append(i)
        out.append(tuple(f))
    return out, problems


def verify_plan(plan: Plan, scenario: Scenario, settings: SearchSettings | None = None) -> list[str]:
    """Every problem found, one line each; an empty list means the plan is valid."""
    problems: list[str] = []
    if plan.scenario_hash != scenario.content_hash:
        problems.append(
            f"plan was made for scenario '{plan.scenario_name}' ({plan.scenario_hash[:12]}), "
            f"not '{scenario.name}' ({scenario.content_hash[:12]})"
        )
    if plan.robot != scenario.robot.kind or plan.finger_count != scenario.robot.finger_count:
        problems.append(f"plan is for robot {plan.robot} with {plan.finger_count} fingers, scenario has "
                        f"{scenario.robot.kind} with {scenario.robot.finger_count}")
    if plan.units != scenario.units:
        problems.append(f"plan lengths are in '{plan.units}', scenario '{scenario.name}' is in '{scenario.units}'")
    if problems:
        return problems
    problems = structure_problems(plan)
    if problems:
        return problems
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # 1e300 is finite; its square is not
        return _Verifier(plan, scenario, settings).problems()


def structure_problems(plan: Plan) -> list[str]:
    """What makes a plan unreadable for the checks: a number that is not finite, a quaternion or
    normal that is not of unit length, a list of the wrong length, a malformed contact or mode.
    (``Plan.read`` refuses most of these in files; plans built in Python are checked here.)"""
    out: list[str] = []
    n = plan.finger_count
    if not plan.steps:
        return ["the plan has no steps"]
    for t, st in enumerate(plan.steps):
        w = f"step {t}"
        pose = _numbers(st.pose, (7,))
        if pose is None:
            out.append(f"{w}: its pose is not 7 finite numbers")
        elif not abs(np.linalg.norm(pose[3:]) - 1.0) <= UNIT_LENGTH:
            out.append(f"{w}: its pose's quaternion has length {np.linalg.norm(pose[3:]):.3g}, not 1 (not a rotation)")
        path = _numbers(st.path, None)
        if path is None or path.ndim != 2 or path.shape[1] != 7 or len(path) == 0:
            out.append(f"{w}: its path is not a list of finite 7-number poses")
        else:
            lengths = np.linalg.norm(path[:, 3:], axis=1)
            bad = np.flatnonzero(~(np.abs(lengths - 1.0) <= UNIT_LENGTH))
            if bad.size:
                out.append(f"{w}: path pose {bad[0]} has a quaternion of length {lengths[bad[0]]:.3g}, not 1 "
                           f"(not a rotation){_more(bad.size - 1, 'pose')}")
        lists = {"fingers": st.fingers, "controls.fingertips": st.fingertips, "controls.forces": st.forces}
        if st.holding_forces is not None:
            lists["controls.holding_forces"] = st.holding_forces
        for name, values in lists.items():
            if not isinstance(values, (list, tuple)) or len(values) != n:
                count = len(values) if isinstance(values, (list, tuple)) else "no"
                out.append(f"{w}: {name} has {count} entries for the robot's {n} fingers")
        if any(not isinstance(v, (list, tuple)) or len(v) != n for v in lists.values()):
            continue
        for k, fc in enumerate(st.fingers):
            if fc is None:
                continue
            point, normal = _numbers(getattr(fc, "point", None), (3,)), _numbers(getattr(fc, "normal", None), (3,))
            if point is None or normal is None:
                out.append(f"{w}: finger {k + 1}'s contact is not a finite point and normal")
            elif not abs(np.linalg.norm(normal) - 1.0) <= UNIT_LENGTH:
                out.append(f"{w}: finger {k + 1}'s contact normal has length {np.linalg.norm(normal):.3g}, not 1")
        for name in ("controls.fingertips", "controls.forces", "controls.holding_forces"):
            for k, v in enumerate(lists.get(name, ())):
                if v is not None and _numbers(v, (3,)) is None:
                    out.append(f"{w}: {name}[{k}] (finger {k + 1}) is not 3 finite numbers")
        contacts = st.env_contacts
        if not isinstance(contacts, list):
            out.append(f"{w}: env_contacts is not a list")
            continue
        for i, c in enumerate(contacts):
            ok = isinstance(c, dict) and _numbers(c.get("point"), (3,)) is not None
            ok = ok and _numbers(c.get("normal"), (3,)) is not None and _numbers(c.get("distance"), ()) is not None
            if not ok:
                out.append(f"{w}: environment contact {i + 1} is not a finite point, normal and distance")
            elif not abs(np.linalg.norm(_numbers(c["normal"], (3,))) - 1.0) <= UNIT_LENGTH:
                out.append(f"{w}: environment contact {i + 1}'s normal is not of unit length")
        mode = st.env_mode
        if mode is not None and (not isinstance(mode, (list, tuple)) or any(m not in (0, 1) for m in mode)):
            out.append(f"{w}: env_mode is not a list of 0/1")
        elif mode is not None and len(mode) != len(contacts):
            out.append(f"{w}: its environment mode has {len(mode)} entries for {len(contacts)} environment contacts")
    return out


def _numbers(value, shape: tuple[int, ...] | None) -> np.ndarray | None:
    """``value`` as finite floats of ``shape`` (any shape: None), else None."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None
    if (shape is not None and a.shape != shape) or not np.all(np.isfinite(a)):
        return None
    return a


def _more(count: int, noun: str) -> str:
    return "" if count <= 0 else f" (and {count} more {noun}{'s' if count > 1 else ''})"


@dataclass(frozen=True)
class _Held:
    """One finger's net force on the object and the point contacts it acts through, object frame."""

    finger: int
    force: np.ndarray  # (3,) object frame
    points: np.ndarray  # (m, 3) its point contacts (the robot's contact model)
    normals: np.ndarray  # (m, 3)


class _Verifier:
    """The checks of ``verify_plan`` once identity and structure are sound, in the working units."""

    def __init__(self, plan: Plan, scenario: Scenario, settings: SearchSettings | None):
        problem = Problem.of(scenario)  # the plan file's own checks: the planner's settings do not change the Task
        self.units = problem.units
        self.scenario = problem.scenario
        self.plan = plan_in_units(plan, self.scenario.units)
        self.settings = settings
        self.task = problem.task(np.random.default_rng(0))
        self.mu = self.scenario.friction.robot
        self.mu_env = self.scenario.friction.environment
        self.bound = self.scenario.planner.max_finger_force
        self.length = unit_label(self.units)
        self.force_unit = "" if self.units == "unitless" else " N"
        self.torque_unit = "" if self.units == "unitless" else f" N·{self.units}"

    # ---- formatting in the user's units ----
    def _len(self, value: float) -> str:
        return f"{length_in(value, self.scenario.units, self.units):.4g}{self.length}"

    def _point(self, p: np.ndarray) -> str:
        return _vector([length_in(v, self.scenario.units, self.units) for v in p]) + self.length

    def problems(self) -> list[str]:
        problems = self.poses()
        fingers, off_surface = finger_indices(self.task, self.plan)
        problems += off_surface
        if problems:
            return problems
        problems += self.environment_contacts()
        if problems:  # the mechanics below read the scene's contacts in the plan's mode
            return problems
        l2 = replayed_level2(self.task, self.plan, self.settings)
        problems += self.fingers(l2, fingers)
        problems += self.controls(l2, fingers)
        problems += self.modes_follow_motion()
        return problems

    # ---- poses: continuous, start at the start, end in the goal region, no deep penetration ----
    def poses(self) -> list[str]:
        plan, scenario, metric = self.plan, self.scenario, self.task.metric
        problems = []
        prev = None
        for t, step in enumerate(plan.steps):
            path = step.path
            if t == 0 and not metric(step.pose, scenario.start) <= SAME_POSE:
                problems.append("step 0: the plan does not start at the scenario's start pose")
            if prev is not None and not metric(path[0], prev.pose) <= SAME_POSE:
                problems.append(f"step {t}: its path does not start where step {t - 1} ended")
            if not metric(path[-1], step.pose) <= SAME_POSE:
                problems.append(f"step {t}: its path does not end at its pose")
            if prev is not None and metric(step.pose, prev.pose) <= SAME_POSE and _same_fingers(prev, step):
                problems.append(f"step {t}: it repeats step {t - 1} (the object does not move and no finger changes)")
            for j, (a, b) in enumerate(zip(path, path[1:])):
                jump = metric(a, b)
                if not jump <= CONTINUITY:
                    problems.append(f"step {t}: the object jumps {jump:.3g} between dense poses {j} and {j + 1} "
                                    f"(at most {CONTINUITY:g} in the pose metric)")
                    break
            for pose in path:
                if not np.all(np.abs(pose[:3]) < 1e12):  # gone: the jump says so
                    continue
                c = self.task.integrator.contacts_at(pose)  # memoised: the mode check asks these poses again
                if len(c) and c.distances.min() < -PENETRATION:
                    problems.append(f"step {t}: the object penetrates the environment by {self._len(-c.distances.min())}")
                    break
            prev = step
        goal_distance = metric(plan.steps[-1].pose, scenario.goal.pose)
        if not goal_distance <= scenario.goal.tolerance:
            problems.append(f"the last pose is {goal_distance:.3g} from the goal (tolerance {scenario.goal.tolerance:g}, "
                            "in the pose metric)")
        return problems

    # ---- the environment contacts the plan stores are the scene's ----
    def environment_contacts(self) -> list[str]:
        problems = []
        for t, step in enumerate(self.plan.steps):
            c = self.task.contacts(step.pose)
            stored = step.env_contacts
            if len(stored) != len(c):
                problems.append(f"step {t}: the plan lists {len(stored)} environment contacts, the environment "
                                f"touches the object at {len(c)} at this pose")
                continue
            bad = []
            for i, sc in enumerate(stored):
                point, normal = np.asarray(sc["point"], dtype=float), np.asarray(sc["normal"], dtype=float)
                off = max(np.linalg.norm(point - c.points[i]), abs(float(sc["distance"]) - c.distances[i]))
                if not (off <= GEOMETRY and np.linalg.norm(normal - c.normals[i]) <= GEOMETRY):
                    bad.append(i)
            if bad:
                i = bad[0]
                sc = stored[i]
                problems.append(
                    f"step {t}: environment contact {i + 1} at {self._point(sc['point'])} with normal "
                    f"{_vector(sc['normal'])} is not where the environment touches the object (there: "
                    f"{self._point(c.points[i])}, normal {_vector(c.normals[i])}, object frame)"
                    f"{_more(len(bad) - 1, 'contact')}")
                continue
            mode = step.env_mode
            if mode is not None and len(c) and tuple(mode) not in cs_modes(c):
                problems.append(f"step {t}: its environment mode {list(mode)} is not a feasible mode of its contacts "
                                "(no motion keeps the 0s and separates the 1s)")
        return problems

    # ---- reach, collision, the finger sets' mechanics and the relocations, from recomputed contacts ----
    def fingers(self, l2: Level2, fingers_per_step: list[tuple[int, ...]]) -> list[str]:
        task, problems = self.task, []
        for t, f in enumerate(fingers_per_step):
            if not task.robot_feasible(f, l2.traj[t].pose):
                problems.append(f"step {t}: fingers {_finger_list(f)} unreachable or colliding")
            elif not l2.finger_valid(f, t):
                problems.append(f"step {t}: fingers {_finger_list(f)} cannot hold the object ({self.task.mechanics_model.name})")
            free = l2.free_positions(history_of(fingers_per_step[:t], task.n_fingers))
            before = fingers_per_step[t - 1] if t > 0 else task.initial_fingers
            if f != before and not l2.transition_valid(before, f, t, free):
                problems.append(f"step {t}: relocation of fingers {_finger_list(before)} → {_finger_list(f)} "
                                "is infeasible")
        return problems

    # ---- the controls: fingertips, forces, holding forces ----
    def controls(self, l2: Level2, fingers_per_step: list[tuple[int, ...]]) -> list[str]:
        problems = []
        steps = self.plan.steps
        for t, step in enumerate(steps):
            problems += self.fingertips(t, step)
            held, bad = self.forces(t, step.pose, step.fingers, step.forces, "force")
            problems += bad
            if not bad and held is not None:
                problems += self.balance(t, l2, held, "the finger forces")
            if t == 0 or step.holding_forces is None:
                continue
            before = steps[t - 1].fingers
            staying = [a if _same_contact(a, b) else None for a, b in zip(before, step.fingers)]
            for k, (a, force) in enumerate(zip(before, step.holding_forces)):
                if staying[k] is None and force is not None:
                    what = "is free" if a is None else "relocates"
                    problems.append(f"step {t}: finger {k + 1} {what} here but the plan gives it a holding force "
                                    f"{_vector(force)}{self.force_unit}")
            if any(s is not None for s in staying):
                forces = [f if s is not None else None for s, f in zip(staying, step.holding_forces)]
                held, bad = self.forces(t, step.pose, staying, forces, "holding force")
                problems += bad
                if not bad and held is not None:
                    problems += self.balance(t, l2, held, "the holding forces", relocation=True)
        return problems

    def fingertips(self, t: int, step) -> list[str]:
        points, normals = contact_arrays(step.fingers)
        tips = np.asarray(self.task.fingertip_positions(step.pose, points, normals), dtype=float)
        out = []
        for k, (fc, tip) in enumerate(zip(step.fingers, step.fingertips)):
            if fc is None:
                if tip is not None:
                    out.append(f"step {t}: finger {k + 1} is free but the plan commands its fingertip to "
                               f"{self._point(tip)}")
                continue
            if tip is None:
                out.append(f"step {t}: finger {k + 1} holds the object but the plan commands no fingertip position")
                continue
            off = float(np.linalg.norm(np.asarray(tip) - tips[k]))
            if not off <= GEOMETRY * max(1.0, float(np.abs(tips[k]).max())):
                out.append(f"step {t}: finger {k + 1}'s commanded fingertip {self._point(tip)} is {self._len(off)} "
                           f"from where the robot touches its contact ({self._point(tips[k])})")
        return out

    def forces(self, t: int, pose: np.ndarray, contacts: list[FingerContact | None],
               forces: list[np.ndarray | None], what: str) -> tuple[list[_Held] | None, list[str]]:
        """Each held finger's force inside its friction cone and within the bound; the held fingers
        (object frame, with their point contacts) for the balance, or None when the plan gives no
        forces at all where the mechanics allow that (quasidynamic motion, dynamics "none")."""
        out: list[str] = []
        held: list[_Held] = []
        missing = []
        for k, (fc, force) in enumerate(zip(contacts, forces)):
            if fc is None:
                if force is not None and what == "force":
                    out.append(f"step {t}: finger {k + 1} is free but the plan gives it a force "
                               f"{_vector(force)}{self.force_unit}")
                continue
            if force is None:
                missing.append(k)
                continue
            force = np.asarray(force, dtype=float)
            label = f"step {t}: finger {k + 1}'s {what} {_vector(force)}{self.force_unit}"
            if not np.all(np.isfinite(force)):
                out.append(f"{label} is not finite")
                continue
            points, normals = self._point_contacts(pose, k, fc)
            local = force @ quat_to_rot(pose[3:])  # world → object frame
            normal_force = float(local @ fc.normal)
            if not _in_cone(local, normals, self.mu):
                out.append(f"{label} is outside its friction cone (μ {self.mu:g})")
            elif self.bound > 0 and not normal_force <= self.bound * (1 + FORCE_TOLERANCE) + FORCE_TOLERANCE:
                out.append(f"{label} presses with {normal_force:.3g}{self.force_unit}, more than the robot's bound "
                           f"{self.bound:g}{self.force_unit} (planner.max_finger_force)")
            else:
                held.append(_Held(k, local, points, normals))
        if missing:
            all_missing = len(missing) == len([c for c in contacts if c is not None])
            if not self.task.mechanics_model.forces_optional(all_missing):
                for k in missing:
                    out.append(f"step {t}: finger {k + 1} holds the object but the plan gives it no {what}")
            return None, out
        return held, out

    def _point_contacts(self, pose: np.ndarray, finger: int, contact: FingerContact) -> tuple[np.ndarray, np.ndarray]:
        n = self.task.n_fingers
        points, normals = np.full((n, 3), np.nan), np.zeros((n, 3))
        points[finger], normals[finger] = contact.point, contact.normal
        p, nrm, _ = self.task.point_contacts(pose, points, normals)
        return np.asarray(p, dtype=float).reshape(-1, 3), np.asarray(nrm, dtype=float).reshape(-1, 3)

    def balance(self, t: int, l2: Level2, held: list[_Held], what: str, relocation: bool = False) -> list[str]:
        """The fixed finger forces with some environment forces the step's mode allows balance the
        object (quasistatic, force closure), or move it as the quasidynamic check asks."""
        model = self.task.mechanics_model
        if not model.checks_forces or not held:
            return []
        step, state = l2.steps[t], l2.traj[t]
        contacts = state.contacts
        f_ext = world_wrench_in_object(step.pose, self.scenario.object.weight)
        k = len(contacts)
        if relocation:  # the fingers that stay hold the object still, the environment sticking
            modes, twist, h = [(0,) * (3 * k)], step.next_twist, RELOCATION_H_TIME
        else:
            modes, twist, h = model.verified_modes(step.qs_mode, step.qd_mode), step.twist, H_TIME
        residual = None
        for mode in modes:
            along = self.task.sliding_twist(mode, step.twist, k)
            env = _environment_edges(contacts, mode, self.mu_env, along)
            ok, res = _static_balance(env, held, self.mu, f_ext, model.moves_unbalanced)
            if ok:
                return []
            residual = res if residual is None else residual
            if model.moves_unbalanced and twist is not None and _moves_along(
                env, held, self.mu, f_ext, contacts, mode, twist, self.scenario, h
            ):
                return []
        if model.moves_unbalanced and relocation and twist is None:
            return []  # the last step: the planner's quasidynamic relocation check passes there
        length = length_in(1.0, self.scenario.units, self.units)
        force, torque = residual[:3], residual[3:6] * length
        return [f"step {t}: {what} do not balance the object with the environment forces its mode allows "
                f"({model.name}): {_vector(force)}{self.force_unit} and {_vector(torque)}{self.torque_unit} are left over"]

    # ---- the environment mode against the motion ----
    def modes_follow_motion(self) -> list[str]:
        """A contact the mode keeps (0) stays on the environment over the whole dense path to the next
        step (a contact the mode separates may stay: it carries no force in the checks)."""
        steps, problems = self.plan.steps, []
        for t, (step, nxt) in enumerate(zip(steps, steps[1:])):
            if step.env_mode is None or not step.env_contacts:
                continue
            kept = [i for i, m in enumerate(step.env_mode) if m == 0]
            for i, lift in zip(kept, self._kept_contact_lifts(self.task.contacts(step.pose), kept, step.pose, nxt.path)):
                if not lift <= PROJECTION:
                    problems.append(f"step {t}: environment contact {i + 1} is kept in contact by its mode "
                                    f"{list(step.env_mode)}, but the motion to step {t + 1} lifts it "
                                    f"{self._len(lift)} off the environment (at most {self._len(PROJECTION)})")
        return problems

    def _kept_contact_lifts(self, c: Contacts, kept: list[int], pose: np.ndarray, path: np.ndarray) -> list[float]:
        """How far each contact ``kept`` of ``c`` (at ``pose``) gets off the environment along ``path``.

        A contact is followed from pose to pose as the integrator tracks it (a contact of the same
        environment part within the tracking distance of where it was): a contact may slide while
        the object turns, and then the point it touches on the object moves (a peg's edge sliding
        along a hole's rim, peg_out_hole seed 3: a fixed object point lifts off while the contact
        never leaves). Where no contact continues it, the point it last touched is measured along
        its normal from there to the path's end.
        """
        reach = self.task.integrator.s.track_distance
        poses = np.asarray(path, dtype=float).reshape(-1, 7)
        followed = {i: (c.points[i], c.normals[i], pose) for i in kept}
        lifts = dict.fromkeys(kept, 0.0)
        for k, q in enumerate(poses):
            if not followed:
                break
            here = self.task.integrator.contacts_at(q)
            for i, (point, normal, at) in list(followed.items()):
                offset = np.linalg.norm(here.points - point, axis=1) if len(here) else np.zeros(0)
                near = np.flatnonzero((here.parts == c.parts[i]) & (offset < reach)) if len(here) else []
                if len(near):
                    j = near[np.argmin(offset[near])]
                    followed[i] = (here.points[j], here.normals[j], q)
                    continue
                start, away = transform_points(at, point[None])[0], rotate_vectors(at, normal[None])[0]
                lifts[i] = max(float((transform_points(p, point[None])[0] - start) @ away) for p in poses[k:])
                del followed[i]
        return [lifts[i] for i in kept]


def plan_step_margins(plan: Plan, scenario: Scenario, with_wrench: bool = True) -> list[StepMargin]:
    """The robustness margins of every step of a plan (``hidex.search.margins``), re-derived
    from the scenario like ``verify_plan``; the plan must be on the scenario's surface points."""
    problem = Problem.of(scenario)
    plan = plan_in_units(plan, problem.scenario.units)
    task = problem.task(np.random.default_rng(0))
    fingers, off_surface = finger_indices(task, plan)
    if off_surface:
        raise ValueError(off_surface[0])
    return Margins(replayed_level2(task, plan), with_wrench).along(fingers, task.initial_fingers)


def _vector(v) -> str:
    return "(" + ", ".join(f"{float(x) + 0.0:.3g}" for x in np.asarray(v, dtype=float).ravel()) + ")"  # no -0


def _finger_list(f: tuple[int, ...]) -> str:
    """A finger set for a message: each finger's surface point index, "free" for a free one."""
    return "(" + ", ".join("free" if i < 0 else str(i) for i in f) + ")"


def _same_contact(a: FingerContact | None, b: FingerContact | None) -> bool:
    if a is None or b is None:
        return False
    return bool(np.allclose(a.point, b.point, atol=SAME_POINT) and np.allclose(a.normal, b.normal, atol=SAME_POINT))


def _same_fingers(a, b) -> bool:
    return all((x is None and y is None) or _same_contact(x, y) for x, y in zip(a.fingers, b.fingers))


def _in_cone(force: np.ndarray, normals: np.ndarray, mu: float) -> bool:
    """``force`` (object frame) in the friction cone of a finger's point contacts (their union's
    cone: the conic hull of every point's circular cone of half-angle atan μ), up to rounding."""
    size = float(np.linalg.norm(force))
    if not np.isfinite(size):
        return False
    tol = FORCE_TOLERANCE * (1.0 + size)
    n0 = normals[0]
    if np.abs(normals - n0).max() <= 1e-9:  # one normal (points, patches, the DDHand's line): one cone
        fn = float(force @ n0)
        ft = float(np.linalg.norm(force - fn * n0))
        return fn >= -tol and ft <= mu * fn + tol
    edges = _cone_edges(contact_frames(normals), mu, outer=True).reshape(-1, 3)
    _, res = nnls(edges.T, force)
    return res <= tol


def _cone_edges(frames: np.ndarray, mu: float, outer: bool) -> np.ndarray:
    """(k, CONE_SIDES, 3) edges of a pyramid around each contact frame's normal: inscribed in the
    circular cone (containing the planner's four-sided one), or circumscribed about it (``outer``)."""
    angles = 2 * np.pi * np.arange(CONE_SIDES) / CONE_SIDES
    radius = mu / np.cos(np.pi / CONE_SIDES) if outer else mu
    t1, t2, n = frames[:, :, 0], frames[:, :, 1], frames[:, :, 2]
    return n[:, None, :] + radius * (np.cos(angles)[None, :, None] * t1[:, None, :]
                                     + np.sin(angles)[None, :, None] * t2[:, None, :])


def _environment_edges(contacts: Contacts, mode: tuple[int, ...], mu: float, twist: np.ndarray | None) -> np.ndarray:
    """Wrench generators of the environment forces ``mode`` allows: a sticking contact anywhere in
    its friction cone, a sliding one as the planner's sliding friction (against its motion), a
    separating one nothing."""
    k = len(contacts)
    if k == 0:
        return np.zeros((6, 0))
    cs = np.asarray(mode[:k])
    ss = np.asarray(mode[k:], dtype=int).reshape(k, 2) if len(mode) == 3 * k else np.zeros((k, 2), int)
    sticking = np.flatnonzero((cs == 0) & ~np.any(ss != 0, axis=1))
    sliding = np.flatnonzero((cs == 0) & np.any(ss != 0, axis=1))
    blocks = []
    if len(sticking):
        edges = _cone_edges(contact_frames(contacts.normals[sticking]), mu, outer=False)
        points = np.repeat(contacts.points[sticking], CONE_SIDES, axis=0)
        forces = edges.reshape(-1, 3)
        blocks.append(np.vstack((forces.T, cross_rows(points, forces).T)))
    if len(sliding):
        sub = contacts.subset(sliding)
        sub_mode = (0,) * len(sliding) + tuple(ss[sliding].ravel())
        blocks.append(environment_generators(sub, sub_mode, mu, twist=twist).wrenches)
    return np.hstack(blocks) if blocks else np.zeros((6, 0))


def _finger_blocks(held: list[_Held], mu: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Wrench generators (6, n) of every held finger's point contacts (circumscribed cones, so any
    net force inside the exact cone is theirs), the rows (3f, n) summing each finger's generators to
    its net force, and those net forces (3f,)."""
    wrenches, forces_of = [], []
    for h in held:
        forces = _cone_edges(contact_frames(h.normals), mu, outer=True).reshape(-1, 3)
        points = np.repeat(h.points, CONE_SIDES, axis=0)
        wrenches.append(np.vstack((forces.T, cross_rows(points, forces).T)))
        forces_of.append(forces)
    n = sum(len(f) for f in forces_of)
    rows = np.zeros((3 * len(held), n))
    col = 0
    for j, forces in enumerate(forces_of):
        rows[3 * j : 3 * j + 3, col : col + len(forces)] = forces.T
        col += len(forces)
    return np.hstack(wrenches), rows, np.concatenate([h.force for h in held])


def _static_balance(env: np.ndarray, held: list[_Held], mu: float, f_ext: np.ndarray,
                    relaxed: bool) -> tuple[bool, np.ndarray]:
    """Is there a λ ≥ 0 over the environment's and the fingers' generators, the fingers' summing to
    their fixed net forces, with W λ + f_ext = 0? One NNLS; ``relaxed``: the quasidynamic check's
    relaxed balance |W λ + f_ext|∞ ≤ 1e-4 is enough (an LP decides what NNLS leaves open).
    Returns the answer and the wrench left over at the NNLS solution."""
    Wf, S, F = _finger_blocks(held, mu)
    ne = env.shape[1]
    A = np.zeros((6 + len(S), ne + Wf.shape[1]))
    A[:6, :ne], A[:6, ne:], A[6:, ne:] = env, Wf, S
    b = np.concatenate((-f_ext, F))
    lam, res = nnls(A, b, maxiter=50 * A.shape[1])
    left = A @ lam - b
    scale = 1.0 + float(np.linalg.norm(f_ext)) + float(np.linalg.norm(F))
    if res <= BALANCE * scale:
        return True, left[:6]
    if relaxed and np.abs(left[:6]).max() <= RELAXED_BALANCE and np.linalg.norm(left[6:]) <= BALANCE * scale:
        return True, left[:6]
    if relaxed and res <= np.sqrt(6.0) * RELAXED_BALANCE + BALANCE * scale:  # the LP decides
        n = A.shape[1]
        top = A[:6]
        G = np.vstack((top, -top, -np.eye(n)))
        h = np.concatenate((RELAXED_BALANCE - f_ext, RELAXED_BALANCE + f_ext, np.zeros(n)))
        _, ok = _solve_clarabel(np.zeros((n, n)), np.zeros(n), A[6:], F, G, h, n)
        if ok:
            return True, left[:6]
    return False, left[:6]


def _moves_along(env: np.ndarray, held: list[_Held], mu: float, f_ext: np.ndarray, contacts: Contacts,
                 mode: tuple[int, ...], twist: np.ndarray, scenario: Scenario, h_time: float) -> bool:
    """The quasidynamic check's second stage with the fingers' net forces fixed: the twist
    ξ = h M⁻¹ (W λ + f_ext) nearest the desired one under the mode's velocity constraints (a QP
    over [ξ; λ], the environment's forces free) points within acos 0.3 of it."""
    Wf, S, F = _finger_blocks(held, mu)
    W = np.hstack((env, Wf))
    n = W.shape[1]
    ne = env.shape[1]
    opts = scenario.planner.rrt
    wt, wa = opts.weight_translation, opts.weight_rotation
    Wt = np.diag([wt] * 3 + [wa] * 3)
    xi_b = np.asarray(twist, dtype=float)
    P = np.zeros((6 + n, 6 + n))
    P[:6, :6] = Wt
    P[6:, 6:] = 1e-6 * np.eye(n)
    q = np.concatenate((-Wt @ xi_b, np.zeros(n)))
    A_v, G_v = velocity_constraints(contacts, mode)
    Mh = np.asarray(scenario.object.inertia, dtype=float) / h_time
    dyn = np.hstack((-Mh, W))
    A_eq = np.vstack((np.hstack((A_v, np.zeros((len(A_v), n)))), np.hstack((np.zeros((len(S), 6 + ne)), S))))
    b_eq = np.concatenate((np.zeros(len(A_v)), F))
    A_in = np.vstack((np.hstack((-G_v, np.zeros((len(G_v), n)))), dyn, -dyn, np.hstack((np.zeros((n, 6)), -np.eye(n)))))
    b_in = np.concatenate((np.zeros(len(G_v)), RELAXED_BALANCE - f_ext, RELAXED_BALANCE + f_ext, np.zeros(n)))
    z, ok = _solve_clarabel(P, q, A_eq, b_eq, A_in, b_in, 6 + n)
    return ok and _follows(z[:6], xi_b)
