"""One planner protocol and one mechanics strategy: HiDex and CMGMP answer ``solve(problem, stop,
seed)`` from a registry, and every ``dynamics`` value has its mechanics model."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from hidex.errors import HidexError
from hidex.scenario import load
from hidex.scenario.loader import DYNAMICS
from hidex.search import PLANNERS, Problem, Progress, plan_scenario, planner_for
from hidex.search.cmgmp import plan_cmgmp
from hidex.search.planner import termination
from hidex.search.mechanics_model import MODELS, Mechanics, mechanics_for


def test_every_dynamics_value_has_a_mechanics_model_that_the_task_asks():
    assert set(MODELS) == set(DYNAMICS)
    for name in DYNAMICS:
        model = mechanics_for(name)
        assert isinstance(model, Mechanics) and model.name == name
    problem = Problem.of(load("pick_card", overrides={"dynamics": "force_closure"}))
    assert problem.task(np.random.default_rng(0)).mechanics_model.name == "force_closure"


def test_the_planners_solve_a_problem_as_their_wrappers_plan_a_scenario():
    scenario = load("bookshelf")
    assert set(PLANNERS) == {"hidex", "cmgmp"}
    for name, wrapper in (("hidex", plan_scenario), ("cmgmp", plan_cmgmp)):
        problem = Problem.of(scenario)
        seen: list[Progress] = []
        result = planner_for(name, seen.append).solve(problem, termination(problem, None, None), seed=0)
        assert result.solved and seen and seen[-1].solved
        assert result.plan.to_json() == wrapper(scenario, seed=0).plan.to_json()


def test_an_unknown_planner_is_a_user_error():
    with pytest.raises(HidexError, match="unknown planner 'rrt'"):
        planner_for("rrt")


def test_task_is_the_only_window_on_robot_and_scene():
    """Levels 1–3, the RRT, the margins and the verifier never reach past the Task."""
    search = Path(__file__).resolve().parents[1] / "hidex" / "search"
    reach = re.compile(r"task\.(robot|scene)\b(?!_)")
    offenders = [f"{p.name}:{i}" for p in sorted(search.glob("*.py")) if p.name != "task.py"
                 for i, line in enumerate(p.read_text().splitlines(), 1) if reach.search(line)]
    assert not offenders
    assert "getattr(" not in (search / "task.py").read_text()  # the robot protocol holds what it calls
