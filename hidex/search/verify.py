"""Re-check a plan against its scenario from scratch (``hidex-plan --verify``).

Nothing of the planner's state is reused: contacts and modes are recomputed from the
plan's poses, and every step's fingers are checked again for reach, collision,
relocation and the task mechanics. Every plan the planner returns must pass.
"""

from __future__ import annotations

import numpy as np

from hidex.contact.modes import cs_modes
from hidex.plan import Plan
from hidex.robots import make_robot
from hidex.scenario.model import Scenario
from hidex.scenario.working_units import in_working_units, length_in, plan_in_units, unit_label
from hidex.scene import Scene
from hidex.search.level2 import Level2
from hidex.search.level3 import history_of
from hidex.search.margins import Margins, StepMargin
from hidex.search.states import ObjectState, SearchSettings
from hidex.search.task import Task

CONTINUITY = 0.5  # largest pose-metric jump between consecutive dense poses (snapping included)
PENETRATION = 0.05  # the planner's penetration-abort depth
SAME_POINT = 1e-9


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
            if d[i] > SAME_POINT:
                problems.append(f"step {t}: finger {k} is not on a surface point of the object")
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
    # checked where the planner works, with its absolute tolerances (hidex.scenario.working_units)
    units = scenario.units
    scenario = in_working_units(scenario)
    plan = plan_in_units(plan, scenario.units)
    scene = Scene.from_scenario(scenario)
    task = Task(scenario, scene, make_robot(scenario), np.random.default_rng(0))
    metric = task.metric

    # poses: continuous, start at the start, end in the goal region, no deep penetration
    prev = None
    for t, step in enumerate(plan.steps):
        path = step.path if len(step.path) else step.pose[None, :]
        if t == 0 and metric(step.pose, scenario.start) > 1e-6:
            problems.append("step 0: the plan does not start at the scenario's start pose")
        if prev is not None and metric(path[0], prev) > 1e-6:
            problems.append(f"step {t}: its path does not start where step {t - 1} ended")
        if metric(path[-1], step.pose) > 1e-6:
            problems.append(f"step {t}: its path does not end at its pose")
        for a, b in zip(path, path[1:]):
            if metric(a, b) > CONTINUITY:
                problems.append(f"step {t}: the object jumps {metric(a, b):.3f} between dense poses")
                break
        for pose in path:
            c = scene.contacts(pose)
            if len(c) and c.distances.min() < -PENETRATION:
                depth = length_in(-c.distances.min(), scenario.units, units)
                problems.append(f"step {t}: the object penetrates the environment by {depth:.4g}{unit_label(units)}")
                break
        prev = step.pose
    goal_distance = metric(plan.steps[-1].pose, scenario.goal.pose)
    if goal_distance > scenario.goal.tolerance:
        problems.append(f"the last pose is {goal_distance:.3f} from the goal (tolerance {scenario.goal.tolerance})")

    # fingers: on candidate surface points
    fingers_per_step, off_surface = finger_indices(task, plan)
    problems += off_surface
    if problems:
        return problems

    # mechanics, reach, collision and relocations, from recomputed contacts and modes
    l2 = replayed_level2(task, plan, settings)
    for t, f in enumerate(fingers_per_step):
        if not task.robot_feasible(f, l2.traj[t].pose):
            problems.append(f"step {t}: fingers {f} unreachable or colliding")
        elif not l2.finger_valid(f, t):
            problems.append(f"step {t}: fingers {f} cannot hold the object ({scenario.dynamics})")
        free = l2.free_positions(history_of(fingers_per_step[:t], task.n_fingers))
        before = fingers_per_step[t - 1] if t > 0 else task.initial_fingers
        if f != before and not l2.transition_valid(before, f, t, free):
            problems.append(f"step {t}: relocation {before} → {f} is infeasible")
    return problems


def plan_step_margins(plan: Plan, scenario: Scenario, with_wrench: bool = True) -> list[StepMargin]:
    """The robustness margins of every step of a plan (``hidex.search.margins``), re-derived
    from the scenario like ``verify_plan``; the plan must be on the scenario's surface points."""
    scenario = in_working_units(scenario)
    plan = plan_in_units(plan, scenario.units)
    task = Task(scenario, Scene.from_scenario(scenario), make_robot(scenario), np.random.default_rng(0))
    fingers, off_surface = finger_indices(task, plan)
    if off_surface:
        raise ValueError(off_surface[0])
    return Margins(replayed_level2(task, plan), with_wrench).along(fingers, task.initial_fingers)
