"""How a run ends: improvement for a count of rollouts (not seconds), plans well inside the goal region."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from hidex.robots import make_robot
from hidex.scenario import load
from hidex.scene import Scene
from hidex.search import SearchSettings, plan_scenario
from hidex.search.states import Clock
from hidex.search.task import Task


def test_improvement_stops_after_its_rollouts_and_only_after_a_solution():
    clock = Clock(improve_rollouts=2)
    for _ in range(5):
        clock.start_rollout()  # before a solution, rollouts are free
    assert not clock.out_of_time()
    clock.first_solution = clock.elapsed()
    clock.start_rollout()
    assert not clock.out_of_time()
    clock.start_rollout()
    assert clock.out_of_time()


def test_the_final_extraction_lifts_the_improvement_budgets_but_not_the_hard_cap():
    clock = Clock(improve_rollouts=0, improve_until=0.0)
    clock.first_solution = 0.0
    assert clock.out_of_time()
    clock.stop_improving_limits()
    assert not clock.out_of_time()
    assert math.isinf(clock.improve_until) and math.isinf(clock.improve_rollouts)
    assert Clock(limit=0.0).out_of_time()


def test_the_reference_rule_improves_for_seconds():
    clock = Clock(improve_until=0.0)
    assert not clock.out_of_time()
    clock.first_solution = 0.0
    assert clock.out_of_time()


def _end_distance(name: str, seed: int, settings: SearchSettings) -> float:
    scenario = load(name)
    result = plan_scenario(scenario, seed=seed, time_limit=30, settings=settings)
    assert result.solved, result.failure
    task = Task(scenario, Scene.from_scenario(scenario), make_robot(scenario), np.random.default_rng(0))
    return task.metric(result.plan.steps[-1].pose, scenario.goal.pose) / scenario.goal.tolerance


def test_quasistatic_plans_end_well_inside_the_goal_region():
    # bookshelf seed 3 ends on the tolerance's edge (0.99 of it) without the finishing extension
    assert _end_distance("bookshelf", 3, SearchSettings(finish_fraction=1.0)) > 0.5
    assert _end_distance("bookshelf", 3, SearchSettings()) <= 0.5


def test_a_seed_reproduces_its_plan_when_improvement_would_have_outlasted_max_time():
    # peg_in_hole_side seed 0 improved for the whole 5 s max_time before: two runs, two plans
    scenario = load("peg_in_hole_side")
    a, b = (plan_scenario(scenario, seed=0) for _ in range(2))
    assert not a.statistics["time_limit_hit"]
    assert json.dumps(a.plan.to_json()) == json.dumps(b.plan.to_json())


def test_the_rollout_budget_ends_a_search_that_finds_nothing():
    clock = Clock(rollout_budget=3)
    for _ in range(3):
        assert clock.may_start_rollout()
        clock.start_rollout()
    assert not clock.may_start_rollout() and clock.budget_spent
    clock.solution_found()
    assert clock.may_start_rollout() and not clock.budget_spent  # after a solution, improve_rollouts rules
    assert clock.first_solution_rollout == 3


def test_an_unreachable_task_stops_after_its_rollouts_not_its_time_limit():
    """The hand 20 cm above the table: no finger ever reaches the plate, and the search gives up
    after planner.mcts.max_rollouts rollouts, far inside the wall-time cap."""
    scenario = load("occluded_grasp", overrides={"robot.ddhand.hand_pose": [-1, 0, 28.3, 0, 0, 0, 1],
                                                 "planner.mcts.max_rollouts": 3})
    result = plan_scenario(scenario, seed=0, time_limit=120)
    assert not result.solved and result.statistics["rollouts"] == 3
    assert result.failure.startswith("no solution within 3 rollouts (planner.mcts.max_rollouts)")
    assert not result.statistics["time_limit_hit"]


def test_a_slow_machine_plans_the_same_plan(monkeypatch):
    """Budgets count work, so a machine 20 times slower (its clock seen running 20× faster)
    makes the same plan, byte for byte, as long as the wall-time cap is not reached."""
    import hidex.search.states as states

    scenario = load("pick_card")
    fast = plan_scenario(scenario, seed=2, time_limit=600)
    real = states.time.perf_counter
    origin = real()
    monkeypatch.setattr(states.time, "perf_counter", lambda: origin + 20.0 * (real() - origin))
    slow = plan_scenario(scenario, seed=2, time_limit=600)
    assert slow.statistics["planning_time_s"] > 5 * fast.statistics["planning_time_s"]
    assert json.dumps(fast.plan.to_json()) == json.dumps(slow.plan.to_json())


def test_robustness_scores_a_weak_hold_down_and_a_firm_one_fully():
    from hidex.search.level2 import ROBUST_FLOOR, robust_factor

    assert robust_factor(0.0) == ROBUST_FLOOR and robust_factor(-1.0) == ROBUST_FLOOR
    assert robust_factor(1.0) == robust_factor(2.0) == 1.0
    values = [robust_factor(m) for m in np.linspace(0, 1, 11)]
    assert all(a < b for a, b in zip(values, values[1:]))


def test_a_plan_reports_its_margins_in_the_statistics_and_on_every_step():
    scenario = load("peg_in_hole_side")
    result = plan_scenario(scenario, seed=0)
    st = result.statistics
    assert 0.0 <= st["friction_margin"] <= 1.0 and 0.0 <= st["holding_margin"] <= 1.0
    assert 0.0 <= st["holding_robustness"] <= 1.0
    steps = result.plan.steps
    assert all(s.margins is not None and 0.0 <= s.margins["friction"] <= 1.0 for s in steps)
    assert min(s.margins["friction"] for s in steps) == pytest.approx(st["friction_margin"])
    holds = [s.margins["holding_friction"] for s in steps if s.margins["holding_friction"] is not None]
    assert min(holds, default=1.0) == pytest.approx(st["holding_margin"])
    assert result.plan.statistics["holding_margin"] == st["holding_margin"]  # recorded in the file too
