"""Build the robot model for a robot spec or a whole scenario."""

from __future__ import annotations

import math

from hidex.errors import HidexError, ScenarioError
from hidex.robots.base import RobotModel
from hidex.robots.ddhand import DDHandModel
from hidex.robots.delta_array import DeltaArrayModel
from hidex.robots.free_spheres import FreeSpheresModel
from hidex.scenario.model import DDHand, DeltaArray, FreeSpheres, RobotSpec, Scenario, SurfacePoints

# The shipped delta-array tasks are in centimetres (docs/tasks.md).
DELTA_METRES_PER_UNIT = 0.01


def make_robot(
    spec: RobotSpec | Scenario, *, metres_per_unit: float | None = None, surface: SurfacePoints | None = None
) -> RobotModel:
    """The model of ``spec`` (or of a whole scenario's robot, see ``robot_for_scenario``).

    ``metres_per_unit`` converts scenario lengths to SI for the execution side; by default 1
    for free spheres, 1/scale for the DDHand (its ``scale`` is units per metre) and 0.01 for
    the delta array. ``surface`` (the object's surface points) is needed by the DDHand's
    relocation walk and gives the delta array the normals of its workspace test.
    """
    if isinstance(spec, Scenario):
        return robot_for_scenario(spec)
    if isinstance(spec, FreeSpheres):
        return FreeSpheresModel(spec, metres_per_unit=1.0 if metres_per_unit is None else metres_per_unit)
    if isinstance(spec, DDHand):
        if metres_per_unit is not None and not math.isclose(metres_per_unit * spec.scale, 1.0, rel_tol=1e-9):
            raise HidexError(
                f"DDHand scale {spec.scale:g} units per metre disagrees with {metres_per_unit:g} metres per unit"
            )
        return DDHandModel(spec, surface=surface)
    if isinstance(spec, DeltaArray):
        mpu = DELTA_METRES_PER_UNIT if metres_per_unit is None else metres_per_unit
        return DeltaArrayModel(spec, metres_per_unit=mpu, surface=surface)
    raise HidexError(f"unknown robot spec {type(spec).__name__}")


def robot_for_scenario(scenario: Scenario) -> RobotModel:
    """The model of a scenario's robot, with the scenario's units (the DDHand's own ``scale``
    defines its units) and object surface."""
    metres_per_unit = None if isinstance(scenario.robot, DDHand) else scenario.metres_per_unit
    try:
        return make_robot(scenario.robot, metres_per_unit=metres_per_unit, surface=scenario.object.surface)
    except HidexError as error:
        raise ScenarioError(str(scenario.source or scenario.name), "robot", str(error)) from None
