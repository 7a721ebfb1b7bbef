"""HiDex from Python: load a scenario, plan it, verify the plan, execute it — one call each.

    import hidex
    scenario = hidex.load("occluded_grasp")
    result = hidex.solve(scenario, seed=0)
    problems = hidex.verify(result.plan, scenario)
    run = hidex.execute(result.plan, scenario, sim=True)

The command lines are built on these functions: ``hidex-plan`` plans and verifies with ``solve``
and ``verify``, ``hidex-run`` runs through ``hidex.api.execution``. Planning is ``solve``, not
``plan``: ``hidex.plan`` is the plan file's module. The execution stack (``execute``) loads on first
use, so planning alone does not import it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from hidex.plan import Plan
from hidex.scenario import Scenario, load as load_scenario
from hidex.search import PlanResult, Problem, Progress, SearchSettings, Termination, planner_for
from hidex.search.planner import termination
from hidex.search.verify import verify_plan

__all__ = ["Execution", "execute", "load", "solve", "verify"]


def load(spec: str | Path, assets: Path | None = None, overrides: Mapping[str, Any] | None = None) -> Scenario:
    """A shipped scenario by name, a scenario YAML file or a reference task folder (``hidex.scenario.load``);
    ``overrides`` sets dotted fields, e.g. ``{"planner.mcts.max_rollouts": 20}``."""
    return load_scenario(spec, assets=assets, overrides=overrides)


def solve(scenario: Scenario, seed: int = 0, *, planner: str = "hidex", time_limit: float | None = None,
          settings: SearchSettings | None = None, progress: Callable[[Progress], None] | None = None,
          stop: Callable[[], bool] | Termination | None = None) -> PlanResult:
    """Plan ``scenario`` with ``seed`` and the planner called ``planner`` (``hidex.search.PLANNERS``:
    ``hidex``, ``cmgmp``): the same seed gives the same plan.

    The search ends at the scenario's rollout budget, ``time_limit`` (s, a safety cap) or ``stop``
    (a callable or a ``Termination``), which keeps the best plan so far; ``progress`` is shown a
    ``Progress`` snapshot after every rollout."""
    problem = Problem.of(scenario, settings)
    return planner_for(planner, progress).solve(problem, termination(problem, time_limit, stop), seed)


def verify(plan: Plan, scenario: Scenario) -> list[str]:
    """The problems ``hidex-plan --verify`` and ``hidex-run``'s pre-flight find in ``plan``; [] when it is valid."""
    return verify_plan(plan, scenario)


def __getattr__(name: str):
    if name in ("Execution", "execute"):
        from hidex.api import execution

        return getattr(execution, name)
    raise AttributeError(f"module 'hidex.api' has no attribute {name!r}")
