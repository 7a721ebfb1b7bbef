"""Problem / Termination / PlanResult: the stop rules combine, the statistics keep their historic
dict (hidex-plan --json, the plan file), a status says why a search ended."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from hidex.scenario import load
from hidex.search import PlanStatistics, PlanStatus, Problem, Progress, Termination, plan_scenario
from hidex.search.result import WALL_CLOCK_STATISTICS
from hidex.search.task import Task


def test_terminations_combine_to_whichever_comes_first():
    asked = []
    first = Termination.wall_time(300.0) | Termination.rollouts(50)
    both = first | Termination.user(lambda: asked.append(1) or False) | Termination(20, 80, lambda: True)
    assert (first.time_limit, first.max_rollouts, first.stop) == (300.0, 50, None)
    assert (both.time_limit, both.max_rollouts) == (20, 50) and both.stop() and asked == [1]
    clock = Termination.rollouts(2).clock()
    assert clock.limit == math.inf and clock.rollout_budget == 2 and not clock.stopped


def test_statistics_read_like_the_dict_they_replace():
    stats = PlanStatistics(True, 1.5, 2.0, 7, 9, 4, 1.1, 1, 0.5, 2, 0.3, 0.8, 3, False, 12, 5, 0.2, 0.1, 0.4)
    doc = stats.to_json()
    assert list(doc)[:3] == ["solved", "solution_found_time_s", "planning_time_s"] and "level2_nodes" not in doc
    assert stats["rollouts"] == 12 and stats.get("level2_nodes") is None and dict(stats) == doc
    solved = stats.replace(level2_nodes=30)
    assert list(solved.to_json())[-1] == "level2_nodes"
    assert not set(WALL_CLOCK_STATISTICS) & set(solved.recorded())


def test_a_search_reports_its_status_and_shows_progress_snapshots():
    scenario = load("bookshelf")
    seen: list[Progress] = []
    result = plan_scenario(scenario, seed=0, progress=seen.append)
    assert result.status == PlanStatus.SOLVED == "solved" and result.solved
    assert seen and all(isinstance(p, Progress) for p in seen) and seen[-1].solved
    assert [p.rollouts for p in seen] == sorted(p.rollouts for p in seen)
    assert result.plan.statistics == result.statistics.recorded()
    stopped = plan_scenario(scenario, seed=0, stop=Termination.user(lambda: True))
    assert stopped.status == PlanStatus.STOPPED and not stopped.solved and stopped.plan is None


def test_a_problem_is_the_scenario_in_working_units_with_its_scene_and_robot():
    scenario = load(Path(__file__).parent / "data" / "units" / "passage_2_m.yaml")  # metres, planned in cm
    problem = Problem.of(scenario)
    assert problem.units == scenario.units == "m" and problem.scenario.units == "cm"
    task = problem.task(np.random.default_rng(0))
    assert isinstance(task, Task) and task.scene is problem.scene and task.robot is problem.robot
