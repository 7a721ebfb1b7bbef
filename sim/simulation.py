"""Build a physics simulation for a scenario and run a prepared trajectory through it on the wire.

``simulate(prepared, scenario, config, robot)`` is the one entry point: it builds the world and
the robot body from the **true** robot model (``true_robot``, default: the model the host
plans and solves IK with), puts the protocol peer on the other end of the same wire the
hardware uses (virtual CAN FD for the DDHand, a pty for the delta modules) with the physics
as its joint dynamics, streams the trajectory with the executor, and records the object and
the fingertips for the outcome and the video. Calibration passes a perturbed ``true_robot``
(another hand pose, link lengths, delta rigs) to see what a mis-calibrated rig does.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from hidex.hardware.rig_model import JointMap
from hidex.hardware.config import ChunkStream, RobotConfig
from hidex.hardware.driver import open_driver
from hidex.hardware.executor import RunReport, StopRequest, execute
from hidex.hardware.faults import Injection
from hidex.hardware.listener import Listener
from hidex.hardware.prepare import PreparedRun
from hidex.plan import Plan
from hidex.robots.base import RobotModel
from hidex.robots.ddhand import DDHandModel
from hidex.scenario.model import Scenario
from hidex.sim.backend import PhysicsDynamics, SharedPhysics, SimRobot
from hidex.sim.ddhand_body import DDHandBody, ServoGains
from hidex.sim.fingertip_body import FingertipBody, TipServo, fingertip_radius_and_patch
from hidex.sim.peers.dynamics import JointDynamics
from hidex.sim.peers.encoders import Encoders
from hidex.sim.peers.harness import device_blocks, simulated_device
from hidex.sim.world import PhysicsSettings, World

if TYPE_CHECKING:
    from hidex.sim.outcome import PhysicsOutcome

RECORD_HZ = 50.0  # object and fingertip samples per simulated second (outcome, video)
COLLISION_FORCE_N = 0.05  # a robot body pressing on the environment harder than this has hit it
PHYSICS_HZ_MIN = 1000.0  # sub-step slower control rates up to at least this physics rate
SIM_FEEDBACK_TIMEOUT_S = 2.0  # s, wall clock: the host's feedback watchdog in a physics simulation, at least
SIM_REPLY_TIMEOUT_S = 0.5  # s, wall clock: how long the host waits for a delta module's reply there, at least
# s, wall clock: how long a simulated device waits for a stalled host before it runs free (as a
# real one would: hold, underruns, watchdog); 0.5 s let a loaded machine end planar_reorient_5
# seed 5 "host-silent" in one sweep and "slip" in the one before
SIM_HOST_STALL_GRACE_S = 2.0


@dataclass(frozen=True)
class SimSettings:
    physics: PhysicsSettings = PhysicsSettings()
    hand: ServoGains = ServoGains()
    tips: TipServo = TipServo()
    record_hz: float = RECORD_HZ


@dataclass
class Recording:
    """What the simulation saw, every 1 / record_hz of device time."""

    times: list[float] = field(default_factory=list)
    object_poses: list[np.ndarray] = field(default_factory=list)  # scenario units
    joints: list[np.ndarray] = field(default_factory=list)  # measured wire joints
    touching: list[list[bool]] = field(default_factory=list)  # per finger: on the object
    normal_forces: list[np.ndarray] = field(default_factory=list)  # per finger: N on the object
    robot_hits_environment: list[bool] = field(default_factory=list)


class Simulation:
    """World + robot body + physics dynamics for one scenario at one control rate."""

    def __init__(self, scenario: Scenario, robot: RobotModel, rate_hz: float, settings: SimSettings = SimSettings()):
        self.scenario, self.robot, self.settings = scenario, robot, settings
        self.substeps = max(1, int(np.ceil(PHYSICS_HZ_MIN / rate_hz)))
        self.world = World(scenario, 1.0 / (rate_hz * self.substeps), settings.physics)
        self.body: SimRobot = build_robot_body(self.world, robot, scenario, settings)
        self.recording = Recording()
        every = max(1, int(round(rate_hz / settings.record_hz)))
        self.dynamics = PhysicsDynamics(self.world, self.body, rate_hz, self.substeps, self._record, every)

    def _record(self, ticks: int) -> None:
        r, w = self.recording, self.world
        r.times.append(ticks * self.dynamics.tick_s)
        r.object_poses.append(w.object_pose())
        r.joints.append(self.dynamics.positions)
        r.touching.append(self.body.touching(w.object))
        r.normal_forces.append(self.body.normal_forces(w.object))
        r.robot_hits_environment.append(any(any(self.body.touching(e, COLLISION_FORCE_N)) for e in w.environment))

    def close(self) -> None:
        self.world.close()

    def __enter__(self) -> "Simulation":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def build_robot_body(world: World, robot: RobotModel, scenario: Scenario, settings: SimSettings) -> SimRobot:
    friction = scenario.friction.robot
    if isinstance(robot, DDHandModel):
        return DDHandBody(world, robot, friction, settings.hand)
    radius, patch = fingertip_radius_and_patch(robot)
    return FingertipBody(world, robot, radius, friction, patch, settings.tips)


@dataclass
class SimRun:
    report: RunReport
    recording: Recording
    real_time_factor: float | None
    physics_hz: float
    outcome: "PhysicsOutcome | None" = None  # with ``simulate(plan=...)``: did the object reach the goal


def simulate(
    prepared: PreparedRun,
    scenario: Scenario,
    config: RobotConfig,
    robot: RobotModel,
    *,
    true_robot: RobotModel | None = None,
    true_joints: JointMap | None = None,
    listeners: Iterable[Listener] = (),
    injection: Injection | None = None,
    stop: StopRequest | None = None,
    plan: Plan | None = None,
    settings: SimSettings = SimSettings(),
) -> SimRun:
    """Stream ``prepared`` through the wire into a pybullet robot built from ``true_robot`` (default ``robot``).

    ``robot`` is the model the host used for IK (it checks the approach); ``true_robot`` is
    the robot that is really there, and ``true_joints`` its encoders (``drive = sign · model +
    zero_offset``; default: the drive speaks model joints), so a rig believed with other zeros
    or frames than the truth's shows what the miscalibration does to the object. ``listeners``,
    ``injection`` and ``stop`` go to ``execute``; with ``plan`` the run is also judged (an
    ``OutcomeListener``: ``SimRun.outcome``). Returns the executor's report and the recording.
    """
    from hidex.sim.outcome import OutcomeListener

    traj = prepared.trajectory
    home = traj.positions[0]
    config = simulated_host_config(config)
    lower, upper = prepared.limits.lower, prepared.limits.upper
    injection = injection and injection.aimed(traj.positions, traj.rate_hz)
    with Simulation(scenario, true_robot or robot, config.control_rate_hz, settings) as sim:
        dynamics = _device_dynamics(sim, config, home, true_joints)
        judge = OutcomeListener(sim.recording, prepared, plan, scenario) if plan is not None else None
        with simulated_device(config, lower, upper, home, injection, traj.duration, SIM_HOST_STALL_GRACE_S,
                              dynamics) as peer:
            driver = open_driver(config, len(home), link=peer.link, **peer.driver_options)
            run = dataclasses.replace(prepared, kinematics=robot)
            report = execute(run, driver, [*listeners, *([judge] if judge else [])], injection, config=config,
                             stop=stop)
        return SimRun(report, sim.recording, sim.dynamics.real_time_factor, config.control_rate_hz * sim.substeps,
                      judge.outcome if judge else None)


def _device_dynamics(sim: Simulation, config: RobotConfig, home: np.ndarray,
                     true_joints: JointMap | None) -> Callable[[int], JointDynamics]:
    """The physics each simulated controller moves (``device_blocks``), seen through the true encoders:
    a controller whose joints are exactly the robot's drives the world itself; controllers of some
    joints each (delta modules, their actuators padded) share it (``SharedPhysics``)."""
    blocks = device_blocks(config, len(home))
    if len(blocks) == 1 and blocks[0][1] == len(home):
        joints, width = blocks[0]
        whole = _encoders(sim.dynamics, true_joints, joints, width)
        whole.reset(home)
        return lambda index: whole
    shared = SharedPhysics(sim.dynamics, [joints for joints, _ in blocks])
    modules = [_encoders(shared.module(i, width), true_joints, joints, width) for i, (joints, width) in enumerate(blocks)]
    sim.dynamics.reset(home if true_joints is None else true_joints.to_model(home))
    return modules.__getitem__


def simulated_host_config(config: RobotConfig) -> RobotConfig:
    """``config`` with the host's wall-clock watchdogs at least ``SIM_FEEDBACK_TIMEOUT_S`` (feedback)
    and ``SIM_REPLY_TIMEOUT_S`` (a delta module's reply).

    They are meant for a device with its own real-time clock; the simulated device shares
    this machine's cores and runs physics at 0.4–1.5× real time (DDHand), so on a busy
    machine its answers stalled past the bounds now and then and a run ended "device-silent"
    where the same plan did not in the next run (3 of 50 DDHand runs with a slower rod
    contact model tried; a planar_reorient_6 run beside another simulation: "module 1 did not
    answer 3 times within 0.1 s"). A hung device is still caught, that much later.
    """
    timeout = max(config.safety.feedback_timeout_s, SIM_FEEDBACK_TIMEOUT_S)
    out = dataclasses.replace(config, safety=dataclasses.replace(config.safety, feedback_timeout_s=timeout))
    if isinstance(config.stream, ChunkStream):
        reply = max(config.stream.reply_timeout_s, SIM_REPLY_TIMEOUT_S)
        out = dataclasses.replace(out, stream=dataclasses.replace(config.stream, reply_timeout_s=reply))
    return out


def _encoders(dynamics: JointDynamics, joint_map: JointMap | None, joints: np.ndarray, width: int) -> JointDynamics:
    """``dynamics`` seen through the true encoders of ``joints`` (its first ``len(joints)`` of ``width``)."""
    if joint_map is None:
        return dynamics
    sign, offset = np.ones(width), np.zeros(width)
    sign[: len(joints)], offset[: len(joints)] = joint_map.sign[joints], joint_map.zero_offset[joints]
    return Encoders(dynamics, sign, offset)
