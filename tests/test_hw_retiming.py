"""Retiming: exact control rate, every limit respected, the fingertip deviation bound, no needless stops."""

import numpy as np
import pytest
import ruckig
from hypothesis import given, settings
from hypothesis import strategies as st

from hidex.hardware import retiming as R
from hidex.hardware.config import MotionLimits
from test_hw_support import (
    DDHAND_PLANS, DDHAND_TASKS, EndPointHand, ddhand_limits, planned_joint_path, reference_joint_path,
)

TOL = 1e-6


def assert_within_limits(traj: R.Trajectory, lim: R.KinematicLimits) -> None:
    dt = traj.dt
    assert np.all(np.abs(traj.velocities) <= lim.velocity * (1 + TOL))
    assert np.all(np.abs(traj.accelerations) <= lim.acceleration * (1 + TOL))
    # finite differences of what is actually streamed
    assert np.all(np.abs(np.diff(traj.positions, axis=0)) / dt <= lim.velocity * (1 + TOL))
    assert np.all(np.abs(np.diff(traj.accelerations, axis=0)) / dt <= lim.jerk * (1 + TOL))


def planar_deviation(hand, traj, waypoints) -> float:
    """Independent check: distance of every sampled fingertip from the planned piecewise-linear path."""
    tips = hand.forward_kinematics(waypoints)
    pts = hand.forward_kinematics(traj.positions)
    seg = np.clip(np.searchsorted(traj.waypoint_times, traj.times, side="right") - 1, 0, len(waypoints) - 2)
    worst = 0.0
    for f in range(2):
        a, b, p = tips[seg, f], tips[seg + 1, f], pts[:, f]
        ab = b - a
        s = np.clip(np.sum((p - a) * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1), 1e-30), 0, 1)
        worst = max(worst, float(np.linalg.norm(p - a - s[:, None] * ab, axis=1).max()))
    return worst


def assert_retimes_within_limits_rate_and_deviation(q: np.ndarray) -> None:
    hand, lim = EndPointHand(), ddhand_limits()
    traj, report = R.retime(q, lim, 12_000, hand, 0.5e-3)
    assert traj.rate_hz == 12_000 and traj.times[1] == 1 / 12_000
    assert_within_limits(traj, lim)
    # passes through every waypoint at its reported time, starts and ends at rest
    k = np.rint(traj.waypoint_times * 12_000).astype(int)
    assert np.allclose(traj.positions[0], q[0]) and np.allclose(traj.positions[-1], q[-1])
    assert np.allclose(traj.velocities[[0, -1]], 0.0)
    assert np.abs(traj.positions[k] - q).max() < lim.velocity.max() / 12_000
    assert report.within_bound and report.max_deviation_m <= 0.5e-3
    assert planar_deviation(hand, traj, q) <= 0.5e-3 + 1e-9


@pytest.mark.parametrize("name", DDHAND_PLANS)
def test_planned_paths_retime_within_limits_rate_and_deviation(name):
    assert_retimes_within_limits_rate_and_deviation(planned_joint_path(name))


@pytest.mark.parametrize("task", DDHAND_TASKS)
def test_reference_plans_retime_within_limits_rate_and_deviation(reference_data, task):
    assert_retimes_within_limits_rate_and_deviation(reference_joint_path(reference_data, task))


def test_chained_segments_do_not_stop_at_every_waypoint():
    hand, lim = EndPointHand(), ddhand_limits()
    q = planned_joint_path("flip_pinch")
    traj, report = R.retime(q, lim, 12_000, hand, 0.5e-3)
    keep, _ = R._merge_duplicates(q)
    rest_to_rest = sum(s.duration for s in R._segments(q[keep], np.zeros_like(q[keep]), lim))
    assert traj.duration < 0.9 * rest_to_rest
    assert report.rest_waypoints < 0.2 * len(q)


def test_subdivision_repairs_a_path_that_rest_to_rest_cannot_keep():
    """Long joint-space straight lines bow away from straight fingertip lines; subdivision fixes it."""
    hand, lim = EndPointHand(), ddhand_limits()
    q = planned_joint_path("flip_pinch")[::8]
    loose, _ = R.retime(q, lim, 12_000)
    assert planar_deviation(hand, loose, q) > 0.5e-3
    traj, report = R.retime(q, lim, 12_000, hand, 0.5e-3)
    assert report.subdivisions > 0 and report.within_bound
    assert planar_deviation(hand, traj, q) <= 0.5e-3 + 1e-9


def test_vectorised_evaluation_matches_ruckig_at_time_including_a_brake_phase():
    lim = R.KinematicLimits.build(-np.ones(2), np.ones(2), MotionLimits(1.0, 2.0, 10.0))
    otg, inp = ruckig.Ruckig(2), ruckig.InputParameter(2)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [0, 0], [1.5, 0.1], [0, 0]  # 1.5 > v_max
    inp.target_position, inp.target_velocity, inp.target_acceleration = [1, 0.5], [0.2, 0], [0, 0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = lim.velocity, lim.acceleration, lim.jerk
    traj = ruckig.Trajectory(2)
    otg.calculate(inp, traj)
    assert traj.profiles[0][0].brake.duration > 0
    starts = np.array([0.0, traj.duration])
    times = np.linspace(0, traj.duration, 2000, endpoint=False)  # the end itself starts the hold
    pos, vel, acc = R._evaluate([traj], starts, np.array([1, 0.5]), times)
    for t, p, v, a in zip(times[::50], pos[::50], vel[::50], acc[::50]):
        rp, rv, ra = traj.at_time(min(t, traj.duration))
        assert np.allclose(p, rp, atol=1e-12) and np.allclose(v, rv, atol=1e-12) and np.allclose(a, ra, atol=1e-9)


@settings(max_examples=25, deadline=None)
@given(st.integers(2, 12), st.integers(1, 6), st.integers(0, 2**31 - 1), st.sampled_from([500.0, 12_000.0]))
def test_random_paths_respect_every_limit_at_the_exact_rate(count, dof, seed, rate):
    rng = np.random.default_rng(seed)
    q = np.cumsum(rng.normal(scale=0.05, size=(count, dof)), axis=0)
    q[rng.random(count) < 0.2] = q[0]  # revisits and duplicates
    lim = R.KinematicLimits.build(np.full(dof, -9.0), np.full(dof, 9.0), MotionLimits(0.5, 5.0, 200.0))
    traj, report = R.retime(q, lim, rate)
    assert traj.positions.shape == (int(np.ceil(traj.waypoint_times[-1] * rate - 1e-9)) + 1, dof)
    assert_within_limits(traj, lim)
    assert np.allclose(traj.positions[-1], q[-1]) and np.allclose(traj.velocities[-1], 0)
    assert np.all(np.diff(traj.waypoint_times) >= 0)


def test_single_waypoint_is_a_one_sample_trajectory():
    lim = R.KinematicLimits.build(np.zeros(2), np.ones(2), MotionLimits(1.0, 1.0, 1.0))
    traj, report = R.retime(np.array([[0.5, 0.5]]), lim, 500.0)
    assert traj.positions.shape == (1, 2) and report.segments == 0


def test_stop_samples_come_to_rest_within_limits():
    lim = R.KinematicLimits.build(np.full(3, -3.0), np.full(3, 3.0), MotionLimits(2.0, 20.0, 2000.0))
    stop = R.stop_samples(np.zeros(3), np.array([1.9, -1.0, 0.0]), np.array([10.0, 0.0, -5.0]), lim, 12_000)
    assert len(stop) > 10
    v = np.diff(stop, axis=0) * 12_000
    assert np.abs(v).max() <= 2.0 * (1 + TOL)
    assert np.abs(v[-1]).max() < 1e-3


UNIT_BOX = R.KinematicLimits(np.array([-1.0, -1.0]), np.array([1.0, 1.0]), np.array([2.0, 2.0]),
                             np.array([20.0, 20.0]), np.array([500.0, 500.0]))


def test_a_waypoint_on_a_limit_is_not_overshot():
    # joint 0 arrives at its upper limit and turns back; passing waypoint 1 with the velocity
    # estimated from its neighbours, the jerk-limited segment overshot the limit by 0.024
    q = np.array([[0.01, 0.659], [1.0, -0.062], [0.946, 0.524], [-0.536, 0.696]])
    traj, report = R.retime(q, UNIT_BOX, 500.0)
    assert traj.positions.max() <= 1.0 + R.POSITION_TOLERANCE
    assert traj.positions.min() >= -1.0 - R.POSITION_TOLERANCE
    assert report.rest_waypoints >= 1
    np.testing.assert_allclose(traj.positions[-1], q[-1], atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(-1.3, 1.3), st.floats(-1.3, 1.3)), min_size=2, max_size=6))
def test_samples_stay_within_the_limits_of_waypoints_inside_them(points):
    q = np.clip(np.array(points), -1.0, 1.0)
    traj, _ = R.retime(q, UNIT_BOX, 500.0)
    assert np.abs(traj.positions).max() <= 1.0 + R.POSITION_TOLERANCE
