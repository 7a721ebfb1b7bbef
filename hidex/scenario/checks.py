"""Checks that need the whole scenario: the in-hand sampler's workspaces, the start penetration,
the start's support; and the warnings a scenario earns before a search (``scenario_warnings``)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from hidex.errors import ScenarioError
from hidex.scenario.model import FreeSpheres, Scenario
from hidex.scenario.working_units import in_working_units, length_in, unit_label
from hidex.tolerances import PENETRATION

PENETRATION_LIMIT = PENETRATION  # the planner aborts deeper than this (docs/algorithm.md §3), working units


def check_scenario(scenario: Scenario, file: str, fields: Mapping[str, str] | None = None) -> None:
    """Raise a ScenarioError for a scenario the planner could not start on.

    ``fields`` maps our dotted field names to the names in the file (the reference loader
    uses its own keys); by default they are ours.
    """
    fields = fields or {}
    robot = scenario.robot
    if (
        scenario.planner.level_2_sampler == "inhand"
        and isinstance(robot, FreeSpheres)
        and all(box is None for box in robot.workspaces)
    ):
        raise ScenarioError(
            file,
            fields.get("planner.level_2_sampler", "planner.level_2_sampler"),
            "'inhand' samples contacts inside each finger's workspace, but the robot has no workspaces",
        )
    working = in_working_units(scenario)
    depth, part = start_penetration(working)
    if depth > PENETRATION_LIMIT:
        unit = unit_label(scenario.units)
        raise ScenarioError(
            file,
            fields.get("start", "start"),
            f"the object starts {length_in(depth, working.units, scenario.units):.3g}{unit} deep inside "
            f"environment part '{part}' (the planner allows at most "
            f"{length_in(PENETRATION_LIMIT, working.units, scenario.units):g}{unit})",
        )
    if not start_supported(working):
        below = part_above(working)
        where = f"it starts below environment part '{below}', " if below else ""
        raise ScenarioError(
            file,
            fields.get("start", "start"),
            f"the object would fall at the start: {where}no environment contact holds it and no finger the robot "
            f"can place holds it either ({scenario.dynamics} mechanics, its weight "
            f"{_vector(scenario.object.weight[:3])}); move the start onto a support or within the robot's reach",
        )
    if floats_at_start(working) and (below := part_above(working)):
        raise ScenarioError(
            file,
            fields.get("start", "start"),
            f"the object starts below environment part '{below}', touching no part, and no initial contact "
            "holds it: it would fall away from the part (is the start's height or its sign wrong?)",
        )


def start_penetration(scenario: Scenario) -> tuple[float, str]:
    """Deepest penetration of the object into any environment part at the start pose, and that part."""
    return penetration_at(scenario, scenario.start)


def penetration_at(scenario: Scenario, pose: np.ndarray) -> tuple[float, str]:
    """Deepest penetration of the object into any environment part at ``pose``, and that part."""
    # hidex.scene imports the scenario model, so importing it at module level would be circular.
    from hidex.scene import Scene

    if not scenario.environment:
        return 0.0, ""
    contacts = Scene.from_scenario(scenario).contacts(pose)
    if len(contacts) == 0 or contacts.distances.min() >= 0:
        return 0.0, ""
    deepest = int(contacts.distances.argmin())
    return float(-contacts.distances[deepest]), scenario.environment[int(contacts.parts[deepest])].name


def start_supported(scenario: Scenario) -> bool:
    """Can anything hold the object at rest at its start, under quasistatic mechanics? (``scenario``
    in working units; other mechanics are not checked: a quasidynamic start may be in motion.)

    Asked with the planner's own machinery (``hidex.search.task.Task``): the environment's
    contacts at the start, all sticking, alone; else with every robot contact any finger can
    reach there at once — the relaxation the search prunes modes with, which is exact: when even
    that union cannot balance the weight, no finger set can, and the search would run its whole
    time limit for nothing.
    """
    from hidex.search.mechanics_model import mechanics_for

    # the union relaxation below is exact only where the mechanics is a static balance
    if not mechanics_for(scenario.dynamics).prunes_by_union or not np.any(scenario.object.weight):
        return True
    from hidex.contact.modes import mode_from_velocity
    from hidex.robots import make_robot
    from hidex.scene import Scene
    from hidex.search.task import Task

    task = Task(scenario, Scene.from_scenario(scenario), make_robot(scenario), np.random.default_rng(0))
    start, still = scenario.start, np.zeros(6)
    contacts = task.contacts(start)
    at_rest = mode_from_velocity(contacts, still)  # every contact touching and sticking
    if task.mechanics((-1,) * task.n_fingers, start, contacts, at_rest, still):
        return True
    return task.union_support(start, contacts, at_rest, still, task.reach(start)) is not None


def floats_at_start(scenario: Scenario) -> bool:
    """The object touches no environment part at the start, though there are parts, it has weight
    that the mechanics feel (quasistatic, quasidynamic), and no initial contact holds it."""
    if not scenario.environment or scenario.dynamics not in ("quasistatic", "quasidynamic"):
        return False
    if not np.any(scenario.object.weight[:3]) or any(c is not None for c in scenario.initial_contacts or ()):
        return False
    from hidex.scene import Scene

    return len(Scene.from_scenario(scenario).contacts(scenario.start)) == 0


def part_above(scenario: Scenario) -> str:
    """The environment part the object starts under (its top below the part's bottom, overlapping
    it seen from above), or ''."""
    lower, upper = _world_bounds(scenario.object.shape, scenario.start)
    for part in scenario.environment:
        p_lower, p_upper = _world_bounds(part.shape, part.pose)
        if upper[2] <= p_lower[2] and np.all(lower[:2] < p_upper[:2]) and np.all(upper[:2] > p_lower[:2]):
            return part.name
    return ""


def _world_bounds(shape, pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    from hidex.geometry.rotation import quat_to_rot

    vertices = np.asarray(shape.mesh.vertices) @ quat_to_rot(pose[3:]).T + pose[:3]
    return vertices.min(axis=0), vertices.max(axis=0)


def _vector(v) -> str:
    return "[" + ", ".join(f"{x:g}" for x in v) + "]"


def scenario_warnings(scenario: Scenario) -> list[str]:
    """What a demanding user wants told before a search, though nothing in it is refused.

    * The goal outside the RRT's sampling box (``planner.rrt.sampling``) by more than one
      extension step plus the goal tolerance (as a length): the search still reaches it — half the RRT's
      non-goal-biased picks and every goal-biased one extend toward the goal itself — but it
      explores only inside the box, so detours the goal needs outside it are not found.
    * The goal pose deep inside an environment part (deeper than the planner's penetration
      abort), and a start already within the goal tolerance.
    * The object floating at the start, touching no environment part, with no initial contact:
      the planner then assumes the fingers grasp it in the air at once.
    """
    reference = scenario.source is not None and scenario.source.is_dir()
    fields = ({"goal.pose": "object_goal_pose", "planner.rrt.sampling": "rrt_options.sample",
               "start": "object_start_pose"} if reference else {})
    out = []
    options = scenario.planner.rrt
    box = options.sampling
    goal = scenario.goal.pose[:3]
    gap = np.maximum(box.position_lower - goal, 0) + np.maximum(goal - box.position_upper, 0)
    outside = float(np.linalg.norm(gap))
    weight = scenario.planner.characteristic_length * options.weight_translation  # the metric's, per length
    reach = options.extend_translation + (scenario.goal.tolerance / weight if weight > 0 else np.inf)
    if outside > reach:
        unit = unit_label(scenario.units)
        out.append(
            f"{fields.get('goal.pose', 'goal.pose')}: the goal position {_vector(goal)} lies {outside:.3g}{unit} "
            f"outside the RRT's sampling box {fields.get('planner.rrt.sampling', 'planner.rrt.sampling')} "
            f"({_vector(box.position_lower)} … {_vector(box.position_upper)}); the search reaches it only by "
            "extending toward it and explores no detour outside the box: widen the box to include the goal"
        )
    working = in_working_units(scenario)
    depth, part = penetration_at(working, working.goal.pose)
    if depth > PENETRATION_LIMIT:
        unit = unit_label(scenario.units)
        out.append(
            f"{fields.get('goal.pose', 'goal.pose')}: the goal pose lies "
            f"{length_in(depth, working.units, scenario.units):.3g}{unit} deep inside environment part '{part}'; "
            f"the planner abandons a motion deeper than {length_in(PENETRATION_LIMIT, working.units, scenario.units):g}"
            f"{unit}, so only the goal tolerance's edge can be reached"
        )
    if _metric(scenario, scenario.start, scenario.goal.pose) <= scenario.goal.tolerance:
        out.append(f"{fields.get('goal.pose', 'goal.pose')}: the start already lies within the goal tolerance "
                   f"{scenario.goal.tolerance:g}: there is nothing to plan")
    if floats_at_start(working):
        out.append(
            f"{fields.get('start', 'start')}: the object touches no environment part at the start and no "
            "initial contact holds it; the planner assumes the fingers grasp it in the air at once"
        )
    return out


def _metric(scenario: Scenario, a: np.ndarray, b: np.ndarray) -> float:
    from hidex.geometry.pose import PoseMetric

    opts = scenario.planner
    return PoseMetric(opts.characteristic_length, opts.rrt.weight_translation, opts.rrt.weight_rotation)(a, b)
