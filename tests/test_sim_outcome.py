"""The physics outcome: the scenario's goal test, SI errors and the diagnosis of a miss; shared physics."""

import numpy as np
import pytest

from hidex.hardware.executor import RunReport
from hidex.scenario import load
from hidex.sim.backend import SharedPhysics
from hidex.sim.outcome import judge
from hidex.sim.simulation import Recording
from test_hw_support import ddhand_plan


class _Prepared:
    """Just what ``judge`` reads of a prepared run: the waypoint times and the planned object path."""

    def __init__(self, plan):
        from types import SimpleNamespace

        poses = np.array([s.pose for s in plan.steps])
        self.fingertips = SimpleNamespace(object_poses=poses, step=np.arange(len(poses)))
        self.trajectory = SimpleNamespace(waypoint_times=np.arange(len(poses), dtype=float))


def _recording(poses, touching, hits=None):
    n = len(poses)
    return Recording(times=list(np.arange(n, dtype=float)), object_poses=list(poses),
                     joints=[np.zeros(4)] * n, touching=touching, robot_hits_environment=hits or [False] * n)


@pytest.fixture(scope="module")
def peg():
    scenario, _, plan = ddhand_plan()
    return scenario, plan


def test_an_object_at_the_goal_has_reached_it(peg):
    scenario, plan = peg
    poses = [s.pose for s in plan.steps[:-1]] + [scenario.goal.pose]
    out = judge(RunReport("ddhand", 12_000.0), _recording(poses, [[True, True]] * len(poses)), _Prepared(plan),
                plan, scenario)
    assert out.reached_goal and out.failure is None
    assert out.object_final_position_error == 0.0 and out.object_final_rotation_error_rad == 0.0


def test_an_object_left_behind_while_both_fingers_touch_it_slipped(peg):
    scenario, plan = peg
    poses = [plan.steps[0].pose] * len(plan.steps)
    out = judge(RunReport("ddhand", 12_000.0), _recording(poses, [[True, True]] * len(poses)), _Prepared(plan),
                plan, scenario)
    assert not out.reached_goal and out.failure == "slip" and out.failure_step == 1
    assert out.object_final_position_error == pytest.approx(np.linalg.norm(poses[-1][:3] - scenario.goal.pose[:3]) / 100)


def test_a_missing_finger_is_lost_contact_and_a_fault_names_what_came_first(peg):
    scenario, plan = peg
    poses = [plan.steps[0].pose] * len(plan.steps)
    touching = [[True, False]] * len(poses)
    out = judge(RunReport("ddhand", 12_000.0), _recording(poses, touching), _Prepared(plan), plan, scenario)
    assert out.failure == "lost contact (finger 2)"
    faulted = RunReport("ddhand", 12_000.0, fault="tracking-error")
    out = judge(faulted, _recording(poses, touching), _Prepared(plan), plan, scenario)
    assert out.failure == "lost contact (finger 2), then fault: tracking-error" and not out.reached_goal


def test_the_cause_is_where_the_object_left_the_plan_for_good(peg):
    scenario, plan = peg
    times = np.arange(61) * 0.05  # the plan's steps are 1 s apart
    steps = np.minimum(times.astype(int), len(plan.steps) - 1)
    poses = [plan.steps[k].pose.copy() for k in steps]
    touching = [[True, True] for _ in times]
    for k in range(20, 23):  # a brief excursion at 1 s with finger 2 off: not the cause
        poses[k] = poses[k] + np.array([1.0, 0, 0, 0, 0, 0, 0])
        touching[k] = [True, False]
    poses[-1] = plan.steps[-2].pose  # left behind at the last step (the plan moves on by 0.5), both fingers on
    recording = _recording(poses, touching)
    recording.times = list(times)
    out = judge(RunReport("ddhand", 12_000.0), recording, _Prepared(plan), plan, scenario)
    assert not out.reached_goal and out.failure == "slip" and out.failure_step == len(plan.steps) - 1


def test_a_robot_pressing_on_the_environment_is_a_collision(peg):
    scenario, plan = peg
    poses = [plan.steps[0].pose] * len(plan.steps)
    out = judge(RunReport("ddhand", 12_000.0), _recording(poses, [[True, True]] * len(poses), [True] * len(poses)),
                _Prepared(plan), plan, scenario)
    assert out.failure == "collision"


class _Counting:
    """A stand-in for PhysicsDynamics: records the blocks the shared world is stepped with."""

    def __init__(self, joints):
        self.blocks, self.positions = [], np.zeros(joints)

    def step(self, block):
        self.blocks.append(block.copy())

    def reset(self, positions):
        self.positions = np.asarray(positions, float).copy()


def test_shared_physics_steps_only_as_far_as_every_module_has_targets():
    dyn = _Counting(6)
    shared = SharedPhysics(dyn, [np.arange(3), np.arange(3, 6)])
    a, b = shared.module(0, 12), shared.module(1, 12)
    a.step(np.ones((5, 12)))
    assert dyn.blocks == []
    b.step(2 * np.ones((3, 12)))
    assert len(dyn.blocks) == 1 and dyn.blocks[0].shape == (3, 6)
    assert np.allclose(dyn.blocks[0][:, :3], 1) and np.allclose(dyn.blocks[0][:, 3:], 2)
    b.step(2 * np.ones((4, 12)))
    assert [len(x) for x in dyn.blocks] == [3, 2]
    b.reset(np.full(12, 7.0))
    assert np.allclose(dyn.positions, [0, 0, 0, 7, 7, 7])
    assert a.positions.shape == (12,) and np.allclose(b.positions[:3], 7) and np.allclose(b.positions[3:], 0)


def test_scenario_goal_metric_is_the_planner_metric():
    s = load("peg_in_hole_side")
    from hidex.sim.outcome import scenario_metric

    goal = s.goal.pose
    shifted = goal.copy()
    shifted[2] += 0.1
    assert scenario_metric(s)(shifted, goal) == pytest.approx(0.1 * s.planner.characteristic_length)
