"""Robot models the planner and the execution stack share: free spheres, the DDHand, the delta array."""

from hidex.robots.base import FEASIBLE, Feasibility, IKResult, RobotModel, SceneQueries
from hidex.robots.ddhand import DDHandModel
from hidex.robots.ddhand_kinematics import DDHandGeometry, DDHandMotorZero
from hidex.robots.delta_array import DeltaArrayModel
from hidex.robots.factory import make_robot, robot_for_scenario
from hidex.robots.free_spheres import FreeSpheresModel
from hidex.robots.linear_delta import DeltaRig, LinearDeltaGeometry

__all__ = [
    "FEASIBLE", "DDHandGeometry", "DDHandModel", "DDHandMotorZero", "DeltaArrayModel", "DeltaRig", "Feasibility",
    "FreeSpheresModel", "IKResult", "LinearDeltaGeometry", "RobotModel", "SceneQueries", "make_robot",
    "robot_for_scenario",
]
