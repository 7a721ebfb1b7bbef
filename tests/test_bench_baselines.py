"""The two baselines: the per-timestep Level 2 of Fig. 5 and the CMGMP ablation of Table I."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hidex.bench.fig5 import run_fig5, sliding_cube_scenario, sliding_trajectory
from hidex.mechanics.forces import ForceProblem, quasistatic
from hidex.robots import make_robot
from hidex.scenario import load
from hidex.scene import Scene
from hidex.search import SearchSettings, plan_scenario
from hidex.search.cmgmp import contact_sequence, edge_of_states, plan_cmgmp
from hidex.search.level1 import refine
from hidex.search.level2 import Level2
from hidex.search.level2_baseline import OPTIMAL_CHANGE, Level2Baseline, baseline_settings
from hidex.search.level3 import check_steps
from hidex.search.rewards import baseline_level2
from hidex.search.states import Clock, ObjectState
from hidex.search.task import Task
from hidex.search.verify import verify_plan


def slide_task(steps: int, points: int, seed: int = 0, limit: float = 20.0):
    scenario = sliding_cube_scenario(steps, points)
    task = Task(scenario, Scene.from_scenario(scenario), make_robot(scenario), np.random.default_rng(seed),
                Clock(limit=limit))
    return task, sliding_trajectory(task, steps)


def test_the_slide_rests_on_the_ground_and_needs_a_pusher():
    task, traj = slide_task(4, 30)
    for s in traj:
        assert len(s.contacts) == 4 and np.allclose(s.contacts.normals, [0, 0, 1], atol=1e-6)
    l2 = Level2(task, traj, SearchSettings())
    assert not l2.finger_valid((-1,), 0)  # friction alone cannot slide the cube
    valid = [i for i in range(task.n_points) if l2.finger_valid((i,), 0)]
    assert valid and len(valid) < task.n_points
    slide = (0, 0, 0, 0) + (0, 1) * 4
    for i in valid:  # an independent force check agrees: each accepted point pushes the cube along +y
        pts, nrm = task.robot_point_contacts((i,), traj[0].pose)
        problem = ForceProblem(traj[0].contacts, slide, pts, nrm, task.external_wrench(traj[0].pose), 0.4, 0.8)
        assert quasistatic(problem)


def test_baseline_plans_every_timestep_with_valid_fingers():
    task, traj = slide_task(4, 20, seed=3)
    l2 = Level2Baseline(task, traj, baseline_settings())
    l2.search(50, 10)
    assert l2.optimal_found
    stack = [l2.root]
    while stack:  # every node: one timestep after its parent, fingers valid there
        n = stack.pop()
        for c in n.children.values():
            assert c.t == n.t + 1
            assert l2.finger_valid(c.fingers, c.t) and l2.transition_valid(n.fingers, c.fingers, c.t)
            stack.append(c)
    best = l2._best_terminal(l2.root)
    path = best.path()
    assert best.t == len(traj) - 1 and len(path) == len(traj) + 1
    change = l2.total_finger_change(path)
    assert change < OPTIMAL_CHANGE
    assert l2.score(path) == pytest.approx(baseline_level2(change / len(traj)))


def test_baseline_stops_at_its_time_limit_on_a_huge_space():
    task, traj = slide_task(8, 200, limit=0.5)
    l2 = Level2Baseline(task, traj, baseline_settings())
    l2.search(50, 10)
    assert task.clock.elapsed() < 3.0
    assert l2.s.eta_level2 == 0.2 and l2.s.level2_max_depth > len(traj)


@pytest.mark.parametrize("variant", ["relocation", "per_timestep"])
def test_fig5_runs_find_the_single_push_and_repeat_per_seed(variant):
    a = run_fig5(variant, 3, 20, seed=5, time_limit=20)
    b = run_fig5(variant, 3, 20, seed=5, time_limit=20)
    assert a.solved and a.finger_change == 1.0 and a.solution_found_time_s <= a.planning_time_s
    assert (a.level2_nodes, a.finger_change) == (b.level2_nodes, b.finger_change)


def test_edges_of_a_refined_trajectory_point_at_the_motion_they_lie_on():
    scenario = load("block_flip")
    task = Task(scenario, Scene.from_scenario(scenario), make_robot(scenario), np.random.default_rng(0))
    poses = [np.array([0, y, 0.5, 0, 0, 0, 1.0]) for y in (0.0, 0.35, 0.7)]
    traj = []
    for k, p in enumerate(poses):
        path = p[None, :] if k == 0 else np.linspace(poses[k - 1], p, 8)
        traj.append(ObjectState(p, task.contacts(p), [], -1, path))
    refined = refine(task, traj, scenario.planner, SearchSettings())
    assert len(refined) > len(traj)  # refine distance 0.1 cuts the 0.35 edges
    edges = edge_of_states(refined, traj)
    assert edges[0] == 0 and edges[-1] == 2 and edges == sorted(edges)
    for s, e in zip(refined, edges):  # each refined pose lies on the motion into traj[e]
        assert traj[max(e - 1, 0)].pose[1] - 1e-9 <= s.pose[1] <= traj[e].pose[1] + 1e-9


def test_contact_sequence_keeps_stored_sets_and_fails_when_nothing_holds():
    task, traj = slide_task(4, 30)
    l2 = Level2(task, traj, SearchSettings())
    pusher = next(i for i in range(task.n_points) if all(l2.finger_valid((i,), t) for t in range(4)))
    edges = list(range(4))
    path = contact_sequence(l2, [None, (pusher,), (pusher,), (pusher,)], edges)
    assert [n.fingers for n in path] == [(-1,), (pusher,)]  # one placement, carried to the end
    assert all(c.ok for c in check_steps(l2, path))
    # Lifted off the ground, one point finger cannot carry the cube's weight: no set holds.
    lifted = []
    for s in traj:
        pose = s.pose + np.array([0, 0, 3.0, 0, 0, 0, 0])
        lifted.append(ObjectState(pose, task.contacts(pose), [], -1, s.path + np.array([0, 0, 3.0, 0, 0, 0, 0])))
    assert len(lifted[0].contacts) == 0
    assert contact_sequence(Level2(task, lifted, SearchSettings()), [None] + [(pusher,)] * 3, edges) is None


@pytest.fixture(scope="module")
def pick_card_cmgmp():
    scenario = load("pick_card")
    return scenario, plan_cmgmp(scenario, seed=1)  # budgeted in rollouts: the same answer under any load


def test_cmgmp_plans_verify_and_report_the_planner_statistics(pick_card_cmgmp):
    scenario, result = pick_card_cmgmp
    assert result.solved, result.failure
    assert verify_plan(result.plan, scenario) == []
    st = result.statistics
    hidex_keys = set(plan_scenario(scenario, seed=1, time_limit=0.05).statistics)
    assert hidex_keys <= set(st)
    assert st["nodes_in_tree"] == st["rrt_nodes"] and st["rejected_paths"] >= 0
    assert result.plan.planner["algorithm"] == "cmgmp"
    steps = result.plan.steps
    changes = sum(1 for a, b in zip(steps, steps[1:]) if _fingers(a) != _fingers(b))
    assert st["finger_relocations"] == changes + 1  # the initial placement counts, as in the reference


def _fingers(step) -> list:
    return [None if f is None else tuple(np.round(f.point, 9)) for f in step.fingers]


@pytest.mark.slow
def test_cmgmp_is_deterministic_per_seed(pick_card_cmgmp):
    scenario, result = pick_card_cmgmp
    again = plan_cmgmp(scenario, seed=1)
    assert json.dumps(again.plan.to_json()) == json.dumps(result.plan.to_json())

