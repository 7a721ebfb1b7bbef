"""Level-1 object states and the search settings shared by the levels."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from hidex.contact.modes import CsMode
from hidex.scene.types import Contacts


@dataclass
class ObjectState:
    """One state of an object trajectory (docs/algorithm.md §1.2).

    ``mode_index`` indexes ``modes``: the cs mode the object follows to the next state
    (-1 for the last state and for refinement cuts). ``path`` holds the dense poses
    integrated from the previous state to this one (just ``[pose]`` for the first).
    """

    pose: np.ndarray
    contacts: Contacts
    modes: list[CsMode]
    mode_index: int
    path: np.ndarray

    @property
    def mode(self) -> CsMode | None:
        if 0 <= self.mode_index < len(self.modes):
            return self.modes[self.mode_index]
        return None


@dataclass(frozen=True)
class SearchSettings:
    """Knobs of the search beyond the scenario's planner options; defaults are the improved behaviour.

    The ``reference_*`` switches reproduce the reference's behaviour where it differs
    (docs/algorithm.md §13.1), for comparing against its numbers.
    """

    eta_level1: float = 0.1
    eta_level2: float = 0.1
    widening_alpha: float = 0.4
    level1_selection: str = "reference"  # "reference": Q = v + v_est, uniform p; "paper": λ and mode prior
    level2_candidates: int = 300
    level2_max_depth: int = 10
    level2_reach_candidates: int = 4  # pick the furthest-reaching of this many valid new finger sets (1: the reference)
    reference_uniform_draws: bool = False  # Level 2's "env" sampler draws over every set, reachable or not
    enumerate_sliding: bool = False  # extend with every sliding mode, not only sticking + cs-only
    check_relocation_paths: bool = True  # Level 2 asks the robot for a free-space relocation path
    check_free_fingers: bool = True  # Level 2 keeps fingers off the object (released, parked) out of its way
    # The RRT hands the object between finger sets only by relocations the staying fingers (and the
    # environment) can hold: "auto" where the environment touches the object or there is one finger
    # (a lone finger cannot let go mid-air); in hand, regrasps are left to Level 2.
    relocation_aware_rrt: str = "auto"  # "auto" | "always" | "never"
    rest_at_goal: bool = True  # a rollout ends at a goal-region node where some finger set holds the object at rest
    # A rollout that enters the goal region farther than this fraction of the tolerance from the
    # goal is extended once more toward the goal (open-loop execution drifts; 1.0: the reference).
    finish_fraction: float = 0.5
    reference_reward_wiring: bool = False  # B1/B2: score Level 2 with the Level-1 reward object
    reference_refine_distance: bool = False  # B11: the reference's refinement distance is always 1.0
    # The RRT asks the force checks with its whole extension twist, Level 2 with the raw pose
    # difference (drift correction included); ours: both with the mode's motion, one refinement step long.
    reference_check_twists: bool = False
    reference_refined_modes: bool = False  # the reference gives refined states no mode (Level 2 holds every contact)
    reference_free_motion: bool = False  # the object may move in 3-D even with a planar robot (the DDHand)
    reference_ignore_initial_contacts: bool = False  # B14: the reference never starts on the initial contacts
    reference_improve_by_time: bool = False  # improve a solution until max_time seconds, not for improve_rollouts
    persist_until_time_limit: bool = True  # keep searching (no early give-up) until a solution or the limit
    # Robustness as an objective: Level 2 prefers relocations held with a friction margin and scores
    # contact sequences by their weakest hold; Level 1 values paths by it and by how close to the
    # goal they end (False: the reference's rewards).
    robust_objective: bool = True


@dataclass
class Clock:
    """Budget bookkeeping of one planner run.

    The search is budgeted in work, so a seed gives the same plan on an idle and on a loaded
    machine: at most ``rollout_budget`` Level-1 rollouts before a first solution, then
    ``improve_rollouts`` more that improve it (or, with the reference's rule,
    ``reference_improve_by_time``, until ``improve_until`` seconds). ``limit`` is a wall-time
    safety cap that a normal run does not reach; ``time_limit_hit`` says when it was.
    """

    start: float = field(default_factory=time.perf_counter)
    limit: float = math.inf
    improve_until: float = math.inf
    improve_rollouts: float = math.inf
    rollout_budget: float = math.inf
    first_solution: float | None = None
    first_solution_rollout: int | None = None
    rollouts: int = 0
    rollouts_after_first: int = 0
    stop: Callable[[], bool] | None = None  # asked with the budgets: True ends the search where it is

    @property
    def stopped(self) -> bool:
        return self.stop is not None and self.stop()

    def elapsed(self) -> float:
        return time.perf_counter() - self.start

    def may_start_rollout(self) -> bool:
        """Whether the work budget allows another Level-1 rollout before a first solution."""
        return self.first_solution is not None or self.rollouts < self.rollout_budget

    @property
    def budget_spent(self) -> bool:
        """The search ended without a solution because its rollout budget ran out."""
        return self.first_solution is None and self.rollouts >= self.rollout_budget

    def start_rollout(self) -> None:
        """Count a Level-1 rollout (and, after the first solution, against the improvement budget)."""
        self.rollouts += 1
        if self.first_solution is not None:
            self.rollouts_after_first += 1

    def solution_found(self) -> None:
        """Record the first solution's time and rollout (later ones change nothing)."""
        if self.first_solution is None:
            self.first_solution = self.elapsed()
            self.first_solution_rollout = self.rollouts

    def stop_improving_limits(self) -> None:
        """Lift the improvement budgets: the final extraction belongs to the answer; only ``limit`` applies."""
        self.improve_until = self.improve_rollouts = math.inf

    def improve_again(self, rollouts: int, seconds: float) -> None:
        """Grant the improvement budgets once more from here (a solution was taken back)."""
        self.improve_rollouts = self.rollouts_after_first + rollouts
        self.improve_until = self.elapsed() + seconds

    def out_of_time(self) -> bool:
        if self.stopped:
            return True
        e = self.elapsed()
        if e > self.limit:
            return True
        improved = self.rollouts_after_first >= self.improve_rollouts or e > self.improve_until
        return self.first_solution is not None and improved
