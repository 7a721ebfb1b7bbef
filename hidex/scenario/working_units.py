"""The planner's working unit: scenarios written in metres or millimetres are planned in centimetres.

The planner's tolerances are absolute lengths (docs/algorithm.md §3: a projection succeeds within
0.02, the search aborts at 0.05 of penetration; touch bands, clearances and step sizes
likewise), tuned on the reference's tasks, which are in centimetres (the robot tasks) or
unitless objects about one unit across. In metres those tolerances would be centimetres wide,
in millimetres a few micrometres, and the same task would not plan. So a scenario in ``m`` or
``mm`` is converted to ``cm`` before planning and its plan back afterwards: the same task plans
the same in any unit. Unitless and centimetre scenarios are planned as they are.

The conversion changes the unit of length only. Forces keep theirs, so torques scale with
length, and the inertia's rotational block with its square. The pose metric keeps its value
(``characteristic_length`` scales inversely), so tolerances and other pose distances stay.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from hidex.geometry.shapes import Box, Cylinder, Ellipsoid, Mesh, Shape
from hidex.scenario.model import (
    DDHand, DeltaArray, EnvironmentPart, FreeSpheres, Goal, InitialContact, RobotSpec, Scenario,
)
from hidex.units import Length, contacts_in, conversion, length_in, pose_in, unit_label  # noqa: F401 (re-exported)

WORKING_UNIT = "cm"
_Length = Length  # the exact conversions are hidex.units'
_conversion = conversion


def in_working_units(scenario: Scenario) -> Scenario:
    """``scenario`` with every length in the working unit; itself when it already is (or is unitless)."""
    k = _conversion(scenario.units, WORKING_UNIT)
    if k is None:
        return scenario
    obj = scenario.object
    weight = np.concatenate((obj.weight[:3], k(obj.weight[3:])))
    planner = scenario.planner
    sampling = replace(planner.rrt.sampling, position_lower=k(planner.rrt.sampling.position_lower),
                       position_upper=k(planner.rrt.sampling.position_upper))
    return replace(
        scenario,
        units=WORKING_UNIT,
        object=replace(obj, shape=_shape(obj.shape, k), weight=weight, inertia=_inertia(obj.inertia, k),
                       surface=replace(obj.surface, points=k(obj.surface.points))),
        environment=tuple(EnvironmentPart(p.name, _shape(p.shape, k), k.pose(p.pose)) for p in scenario.environment),
        robot=_robot(scenario.robot, k),
        start=k.pose(scenario.start),
        goal=Goal(k.pose(scenario.goal.pose), scenario.goal.tolerance,
                  None if scenario.goal.fingertips is None
                  else tuple(None if f is None else k(f) for f in scenario.goal.fingertips)),
        planner=replace(
            planner,
            characteristic_length=planner.characteristic_length / k.scalar(1.0),
            grasp_measure_length=(k.scalar(planner.grasp_measure_length) if planner.grasp_measure_length > 0
                                  else planner.grasp_measure_length),
            rrt=replace(planner.rrt, sampling=sampling, extend_translation=k.scalar(planner.rrt.extend_translation)),
        ),
        initial_contacts=None if scenario.initial_contacts is None else tuple(
            None if c is None else InitialContact(k(c.point), c.normal) for c in scenario.initial_contacts
        ),
    )


def _inertia(inertia: np.ndarray, k: _Length) -> np.ndarray:
    """The 6×6 over [v; ω]: mass stays, the coupling takes one length, the rotational block two."""
    out = np.array(inertia, dtype=float)
    for i in range(6):
        for j in range(6):
            for _ in range((i >= 3) + (j >= 3)):
                out[i, j] = k.scalar(out[i, j])
    return out


def _shape(shape: Shape, k: _Length) -> Shape:
    if isinstance(shape, Box):
        return Box(tuple(map(k.scalar, shape.size)))
    if isinstance(shape, Cylinder):
        return Cylinder(k.scalar(shape.radius), k.scalar(shape.height))
    if isinstance(shape, Ellipsoid):
        return Ellipsoid(tuple(map(k.scalar, shape.semi_axes)))
    if isinstance(shape, Mesh):
        return Mesh(shape.path, k.scalar(shape.scale))
    raise TypeError(f"unknown shape {type(shape).__name__}")


def _robot(robot: RobotSpec, k: _Length) -> RobotSpec:
    if isinstance(robot, FreeSpheres):
        boxes = tuple(None if b is None else k(b) for b in robot.workspaces)
        return replace(robot, radius=k.scalar(robot.radius), workspaces=boxes)
    if isinstance(robot, DDHand):
        return replace(
            robot,
            hand_pose=k.pose(robot.hand_pose),
            scale=k.scalar(robot.scale),
            relocation_distance=k.scalar(robot.relocation_distance),
            calibration_location=None if robot.calibration_location is None else k(robot.calibration_location),
            default_locations=None if robot.default_locations is None else k(robot.default_locations),
        )
    if isinstance(robot, DeltaArray):
        return replace(robot, locations=k(robot.locations), finger_radius=k.scalar(robot.finger_radius),
                       workspace_radius=k.scalar(robot.workspace_radius),
                       workspace_height=k.scalar(robot.workspace_height))
    raise TypeError(f"unknown robot {type(robot).__name__}")
