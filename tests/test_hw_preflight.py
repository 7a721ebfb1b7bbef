"""Pre-flight: bad plans and trajectories are refused before the first frame, with a clear reason."""

import dataclasses

import numpy as np
import pytest

from hidex.hardware.config import CanLink, default_config
from hidex.hardware.fingertips import PlanExecutionError
from hidex.hardware.preflight import PlanRefused, PreflightError, check_samples, interpolation_error
from hidex.hardware.prepare import prepare_joint_path, prepare_plan
from hidex.hardware.busload import BudgetError
from hidex.hardware.retiming import KinematicLimits, Trajectory, retime
from hidex.plan import FingerContact
from hidex.scene.scene import Scene
from test_hw_support import (
    EndPointHand,
    ddhand_limits,
    ddhand_plan,
    delta_joint_path,
    delta_limits,
    plan_step,
    planned_joint_path,
    run_ddhand,
)


def test_a_plan_over_a_joint_limit_is_rejected_before_the_first_frame():
    hand, lim = EndPointHand(), ddhand_limits()
    q = planned_joint_path("peg_in_hole_side")[:20].copy()
    q[10, 1] = lim.upper[1] + 0.01  # finger 1 distal link past its upper limit
    with pytest.raises(PreflightError, match=r"f1_theta2: waypoint 10 .* outside the position limits"):
        prepare_joint_path(q, default_config("ddhand"), lim.lower, lim.upper, hand.joint_names, hand)


def test_a_curve_that_overshoots_a_limit_between_waypoints_is_rejected():
    """Waypoints inside the limits can still give samples outside; ruckig ignores position limits."""
    lim = KinematicLimits.build(np.array([0.0]), np.array([1.0]), default_config("ddhand").limits)
    traj, _ = retime(np.array([[0.0], [1.0]]), lim, 12_000)
    bad = Trajectory(traj.rate_hz, traj.positions * 1.001, traj.velocities, traj.accelerations, traj.waypoint_times)
    with pytest.raises(PreflightError, match=r"joint 0: position 1\.0\d* at [\d.]+ s exceeds the limit 1"):
        check_samples(bad, lim)


def test_velocity_and_acceleration_violations_name_joint_time_and_limit():
    lim = KinematicLimits.build(np.zeros(2), np.ones(2), default_config("ddhand").limits)
    traj, _ = retime(np.array([[0.0, 0.0], [1.0, 0.5]]), lim, 12_000)
    fast = Trajectory(traj.rate_hz, traj.positions, traj.velocities * 1.5, traj.accelerations, traj.waypoint_times)
    with pytest.raises(PreflightError, match=r"a: velocity .* exceeds the limit 2"):
        check_samples(fast, lim, ("a", "b"))
    harsh = Trajectory(traj.rate_hz, traj.positions, traj.velocities, traj.accelerations * 2, traj.waypoint_times)
    with pytest.raises(PreflightError, match=r"acceleration .* exceeds the limit 20"):
        check_samples(harsh, lim, ("a", "b"))


def test_a_joint_curve_leaving_the_workspace_is_rejected():
    hand, lim = EndPointHand(), ddhand_limits()
    inside = np.array([[-1.6, 0.5, -1.6, 0.5], [-1.2, 1.0, -1.2, 1.0]])  # both fine
    traj, _ = retime(inside, lim, 12_000)
    check_samples(traj, lim, hand.joint_names, hand)
    folded = Trajectory(traj.rate_hz, traj.positions * 0 + np.array([-0.2, -0.2, -1.6, 0.5]),
                        traj.velocities * 0, traj.accelerations * 0, traj.waypoint_times)  # a straight finger
    with pytest.raises(PreflightError, match="workspace: .* unreachable"):
        check_samples(folded, lim, hand.joint_names, hand)


def test_rejected_plans_never_reach_the_drive():
    hand, lim = EndPointHand(), ddhand_limits()
    q = planned_joint_path("peg_in_hole_side")[:20].copy()
    q[5, 0] = lim.lower[0] - 0.1
    with pytest.raises(PreflightError):
        run = prepare_joint_path(q, default_config("ddhand"), lim.lower, lim.upper, hand.joint_names, hand)
        run_ddhand(run.trajectory, lim)  # never reached


def test_a_plan_for_another_scenario_or_robot_is_refused():
    scenario, robot, plan = ddhand_plan()
    scene = Scene.from_scenario(scenario)
    cfg = default_config("ddhand")
    other = dataclasses.replace(plan, scenario_hash="0" * 64)
    with pytest.raises(PreflightError, match="content hash 000000000000"):
        prepare_plan(other, scenario, robot, cfg, scene)
    with pytest.raises(PreflightError, match="made for robot 'ddhand', not 'delta_array'"):
        prepare_plan(plan, scenario, robot, default_config("delta_array"), scene)
    with pytest.raises(PreflightError, match="lengths in 'mm'"):
        prepare_plan(dataclasses.replace(plan, units="mm"), scenario, robot, cfg, scene)


def test_an_unreachable_contact_is_refused_naming_the_step():
    scenario, robot, plan = ddhand_plan()
    pose = plan.steps[1].pose.copy()
    pose[2] += 30.0  # 30 cm above: out of the hand's reach
    plan.steps.append(plan_step(robot, pose, plan.steps[-1].fingers, plan.steps[-1].pose))
    with pytest.raises(PreflightError, match=r"plan step 4 \(object motion, waypoint \d+\): unreachable: finger"):
        prepare_plan(plan, scenario, robot, default_config("ddhand"), Scene.from_scenario(scenario), verify=False)
    # the plan check comes first: a hand-made plan this far off the task fails it (PlanRefused, one line a problem)
    with pytest.raises(PlanRefused) as refused:
        prepare_plan(plan, scenario, robot, default_config("ddhand"), Scene.from_scenario(scenario))
    assert "preflight: plan: the last pose is 32.7 from the goal (tolerance 0.174, in the pose metric)" in refused.value.lines
    assert refused.value.lines[-1].endswith("; nothing moved")


def test_a_relocation_without_a_feasible_path_is_refused():
    scenario, robot, plan = ddhand_plan()
    inside = FingerContact(np.array([0.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]))  # the peg's centre
    plan.steps[2].fingers[0] = inside
    with pytest.raises(PlanExecutionError, match="plan step 2: no feasible relocation path for finger 1"):
        prepare_plan(plan, scenario, robot, default_config("ddhand"), Scene.from_scenario(scenario), verify=False)


def test_a_stream_the_bus_cannot_carry_is_refused_before_retiming():
    hand, lim = EndPointHand(), ddhand_limits()
    cfg = dataclasses.replace(default_config("ddhand"), link=CanLink(fd=False))
    q = planned_joint_path("peg_in_hole_side")[:5]
    with pytest.raises(BudgetError, match="classic CAN"):
        prepare_joint_path(q, cfg, lim.lower, lim.upper, hand.joint_names, hand)


def test_delta_interpolation_error_is_measured_and_small():
    q = delta_joint_path(2, 6)
    lim = delta_limits(q.shape[1])
    traj, _ = retime(q, lim, 500.0)
    err = interpolation_error(traj, 10)
    # linear interpolation of a jerk-limited curve over 20 ms: at most a·h²/8
    assert 0 < err <= lim.acceleration.max() * 0.02**2 / 8 + 1e-12
    assert interpolation_error(traj, 1) == 0.0


class ParkedInTheWay:
    """A stand-in robot whose parked finger 2 is in the object's way once the object passes x = 1."""

    finger_count = 2

    def park_positions(self):
        return np.array([[0.0, 0.0, 9.0], [1.5, 0.0, 0.0]])

    def free_finger_collides(self, pose, finger, positions, scene):
        return np.array([pose[0] >= 1.0 and np.allclose(p, [1.5, 0.0, 0.0]) for p in positions])


def test_a_free_finger_in_the_moving_objects_way_is_refused():
    from hidex.hardware.fingertips import OBJECT_MOTION, FingertipPath
    from hidex.hardware.preflight import check_free_fingers
    from hidex.plan import Plan

    held = FingerContact(np.array([-1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]))
    poses = [np.array([x, 0, 0, 0, 0, 0, 1.0]) for x in (0.0, 0.5, 1.0)]
    steps = [plan_step(None_robot(), poses[0], [held, None])] + [
        plan_step(None_robot(), p, [held, None], poses[0]) for p in poses[1:]]
    plan = Plan("s", "h", "free_spheres", "cm", 2, 0, steps)
    points = np.array([[[-1.0 + p[0], 0, 0], [np.nan] * 3] for p in poses]) * 0.01  # finger 2 parked (NaN)
    path = FingertipPath(points, np.arange(3), np.full(3, OBJECT_MOTION), np.array(poses))
    check_free_fingers(FingertipPath(points[:2], np.arange(2), np.full(2, OBJECT_MOTION), np.array(poses[:2])),
                       plan, ParkedInTheWay(), scene=object())
    with pytest.raises(PreflightError, match=r"plan step 2 \(object motion, waypoint 2\): free finger 2 .* in the way"):
        check_free_fingers(path, plan, ParkedInTheWay(), scene=object())


def None_robot():
    """plan_step's robot: reference points are the contact points."""
    from types import SimpleNamespace

    from hidex.geometry.pose import transform_points

    return SimpleNamespace(fingertip_positions=lambda pose, p, n: transform_points(pose, np.nan_to_num(p)))


def test_a_finger_planned_beyond_the_grip_is_warned_of_naming_step_force_and_remedy():
    """A hand-made plan (the plan check would refuse forces beyond the scenario's 1 N bound; a
    scenario with a larger or no bound gets this warning)."""
    scenario, robot, plan = ddhand_plan()
    cfg = default_config("ddhand")  # the grip presses with at most 1 N
    scene = Scene.from_scenario(scenario)
    inward = [f.normal for f in plan.steps[1].fingers]  # object frame = world here (identity pose)
    plan.steps[1].forces = [1.5 * inward[0], 0.4 * inward[1]]
    plan.steps[2].holding_forces = [None, 1.2 * inward[1]]  # finger 1 relocates into step 2, finger 2 holds
    warnings = prepare_plan(plan, scenario, robot, cfg, scene, cfg.grip, verify=False).warnings
    assert warnings == (
        "finger 1 is planned to press with up to 1.5 N (step 1), the grip with at most 1 N (rig grip.max_force): "
        "the object may slip; planner.max_finger_force: 1 in the scenario plans within it",
        "finger 2 is planned to press with up to 1.2 N (step 2), the grip with at most 1 N (rig grip.max_force): "
        "the object may slip; planner.max_finger_force: 1 in the scenario plans within it",
    )
    plan.steps[3].forces = [1.1 * inward[0], None]
    assert prepare_plan(plan, scenario, robot, cfg, scene, cfg.grip, verify=False).warnings[0].startswith(
        "finger 1 is planned to press with up to 1.5 N (2 steps from step 1)")
    plan.steps[3].forces = [None, None]
    assert prepare_plan(plan, scenario, robot, cfg, scene, verify=False).warnings == ()  # no grip: no force commanded
    plan.steps[1].forces = [0.9 * inward[0], 0.4 * inward[1]]
    plan.steps[2].holding_forces = None
    assert prepare_plan(plan, scenario, robot, cfg, scene, cfg.grip, verify=False).warnings == ()
