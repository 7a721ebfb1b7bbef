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
from hidex.search import PlanResult, Progress, SearchSettings, Termination, plan_scenario
from hidex.search.verify import verify_plan

__all__ = ["Execution", "execute", "load", "solve", "verify"]


def load(spec: str | Path, assets: Path | None = None, overrides: Mapping[str, Any] | None = None) -> Scenario:
    """A shipped scenario by name, a scenario YAML file or a reference task folder (``hidex.scenario.load``);
    ``overrides`` sets dotted fields, e.g. ``{"planner.mcts.max_rollouts": 20}``."""
    return load_scenario(spec, assets=assets, overrides=overrides)


def solve(scenario: Scenario, seed: int = 0, *, time_limit: float | None = None,
          settings: SearchSettings | None = None, progress: Callable[[Progress], None] | None = None,
          stop: Callable[[], bool] | Termination | None = None) -> PlanResult:
    """Plan ``scenario`` with ``seed`` (``hidex.search.plan_scenario``): the same seed gives the same plan.

    ``stop`` (a callable or a ``Termination``) ends the search early with the best plan so far;
    ``progress`` is shown a ``Progress`` snapshot after every rollout."""
    return plan_scenario(scenario, seed=seed, time_limit=time_limit, settings=settings, progress=progress, stop=stop)


def verify(plan: Plan, scenario: Scenario) -> list[str]:
    """The problems ``hidex-plan --verify`` and ``hidex-run``'s pre-flight find in ``plan``; [] when it is valid."""
    return verify_plan(plan, scenario)


def __getattr__(name: str):
    if name in ("Execution", "execute"):
        from hidex.api import execution

        return getattr(execution, name)
    raise AttributeError(f"module 'hidex.api' has no attribute {name!r}")
