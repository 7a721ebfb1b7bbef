"""When a search ends (OMPL's termination condition): a wall-time cap, a rollout budget, a user stop.

    Termination.wall_time(300) | Termination.rollouts(200) | Termination.user(interrupted)

Combined with ``|`` the search ends at whichever comes first. The search's own bookkeeping stays
in ``states.Clock``, which ``clock()`` starts from the conditions.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from hidex.search.states import Clock


@dataclass(frozen=True)
class Termination:
    """Stop rules of one search; the rollout budget counts Level-1 rollouts before a first solution."""

    time_limit: float = math.inf  # s, wall time: a safety cap (the budgets count work)
    max_rollouts: float = math.inf
    stop: Callable[[], bool] | None = None  # asked as the search goes: True ends it with the best plan so far

    @staticmethod
    def wall_time(seconds: float) -> Termination:
        return Termination(time_limit=seconds)

    @staticmethod
    def rollouts(count: int) -> Termination:
        return Termination(max_rollouts=count)

    @staticmethod
    def user(stop: Callable[[], bool]) -> Termination:
        return Termination(stop=stop)

    def __or__(self, other: Termination) -> Termination:
        return Termination(min(self.time_limit, other.time_limit), min(self.max_rollouts, other.max_rollouts),
                           _either(self.stop, other.stop))

    def clock(self) -> Clock:
        """The bookkeeping of a search under these rules, its wall time counted from now."""
        return Clock(limit=self.time_limit, rollout_budget=self.max_rollouts, stop=self.stop)


def _either(a: Callable[[], bool] | None, b: Callable[[], bool] | None) -> Callable[[], bool] | None:
    if a is None or b is None:
        return a or b
    return lambda: a() or b()
