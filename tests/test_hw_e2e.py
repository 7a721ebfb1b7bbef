"""End to end: joint trajectories through the virtual CAN FD bus and a pty serial pair, and whole plans."""


import numpy as np
import pytest

from hidex.hardware import protocol_can as C
from hidex.hardware.config import default_config
from hidex.hardware.prepare import prepare_plan
from hidex.hardware.retiming import retime
from hidex.scene.scene import Scene
from test_hw_support import (
    DDHAND_PLANS,
    DDHAND_TASKS,
    EndPointHand,
    ddhand_limits,
    ddhand_plan,
    delta_joint_path,
    delta_limits,
    delta_plan,
    planned_joint_path,
    read_log,
    reference_joint_path,
    run_ddhand,
    run_delta,
)


@pytest.fixture(scope="module")
def ddhand_short():
    q = planned_joint_path("peg_in_hole_side")[:20]
    lim = ddhand_limits()
    traj, _ = retime(q, lim, 12_000, EndPointHand(), 0.5e-3)
    return traj, lim


def test_ddhand_stream_plays_every_sample_at_12khz_device_time_without_underruns(ddhand_short, tmp_path):
    traj, lim = ddhand_short
    report, peer = run_ddhand(traj, lim, log_path=tmp_path / "run.mcap")
    n = len(traj.positions)
    assert report.fault is None, report.message
    assert report.deadline_misses == 0 and peer.underruns == 0
    assert peer.tick == n and peer.state == C.DriveState.DONE  # one device tick per sample
    assert report.samples_played == n and report.frames_sent >= n
    assert report.duration_s == pytest.approx((n - 1) / 12_000)
    assert peer.crc_errors == 0 and peer.sequence_errors == 0
    assert np.allclose(peer.target, traj.positions[-1], atol=C.ANGLE_LSB)
    assert report.max_joint_tracking_error < default_config("ddhand").safety.tracking_error_bound
    assert report.queue_level.max <= default_config("ddhand").stream.stream_lead
    summary, topics = read_log(tmp_path / "run.mcap")
    assert summary is not None and topics["/run/report"][0]["fault"] is None
    assert len(topics["/joint_targets"]) == pytest.approx(n / 12, abs=1)
    assert topics["/feedback"][-1]["index"] == n - 1


def test_delta_stream_plays_every_sample_at_500hz_without_underruns():
    q = delta_joint_path(6, 8)
    lim = delta_limits(q.shape[1])
    traj, _ = retime(q, lim, 500.0)
    report, bank = run_delta(traj, lim)
    assert report.fault is None, report.message
    assert report.deadline_misses == 0 and all(m.underruns == 0 for m in bank.modules.values())
    assert report.samples_played == len(traj.positions)
    assert bank.reader.errors == 0
    for module in bank.modules.values():
        assert module.tick >= len(traj.positions)  # padded to the last whole waypoint
        assert module.state.name == "DONE"
    assert report.max_joint_tracking_error < default_config("delta_array").safety.tracking_error_bound


def test_a_robot_away_from_the_start_is_approached_first(ddhand_short):
    traj, lim = ddhand_short
    cfg = default_config("ddhand")
    home = traj.positions[0] + np.array([0.05, -0.03, 0.0, 0.02])
    from hidex.hardware.can_driver import DDHandCanDriver
    from hidex.hardware.executor import execute
    from hidex.hardware.prepare import PreparedRun
    from hidex.sim.peers.harness import simulated_ddhand
    from test_hw_support import TEST_GRACE_S

    run = PreparedRun(traj, lim, None, (), None, None, config=cfg)
    with simulated_ddhand(cfg, lim.lower, lim.upper, home, None, traj.duration, TEST_GRACE_S) as sim:
        report = execute(run, DDHandCanDriver(cfg, sim.bus_factory))
        assert report.fault is None, report.message
        assert sim.peer.tick > len(traj.positions)
        assert np.allclose(sim.peer.target, traj.positions[-1], atol=C.ANGLE_LSB)


def test_a_robot_far_from_the_start_is_refused_before_moving(ddhand_short):
    traj, lim = ddhand_short
    report, peer = run_ddhand(traj, lim, home=traj.positions[0] + 0.01)
    assert report.fault == "device-fault" and "move it to the start" in report.message
    assert peer.tick == 0 and peer.queue_level == 0


def test_a_planned_ddhand_grasp_with_a_relocation_runs_end_to_end():
    scenario, robot, plan = ddhand_plan()
    run = prepare_plan(plan, scenario, robot, default_config("ddhand"), Scene.from_scenario(scenario), verify=False)
    assert run.retiming.within_bound and run.fingertips.kind.any()
    timeline, step_times = run.timeline()
    assert len(step_times) == len(plan.steps) and np.all(np.diff(step_times) >= 0)
    report, peer = run_ddhand(run.trajectory, run.limits)
    assert report.fault is None and report.deadline_misses == 0
    tips = robot.forward_kinematics(peer.target[None])[0]
    expected = robot.fingertip_positions(plan.steps[-1].pose, *_contacts(plan.steps[-1])) * 0.01
    assert np.allclose(tips, expected, atol=2e-4)  # the last target puts the fingers on the last contacts


def test_a_planned_delta_push_with_an_arriving_finger_runs_end_to_end():
    scenario, robot, plan = delta_plan()
    cfg = default_config("delta_array")
    run = prepare_plan(plan, scenario, robot, cfg, Scene.from_scenario(scenario), verify=False)
    assert run.trajectory.positions.shape[1] == 18 and run.interpolation_error < cfg.safety.path_deviation_bound_m
    report, bank = run_delta(run.trajectory, run.limits)
    assert report.fault is None and report.deadline_misses == 0


def assert_streams_without_underruns(q: np.ndarray) -> None:
    lim = ddhand_limits()
    traj, _ = retime(q, lim, 12_000, EndPointHand(), 0.5e-3)
    report, peer = run_ddhand(traj, lim)
    assert report.fault is None and report.deadline_misses == 0 and peer.tick == len(traj.positions)


@pytest.mark.slow
@pytest.mark.parametrize("name", DDHAND_PLANS)
def test_every_planned_ddhand_path_streams_without_underruns(name):
    assert_streams_without_underruns(planned_joint_path(name))


@pytest.mark.slow
@pytest.mark.parametrize("task", DDHAND_TASKS)
def test_every_reference_ddhand_plan_streams_without_underruns(reference_data, task):
    assert_streams_without_underruns(reference_joint_path(reference_data, task))


def _contacts(step):
    points = np.array([f.point if f else [np.nan] * 3 for f in step.fingers])
    normals = np.array([f.normal if f else [0.0] * 3 for f in step.fingers])
    return points, normals


def test_the_joint_dynamics_backend_is_replaceable(ddhand_short):
    """The seam a physics backend plugs into: the drive moves whatever JointDynamics it is given."""
    from hidex.hardware.can_driver import DDHandCanDriver
    from hidex.hardware.executor import execute
    from hidex.hardware.prepare import PreparedRun
    from hidex.sim.peers.harness import simulated_ddhand
    from test_hw_support import TEST_GRACE_S

    class Ideal:
        """Joints that are exactly where they were told to be: zero tracking error."""

        def __init__(self):
            self.steps = 0

        def reset(self, positions):
            self._x = np.array(positions, dtype=float)

        def step(self, targets):
            self.steps += len(targets)
            self._x = np.array(targets[-1], dtype=float)
            return np.array(targets, dtype=float)

        @property
        def positions(self):
            return self._x.copy()

    traj, lim = ddhand_short
    cfg = default_config("ddhand")
    ideal = Ideal()
    with simulated_ddhand(cfg, lim.lower, lim.upper, traj.positions[0], None, traj.duration, TEST_GRACE_S,
                          dynamics=ideal) as sim:
        report = execute(PreparedRun(traj, lim, None, (), None, None, config=cfg), DDHandCanDriver(cfg, sim.bus_factory),
                         approach=False)
    assert report.fault is None and ideal.steps == len(traj.positions)
    assert report.max_joint_tracking_error <= C.ANGLE_LSB
