"""Shared helpers for the execution-stack tests: a stand-in DDHand kinematics and planned paths.

The stand-in implements the execution half of ``RobotModel`` (joint limits, IK, FK) on the
linkage end points E1, E2 (metres, hand frame). The DDHand paths the tests stream are the
linkage end points of plans our planner made for shipped scenarios (``tests/data/plans``,
written by ``tests/data/record_plan_paths.py``), so their joint paths are built without the
planner-side robot model. The reference planner's DDHand plans store the same four columns
first in their ``output.csv``; the tests over those run only when ``HIDEX_REFERENCE_DATA``
names the reference task folders.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hidex.hardware.retiming import KinematicLimits
from hidex.hardware.config import default_config
from hidex.robots.base import IKResult

LINK_A, LINK_B, HALF_SPACING = 0.050, 0.030, 0.037
THETA1_MIN = np.deg2rad(-140.0)
THETA2_RANGE = np.deg2rad([-27.8, 87.8])
PLANS = Path(__file__).parent / "data" / "plans"
DDHAND_PLANS = ("peg_in_hole_side", "flip_pinch")  # shipped scenarios with a recorded plan in PLANS
DDHAND_TASKS = ("ddhand_flip_pinch", "ddhand_occluded_grasp", "ddhand_peg_in_hole_side",
                "ddhand_peg_in_hole_upward", "ddhand_push_reorient")  # the reference planner's DDHand folders


class EndPointHand:
    """Two mirrored 2-link fingers; 'fingertips' are the linkage end points (x, 0, z) in metres."""

    finger_count = 2
    joint_names = ("f1_theta1", "f1_theta2", "f2_theta1", "f2_theta2")

    def joint_limits(self) -> tuple[np.ndarray, np.ndarray]:
        lo = np.array([THETA1_MIN, THETA2_RANGE[0], THETA1_MIN, THETA2_RANGE[0]])
        hi = np.array([0.0, THETA2_RANGE[1], 0.0, THETA2_RANGE[1]])
        return lo, hi

    def inverse_kinematics(self, fingertips: np.ndarray) -> IKResult:
        tips = np.asarray(fingertips, dtype=float)
        qx = np.stack([tips[:, 0, 0] + HALF_SPACING, HALF_SPACING - tips[:, 1, 0]], axis=1)
        qz = tips[:, :, 2]
        rho2 = qx**2 + qz**2
        ok = ((rho2 > (LINK_A - LINK_B) ** 2) & (rho2 < (LINK_A + LINK_B) ** 2)).all(axis=1)
        phi = np.arccos(np.clip((rho2 - LINK_A**2 - LINK_B**2) / (2 * LINK_A * LINK_B), -1, 1))
        t1 = np.arctan2(qz, qx) - np.arctan2(LINK_B * np.sin(phi), LINK_A + LINK_B * np.cos(phi))
        joints = np.stack([t1[:, 0], t1[:, 0] + phi[:, 0], t1[:, 1], t1[:, 1] + phi[:, 1]], axis=1)
        return IKResult(joints, ok, tuple("" if k else "unreachable" for k in ok))

    def forward_kinematics(self, joints: np.ndarray) -> np.ndarray:
        j = np.asarray(joints, dtype=float)
        x = LINK_A * np.cos(j[:, [0, 2]]) + LINK_B * np.cos(j[:, [1, 3]])
        z = LINK_A * np.sin(j[:, [0, 2]]) + LINK_B * np.sin(j[:, [1, 3]])
        out = np.zeros((len(j), 2, 3))
        out[:, 0, 0] = x[:, 0] - HALF_SPACING
        out[:, 1, 0] = HALF_SPACING - x[:, 1]
        out[:, :, 2] = z
        return out


def _end_points(rows: np.ndarray) -> np.ndarray:
    """(K, 2, 3) 'fingertips' of EndPointHand from rows [E1x, E1z, E2x, E2z]."""
    tips = np.zeros((len(rows), 2, 3))
    tips[:, 0, 0], tips[:, 0, 2], tips[:, 1, 0], tips[:, 1, 2] = np.asarray(rows, dtype=float).T
    return tips


def _joint_path(tips: np.ndarray) -> np.ndarray:
    ik = EndPointHand().inverse_kinematics(tips)
    assert ik.ok.all()
    return ik.joints


def planned_end_points(name: str) -> np.ndarray:
    """(K, 2, 3) linkage end points of our recorded DDHand plan of shipped scenario ``name``, metres."""
    return _end_points(np.loadtxt(PLANS / f"ddhand_{name}.csv", delimiter=",", ndmin=2))


def planned_joint_path(name: str) -> np.ndarray:
    """(K, 4) joint path of our recorded DDHand plan of shipped scenario ``name``."""
    return _joint_path(planned_end_points(name))


def reference_end_points(reference_data: Path, task: str) -> np.ndarray:
    """(K, 2, 3) linkage end points of a reference DDHand plan (output.csv columns 1-4), metres."""
    return _end_points(np.loadtxt(reference_data / "ddhand_tasks" / task / "output.csv", delimiter=",",
                                  usecols=(0, 1, 2, 3)))


def reference_joint_path(reference_data: Path, task: str) -> np.ndarray:
    return _joint_path(reference_end_points(reference_data, task))


def ddhand_limits() -> KinematicLimits:
    lo, hi = EndPointHand().joint_limits()
    return KinematicLimits.build(lo, hi, default_config("ddhand").limits)


def delta_joint_path(robots: int = 6, waypoints: int = 12, seed: int = 0) -> np.ndarray:
    """A smooth random carriage-height path (K, 3·robots) inside the actuator stroke, metres."""
    rng = np.random.default_rng(seed)
    base = rng.uniform(0.03, 0.07, size=3 * robots)
    phase = rng.uniform(0, 2 * np.pi, size=3 * robots)
    s = np.linspace(0, 1, waypoints)[:, None]
    return base + 0.01 * np.sin(2 * np.pi * s + phase) - 0.01 * np.sin(phase)


def assert_round_trips(tips: np.ndarray, what: str) -> None:
    hand = EndPointHand()
    lo, hi = hand.joint_limits()
    ik = hand.inverse_kinematics(tips)
    assert ik.ok.all(), what
    assert np.allclose(hand.forward_kinematics(ik.joints), tips, atol=1e-12)
    assert np.all(ik.joints >= lo) and np.all(ik.joints <= hi), what


def test_end_point_hand_round_trips_our_recorded_plans():
    for name in DDHAND_PLANS:
        assert_round_trips(planned_end_points(name), name)


def test_end_point_hand_round_trips_every_reference_plan(reference_data):
    for task in DDHAND_TASKS:
        assert_round_trips(reference_end_points(reference_data, task), task)


# ---- synthetic plans for shipped scenarios (execution tests only: no mechanics) -----------

def plan_step(robot, pose, fingers, previous=None, poses=10):
    """A PlanStep holding ``fingers`` (FingerContact or None) while the object moves from ``previous`` to ``pose``."""
    from hidex.plan import PlanStep

    pose = np.asarray(pose, dtype=float)
    points = np.array([f.point if f is not None else [np.nan] * 3 for f in fingers], dtype=float)
    normals = np.array([f.normal if f is not None else [0.0] * 3 for f in fingers], dtype=float)
    tips = robot.fingertip_positions(pose, points, normals)
    path = pose[None] if previous is None else np.array([previous + (pose - previous) * s
                                                         for s in np.linspace(0, 1, poses)])
    return PlanStep(pose=pose, env_contacts=[], env_mode=None, fingers=list(fingers),
                    fingertips=[None if f is None else tips[k] for k, f in enumerate(fingers)],
                    forces=[None] * len(fingers), path=path)


def ddhand_plan(scenario_name: str = "peg_in_hole_side", lift_cm: float = 1.0, relocate: bool = True):
    """Grasp the peg at its initial contacts, lift it, move one finger, slide it sideways."""
    from hidex.plan import FingerContact, Plan
    from hidex.robots import make_robot
    from hidex.scenario import load

    s = load(scenario_name)
    robot = make_robot(s)
    f1, f2 = (FingerContact(c.point, c.normal) for c in s.initial_contacts)
    x0 = s.start.copy()
    x1 = x0.copy()
    x1[2] += lift_cm
    x2 = x1.copy()
    x2[0] += 0.5
    moved = FingerContact(np.array([-0.5, 0.0, 0.555]), np.array([1.0, 0.0, 0.0])) if relocate else f1
    steps = [plan_step(robot, x0, [f1, f2]), plan_step(robot, x1, [f1, f2], x0),
             plan_step(robot, x1, [moved, f2], x1, poses=1), plan_step(robot, x2, [moved, f2], x1)]
    return s, robot, Plan(s.name, s.content_hash, "ddhand", s.units, 2, 0, steps)


def delta_plan(scenario_name: str = "passage_6", travel_cm: float = 1.0):
    """Two side fingers of the passage hold the block and push it along -y; one arrives midway."""
    from hidex.plan import FingerContact, Plan
    from hidex.robots import make_robot
    from hidex.scenario import load

    s = load(scenario_name)
    robot = make_robot(s)
    n = robot.finger_count
    left = FingerContact(np.array([-4.5, 3.43, 0.0]), np.array([1.0, 0.0, 0.0]))
    right = FingerContact(np.array([4.5, 3.43, 0.0]), np.array([-1.0, 0.0, 0.0]))
    arriving = FingerContact(np.array([-4.5, -0.49, 0.0]), np.array([1.0, 0.0, 0.0]))
    held = [left, right] + [None] * (n - 2)
    later = list(held)
    later[4] = arriving
    x0 = s.start.copy()
    x1 = x0.copy()
    x1[1] -= 0.5 * travel_cm
    x2 = x1.copy()
    x2[1] -= 0.5 * travel_cm
    steps = [plan_step(robot, x0, held), plan_step(robot, x1, held, x0),
             plan_step(robot, x1, later, x1, poses=1), plan_step(robot, x2, later, x1)]
    return s, robot, Plan(s.name, s.content_hash, "delta_array", s.units, n, 0, steps)


# ---- running a trajectory against the simulated devices -----------------------------------

TEST_GRACE_S = 0.2  # the peers' wall-clock patience with a stalled host (tests keep it short)
TEST_SILENCE_S = 0.6  # the host-silent drill (must exceed TEST_GRACE_S plus the device watchdog)
SETTLE_S = 1.0  # how long a device may take to brake on its own after the host has gone


def _run(simulate, make_driver, traj, lim, injection, log_path, cfg, home):
    """Stream ``traj`` to the simulated device ``simulate`` starts; returns (report, the simulation)."""
    from hidex.cli.interrupt import Interrupt
    from hidex.hardware.executor import execute
    from hidex.hardware.prepare import PreparedRun
    from hidex.hardware.run_log import RunLog

    start = traj.positions[0] if home is None else home
    with simulate(cfg, lim.lower, lim.upper, start, injection, traj.duration, TEST_GRACE_S) as sim:
        log = RunLog(log_path, cfg.control_rate_hz, cfg.log_decimation) if log_path else None
        try:
            with Interrupt(repeat="ignore") as stop:  # the sigint drill's Ctrl-C, as hidex-run handles it
                report = execute(PreparedRun(traj, lim, None, (), None, None, config=cfg), make_driver(sim),
                                 [log] if log else [], injection, approach=False, stop=stop,
                                 silence_drill_s=TEST_SILENCE_S)
        finally:
            if log is not None:
                log.close()
        if injection is None or injection.kind != "device-silent":  # a hung device never settles
            sim.settle(SETTLE_S)
        return report, sim


def run_ddhand(traj, lim, injection=None, log_path=None, config=None, home=None):
    """Stream ``traj`` to a mock drive over a virtual CAN FD bus; returns (report, peer)."""
    from hidex.hardware.can_driver import DDHandCanDriver
    from hidex.sim.peers.harness import simulated_ddhand

    cfg = config or default_config("ddhand")
    report, sim = _run(simulated_ddhand, lambda sim: DDHandCanDriver(cfg, sim.bus_factory), traj, lim, injection,
                       log_path, cfg, home)
    return report, sim.peer


def run_delta(traj, lim, injection=None, log_path=None, config=None):
    """Stream ``traj`` to mock delta modules behind a pty; returns (report, module bank)."""
    import dataclasses

    from hidex.hardware.serial_driver import DeltaSerialDriver
    from hidex.sim.peers.harness import simulated_delta

    cfg = config or default_config("delta_array")
    joints = traj.positions.shape[1]
    report, sim = _run(simulated_delta,
                       lambda sim: DeltaSerialDriver(dataclasses.replace(cfg, link=sim.link), joints),
                       traj, lim, injection, log_path, cfg, None)
    return report, sim.bank


def delta_limits(joints: int):
    from hidex.hardware.retiming import KinematicLimits

    return KinematicLimits.build(np.full(joints, 0.005), np.full(joints, 0.0985), default_config("delta_array").limits)


def read_log(path):
    """(summary, {topic: [decoded JSON messages]}) of an MCAP run log."""
    import json

    from mcap.reader import make_reader

    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        out: dict = {}
        for _, channel, message in reader.iter_messages():
            out.setdefault(channel.topic, []).append(json.loads(message.data))
    return summary, out
