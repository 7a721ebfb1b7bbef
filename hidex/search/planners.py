"""The planners behind one protocol (OMPL's ``Planner``), found by name.

HiDex and the CMGMP baseline both take a ``Problem`` (built once from a scenario), stop by a
``Termination`` and return a ``PlanResult``, so ``hidex.solve``, ``hidex-plan --planner`` and the
benchmarks run either the same way. A new planner is a class with ``name``, a ``progress``
callback and ``solve``, added to ``PLANNERS``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

from hidex.errors import HidexError
from hidex.search.cmgmp import Cmgmp
from hidex.search.planner import HiDex
from hidex.search.problem import Problem
from hidex.search.result import PlanResult, Progress
from hidex.search.termination import Termination


class Planner(Protocol):
    name: str
    progress: Callable[[Progress], None] | None  # shown a snapshot as the search goes

    def solve(self, problem: Problem, stop: Termination, seed: int = 0) -> PlanResult:
        """Plan ``problem`` with ``seed`` until ``stop``: the same seed gives the same plan."""
        ...


PLANNERS: dict[str, Callable[..., Planner]] = {HiDex.name: HiDex, Cmgmp.name: Cmgmp}


def planner_for(name: str, progress: Callable[[Progress], None] | None = None) -> Planner:
    """The planner called ``name`` (one of ``PLANNERS``), reporting to ``progress``."""
    make = PLANNERS.get(name)
    if make is None:
        raise HidexError(f"unknown planner {name!r}: one of {', '.join(PLANNERS)}")
    return make(progress)
