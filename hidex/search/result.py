"""What a planner run returns: its status, the plan, typed statistics; and what progress callbacks see.

The statistics are the ``hidex-plan --json`` object and, without the wall-clock figures, the
plan file's ``statistics`` (docs/plan-format.md): ``to_json()`` gives that dict with its keys in
their historic order, since the plan's bytes depend on it. ``PlanStatistics`` also reads as a
mapping (``stats["rollouts"]``), as the free dict it replaces did.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

from hidex.plan import Plan

WALL_CLOCK_STATISTICS = ("solution_found_time_s", "planning_time_s", "time_limit_hit")
_OPTIONAL = ("level2_nodes", "rejected_paths")  # present only when set: solved runs, CMGMP runs


class PlanStatus(StrEnum):
    """Why a search ended as it did (``PlanResult.failure`` says it in words)."""

    SOLVED = "solved"
    STOPPED = "stopped"  # the caller's stop, before a first solution
    BUDGET_SPENT = "budget_spent"  # planner.mcts.max_rollouts rollouts without a solution
    TIME_LIMIT = "time_limit"  # the wall-time cap, before a first solution
    START_UNREACHABLE = "start_unreachable"  # no solution, and no finger reaches the object at the start
    NO_CONTACT_SEQUENCE = "no_contact_sequence"  # the final Level-2 search completed no contact sequence
    STEP_CHECK_FAILED = "step_check_failed"  # Level 3 refused a step of the final path
    FINAL_CHECK_FAILED = "final_check_failed"  # the plan file failed verify_plan's check from scratch


@dataclass(frozen=True)
class PlanStatistics(Mapping):
    """The figures of one run (docs/planner.md); None where the run has none (no solution)."""

    solved: bool
    solution_found_time_s: float | None
    planning_time_s: float
    nodes_in_tree: int
    rrt_nodes: int
    solution_length: int | None
    travel_distance_ratio: float | None
    finger_relocations: int | None
    finger_change: float | None
    env_contact_changes: int | None
    grasp_centroid_distance: float | None
    reward: float
    seed: int
    time_limit_hit: bool
    rollouts: int
    first_solution_rollout: int | None
    friction_margin: float | None
    holding_margin: float | None
    holding_robustness: float | None
    level2_nodes: int | None = None
    rejected_paths: int | None = None

    def to_json(self) -> dict[str, Any]:
        """The historic dict: every field in order, the optional ones only when set."""
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        return {k: v for k, v in out.items() if k not in _OPTIONAL or v is not None}

    def recorded(self) -> dict[str, Any]:
        """What a plan file keeps: everything but the wall-clock figures, so one seed gives one file."""
        return {k: v for k, v in self.to_json().items() if k not in WALL_CLOCK_STATISTICS}

    def replace(self, **changes: Any) -> PlanStatistics:
        return dataclasses.replace(self, **changes)

    def __getitem__(self, key: str) -> Any:
        doc = self.to_json()
        if key not in doc:
            raise KeyError(key)
        return doc[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.to_json())

    def __len__(self) -> int:
        return len(self.to_json())


@dataclass
class PlanResult:
    """A plan (None unless ``status`` is ``SOLVED``), the run's statistics and, when unsolved, why."""

    status: PlanStatus
    plan: Plan | None
    statistics: PlanStatistics
    failure: str = ""  # why no plan was returned, in words

    @property
    def solved(self) -> bool:
        return self.status is PlanStatus.SOLVED


@dataclass(frozen=True)
class Progress:
    """What a progress callback is told after every Level-1 rollout (not the search itself)."""

    rollouts: int
    solved: bool  # a first solution exists
    best_value: float  # the best root-to-leaf value so far (the reward of the plan it would give)
    elapsed_s: float
    nodes: int  # Level-1 nodes in the tree
