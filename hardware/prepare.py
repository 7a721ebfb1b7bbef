"""From a plan (or a joint path) to a checked, retimed trajectory ready to stream.

plan → fingertip path (SI) → joint waypoints (robot IK) → ruckig retiming at the control
rate with the deviation bound → pre-flight checks → link budget. Anything that fails
raises a ``HidexError`` naming the check, before a driver is even opened.
"""

from __future__ import annotations

import dataclasses
from dataclasses import asdict, dataclass

import numpy as np

from hidex.hardware import preflight
from hidex.hardware import driver
from hidex.hardware.busload import LinkLoad
from hidex.hardware.config import Grip, RobotConfig
from hidex.hardware.fingertips import OBJECT_MOTION, FingertipPath, fingertip_path
from hidex.hardware.retiming import Kinematics, KinematicLimits, RetimingReport, Trajectory, retime
from hidex.plan import Plan
from hidex.robots.base import RobotModel, SceneQueries
from hidex.scenario.model import Scenario


@dataclass(frozen=True)
class PreparedRun:
    trajectory: Trajectory
    limits: KinematicLimits
    retiming: RetimingReport
    joint_names: tuple[str, ...]
    link_load: LinkLoad
    interpolation_error: float | None  # chunked links only
    fingertips: FingertipPath | None = None
    warnings: tuple[str, ...] = ()  # what may go wrong although every check passed (preflight.force_warnings)
    config: RobotConfig | None = None  # what it was prepared for (``execute`` streams with it by default)
    kinematics: Kinematics | None = None  # the robot model it was checked with (also checks an approach)

    def timeline(self) -> tuple[list[tuple[float, np.ndarray]], list[float]]:
        """(time, object pose) of every object-motion waypoint, and the time each plan step is reached."""
        path = self.fingertips
        assert path is not None
        times = self.trajectory.waypoint_times
        moving = np.flatnonzero(path.kind == OBJECT_MOTION)
        timeline = [(float(times[k]), path.object_poses[k]) for k in moving]
        step_times = []
        for i in range(int(path.step.max()) + 1):
            ks = moving[path.step[moving] == i]
            step_times.append(float(times[ks[-1]]) if ks.size else float(times[np.flatnonzero(path.step == i)[0]]))
        return timeline, step_times

    def info(self) -> dict:
        return {
            "samples": len(self.trajectory.positions),
            "duration_s": self.trajectory.duration,
            "rate_hz": self.trajectory.rate_hz,
            "joint_names": list(self.joint_names),
            "retiming": asdict(self.retiming),
            "link_load": {"nominal": self.link_load.nominal, "worst": self.link_load.worst,
                          "streams": list(self.link_load.lines)},
            "interpolation_error": self.interpolation_error,
            "warnings": list(self.warnings),
            "limits": {k: v.tolist() for k, v in asdict(self.limits).items()},
        }


def check_link(config: RobotConfig, joints: int) -> LinkLoad:
    """The link budget of the driver registered for ``config.kind``."""
    return driver.link_load(config, joints)


def prepare_joint_path(
    waypoints: np.ndarray,
    config: RobotConfig,
    lower: np.ndarray,
    upper: np.ndarray,
    joint_names: tuple[str, ...] = (),
    kinematics: Kinematics | None = None,
) -> PreparedRun:
    """Retime and check a joint path (K, J); with ``kinematics`` the deviation and workspace are checked too."""
    waypoints = np.asarray(waypoints, dtype=float)
    link_load = check_link(config, waypoints.shape[1])
    limits = KinematicLimits.build(lower, upper, config.limits)
    bad = (waypoints < limits.lower - preflight.LIMIT_TOLERANCE) | (waypoints > limits.upper + preflight.LIMIT_TOLERANCE)
    if bad.any():
        k, j = np.argwhere(bad)[0]
        name = joint_names[j] if joint_names else f"joint {j}"
        raise preflight.PreflightError(f"{name}: waypoint {k} at {waypoints[k, j]:.6g} is outside the position "
                                       f"limits [{limits.lower[j]:.6g}, {limits.upper[j]:.6g}]")
    bound = config.safety.path_deviation_bound_m if kinematics is not None else None
    trajectory, report = retime(waypoints, limits, config.control_rate_hz, kinematics, bound)
    preflight.check_deviation(report)
    preflight.check_samples(trajectory, limits, joint_names, kinematics)
    interpolation = preflight.check_interpolation(trajectory, config, kinematics)
    return PreparedRun(trajectory, limits, report, joint_names, link_load, interpolation, config=config,
                       kinematics=kinematics)


def prepare_plan(
    plan: Plan, scenario: Scenario, robot: RobotModel, config: RobotConfig, scene: SceneQueries | None,
    grip: Grip | None = None, source: str = "plan", verify: bool = True,
) -> PreparedRun:
    """Everything between a plan file and the first frame; ``grip`` as in ``fingertip_path``
    (``config.grip`` makes held fingers press with the planned forces).

    The plan is first checked like ``hidex-plan --verify`` does (``preflight.check_plan``; ``source``
    names it in the refusal). ``verify=False`` skips that, for tests of the later stages with
    hand-made plans only: every command verifies.
    """
    preflight.check_identity(plan, scenario, config.kind)
    config.limits.per_joint(len(robot.joint_names))  # a rig that cannot fit the robot is named before the plan
    if verify:
        preflight.check_plan(plan, scenario, source)
    path = fingertip_path(plan, robot, scene, grip, scenario.friction.robot)
    preflight.check_free_fingers(path, plan, robot, scene)
    joints = preflight.joint_waypoints(path, robot)
    lower, upper = robot.joint_limits()
    run = prepare_joint_path(joints, config, lower, upper, tuple(robot.joint_names), robot)
    return dataclasses.replace(run, fingertips=path, warnings=tuple(preflight.force_warnings(plan, grip)))


def approach(run: PreparedRun, measured: np.ndarray, config: RobotConfig, kinematics: Kinematics | None) -> Trajectory:
    """A checked rest-to-rest move (a straight joint-space line) from where the robot is to the first sample.

    Returned without its last sample (the trajectory's first). Refused beyond ``safety.max_approach``.
    """
    start = run.trajectory.positions[0]
    distance = float(np.abs(measured - start).max())
    if distance > config.safety.max_approach:
        raise preflight.PreflightError(
            f"the robot is {distance:.4g} from the trajectory start (at most {config.safety.max_approach:g} is "
            f"approached automatically); move it closer to the start first")
    traj, _ = retime(np.stack((measured, start)), run.limits, config.control_rate_hz)
    preflight.check_samples(traj, run.limits, run.joint_names, kinematics)
    return Trajectory(traj.rate_hz, traj.positions[:-1], traj.velocities[:-1], traj.accelerations[:-1],
                      traj.waypoint_times)
