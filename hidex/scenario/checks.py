"""Checks that need the whole scenario: the in-hand sampler's workspaces, the start penetration."""

from __future__ import annotations

from collections.abc import Mapping

import fcl
import numpy as np

from hidex.errors import ScenarioError
from hidex.geometry.rotation import quat_to_rot
from hidex.geometry.shapes import Box, Cylinder, Ellipsoid, Shape
from hidex.scenario.model import FreeSpheres, Scenario

PENETRATION_LIMIT = 0.05  # the planner aborts deeper than this (algorithm.md Appendix A), scenario units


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
    depth, part = start_penetration(scenario)
    if depth > PENETRATION_LIMIT:
        raise ScenarioError(
            file,
            fields.get("start", "start"),
            f"the object starts {depth:.3g} deep inside environment part '{part}' "
            f"(the planner allows at most {PENETRATION_LIMIT})",
        )


def start_penetration(scenario: Scenario) -> tuple[float, str]:
    """Deepest penetration of the object into any environment part at the start pose, and that part.

    A small python-fcl signed-distance query (``hidex.scene.Scene`` was not available when
    this was written); a mesh is tested by its convex hull, so a concave object may be
    reported deeper than it is.
    """
    deepest, name = 0.0, ""
    body = _fcl_object(scenario.object.shape, scenario.start)
    for part in scenario.environment:
        result = fcl.DistanceResult()
        distance = fcl.distance(body, _fcl_object(part.shape, part.pose), _SIGNED, result)
        if -distance > deepest:
            deepest, name = -distance, part.name
    return deepest, name


_SIGNED = fcl.DistanceRequest(enable_signed_distance=True)


def _fcl_object(shape: Shape, pose: np.ndarray) -> fcl.CollisionObject:
    if isinstance(shape, Box):
        geometry = fcl.Box(*shape.size)
    elif isinstance(shape, Cylinder):
        geometry = fcl.Cylinder(shape.radius, shape.height)
    elif isinstance(shape, Ellipsoid):
        geometry = fcl.Ellipsoid(*shape.semi_axes)
    else:
        hull = shape.mesh.convex_hull
        faces = np.column_stack((np.full(len(hull.faces), 3), hull.faces)).ravel()
        geometry = fcl.Convex(hull.vertices, len(hull.faces), faces)
    return fcl.CollisionObject(geometry, fcl.Transform(quat_to_rot(pose[3:]), pose[:3]))
