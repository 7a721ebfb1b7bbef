"""Checks that need the whole scenario: the in-hand sampler's workspaces, the start penetration."""

from __future__ import annotations

from collections.abc import Mapping

from hidex.errors import ScenarioError
from hidex.scenario.model import FreeSpheres, Scenario
from hidex.scenario.working_units import in_working_units, length_in, unit_label

PENETRATION_LIMIT = 0.05  # the planner aborts deeper than this (docs/algorithm.md §3), working units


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


def start_penetration(scenario: Scenario) -> tuple[float, str]:
    """Deepest penetration of the object into any environment part at the start pose, and that part."""
    # hidex.scene imports the scenario model, so importing it at module level would be circular.
    from hidex.scene import Scene

    if not scenario.environment:
        return 0.0, ""
    contacts = Scene.from_scenario(scenario).contacts(scenario.start)
    if len(contacts) == 0 or contacts.distances.min() >= 0:
        return 0.0, ""
    deepest = int(contacts.distances.argmin())
    return float(-contacts.distances[deepest]), scenario.environment[int(contacts.parts[deepest])].name
