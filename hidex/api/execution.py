"""Executing a plan from Python: ``execute`` in one call, or the steps ``hidex-run`` takes one by one.

``prepare`` checks and retimes the plan, ``run_log`` opens its MCAP log, ``run_prepared`` streams
it (real robot, pybullet, or the protocol peers alone); ``hidex-run`` calls them with its
rehearsal, progress bar and Ctrl-C handler in between. pybullet loads for the physics only.
"""

from __future__ import annotations

import contextlib
import dataclasses
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from hidex.calibration.adapter import calibrated_robot
from hidex.errors import HidexError
from hidex.hardware import driver
from hidex.hardware.config import ROBOT_KINDS, Grip, RobotConfig, default_config, load_rig
from hidex.hardware.executor import RunReport, StopRequest, execute as stream
from hidex.hardware.faults import Injection, parse_injection
from hidex.hardware.listener import Listener
from hidex.hardware.prepare import PreparedRun, prepare_plan
from hidex.hardware.run_log import RunLog
from hidex.plan import Plan
from hidex.robots import make_robot
from hidex.robots.base import RobotModel
from hidex.scenario import Scenario
from hidex.scene.scene import Scene

if TYPE_CHECKING:  # pybullet loads for the physics simulation only
    from hidex.sim.outcome import PhysicsOutcome
    from hidex.sim.simulation import SimRun

__all__ = ["Execution", "execute", "grip_of", "prepare", "rig_config", "run_log", "run_prepared"]


@dataclass(frozen=True)
class Execution:
    """One execution of a plan: the executor's report, the run it streamed and, in physics, the outcome."""

    report: RunReport
    prepared: PreparedRun
    outcome: PhysicsOutcome | None = None  # physics only: where the object ended, and why it missed
    simulation: SimRun | None = None  # physics only: the recording, real-time factor and physics rate

    @property
    def done(self) -> bool:
        """The task was done: streamed to the end and, in physics, the object reached the goal (``hidex-run``'s exit 0)."""
        return self.report.fault is None and (self.outcome is None or self.outcome.reached_goal)


def rig_config(kind: str, rig: RobotConfig | Path | str | None = None) -> RobotConfig:
    """The execution settings of robot ``kind``: a rig file's, or the default rig's."""
    if isinstance(rig, RobotConfig):
        return rig
    return default_config(kind) if rig is None else load_rig(rig, kind)


def grip_of(config: RobotConfig, grip: bool = True, min_force: float | None = None) -> Grip | None:
    """How held fingers press: the rig's grip (``min_force`` N at least, when given), or none (``grip=False``)."""
    if not grip:
        return None
    return config.grip if min_force is None else dataclasses.replace(config.grip, min_force=min_force)


def prepare(plan: Plan, scenario: Scenario, config: RobotConfig, grip: Grip | None, source: str = "plan",
            robot: RobotModel | None = None) -> PreparedRun:
    """The plan checked, retimed and ready to stream (``prepare_plan``) with the rig's calibrated robot by default."""
    robot = robot if robot is not None else calibrated_robot(scenario, config.calibration)
    return prepare_plan(plan, scenario, robot, config, Scene.from_scenario(scenario), grip, source)


@contextlib.contextmanager
def run_log(path: Path | str, plan: Plan, scenario: Scenario, prepared: PreparedRun, config: RobotConfig,
            mode: str) -> Iterator[RunLog]:
    """The run's MCAP log (a listener), opened with the run's settings and the plan as a scene."""
    with RunLog(path, config.control_rate_hz, config.log_decimation, prepared.joint_names) as log:
        log.info({"scenario": scenario.name, "robot": config.kind, "mode": mode, "config_source": config.source,
                  **prepared.info()})
        timeline, step_times = prepared.timeline()
        log.plan(plan, scenario, timeline, step_times, prepared.fingertips.points)
        yield log


def run_prepared(prepared: PreparedRun, plan: Plan, scenario: Scenario, config: RobotConfig, *,
                 hardware: bool = False, physics: bool = True, listeners: Iterable[Listener] = (),
                 fault: Injection | None = None, stop: StopRequest | None = None,
                 robot: RobotModel | None = None, true_robot: RobotModel | None = None) -> Execution:
    """Stream ``prepared``: on the real robot (``hardware``), into pybullet (``physics``), or into the
    protocol peers alone. ``robot`` is the model the host believes, ``true_robot`` the simulated one
    (default: the scenario's nominal robot)."""
    listeners = list(listeners)
    if hardware:
        joints = prepared.trajectory.positions.shape[1]
        return Execution(stream(prepared, driver.open_driver(config, joints), listeners, fault, config=config,
                                stop=stop), prepared)
    if physics:
        from hidex.sim.simulation import simulate

        robot = robot if robot is not None else calibrated_robot(scenario, config.calibration)
        sim = simulate(prepared, scenario, config, robot, true_robot=true_robot or make_robot(scenario),
                       listeners=listeners, injection=fault, stop=stop, plan=plan)
        return Execution(sim.report, prepared, sim.outcome, sim)
    from hidex.sim.peers.harness import simulated_device

    traj, limits = prepared.trajectory, prepared.limits
    joints = traj.positions.shape[1]
    fault = fault and fault.aimed(traj.positions, traj.rate_hz)
    with simulated_device(config, limits.lower, limits.upper, traj.positions[0], fault, traj.duration) as peer:
        device = driver.open_driver(config, joints, link=peer.link, **peer.driver_options)
        return Execution(stream(prepared, device, listeners, fault, config=config, stop=stop), prepared)


def execute(plan: Plan, scenario: Scenario, *, sim: bool = True, physics: bool = True,
            rig: RobotConfig | Path | str | None = None, grip: bool = True, grip_force: float | None = None,
            listeners: Iterable[Listener] = (), log: Path | str | None = None, fault: str | Injection | None = None,
            stop: StopRequest | None = None) -> Execution:
    """Execute ``plan`` on the scenario's robot as ``hidex-run --plan`` does: simulated (``sim``; in
    pybullet unless ``physics=False``) or on the real robot of ``rig`` (a rig file or ``RobotConfig``,
    needed with ``sim=False``). Refusals (pre-flight, a link not there) raise a ``HidexError``
    before anything moves; a fault during the run is the report's ``fault``. ``log``: an MCAP file;
    ``fault``: a simulation drill such as ``"bus-off@0.5"``; ``stop``: a controlled stop when its
    ``signal`` is set."""
    kind = scenario.robot.kind
    if kind not in ROBOT_KINDS:
        raise HidexError(f"scenario '{scenario.name}' has {kind} fingertips, which plan but drive no robot")
    if not sim and rig is None:
        raise HidexError("execution on the real robot needs its rig (a rig file or RobotConfig)")
    if isinstance(fault, str):
        fault = parse_injection(fault)
    if fault is not None and not sim:
        raise HidexError("a fault drill is a simulation drill; it is refused on the real robot")
    config = rig_config(kind, rig)
    if not sim:
        driver.probe(config)
    robot = calibrated_robot(scenario, config.calibration)
    prepared = prepare(plan, scenario, config, grip_of(config, grip, grip_force), robot=robot)
    with contextlib.ExitStack() as stack:
        extra = [] if log is None else [stack.enter_context(
            run_log(log, plan, scenario, prepared, config, "sim" if sim else "hardware"))]
        return run_prepared(prepared, plan, scenario, config, hardware=not sim, physics=physics,
                            listeners=[*extra, *listeners], fault=fault, stop=stop, robot=robot)
