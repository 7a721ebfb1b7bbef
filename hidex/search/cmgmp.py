"""The CMGMP-style ablation of paper Table I (right columns): one RRT, no MCTS, first solution wins.

CMGMP [P ref 16] searches object motions and robot contacts together in a single RRT:
every tree node stores the finger set that carried the object into it (the RRT's
``search_with_manipulator_config`` behaviour), and a node whose stored set cannot carry
the next extension relocates to one that can. Here the shared ``RRT`` runs in that
mode, rooted at the start, cycling through the start's contact modes, until a path
reaches the goal. The robot contact sequence is read off the path: the stored set of
the node at the end of each motion holds the object during it, and a change of set
between nodes is a relocation. That sequence is checked with HiDex's own Level-2
predicates (``Level2.finger_valid`` / ``transition_valid``), so a CMGMP plan satisfies
exactly what a HiDex plan does; where a stored set fails at Level 2's finer resolution,
CMGMP's own keep-or-relocate rule is applied again (``contact_sequence``), and a path
that still fails is set aside (its nodes stay explored) while the RRT grows on. Statistics come from the planner's
``statistics_of`` so both Table I columns are computed by one code base; "nodes in tree"
counts RRT nodes, the only tree CMGMP has.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from typing import ClassVar

import numpy as np

from hidex.scenario.model import Scenario
from hidex.search import rewards
from hidex.search.fingers import FingerSet
from hidex.search.level1 import refine
from hidex.search.level2 import L2Node, Level2, level1_features
from hidex.search.level3 import check_steps, history_of, make_plan
from hidex.search.planner import no_first_solution, result_in_units, statistics_of, termination
from hidex.search.problem import Problem
from hidex.search.result import PlanResult, PlanStatus, Progress
from hidex.search.rrt import RELOCATION_SAMPLES, RRT
from hidex.search.states import ObjectState, SearchSettings
from hidex.search.task import Task
from hidex.search.termination import Termination


@dataclass
class _SearchView:
    """What ``planner.statistics_of`` reads of a Level-1 search, filled from the RRT."""

    task: Task
    rrt: RRT
    node_count: int


@dataclass
class _Leaf:
    value: float


def with_manipulator_config(scenario: Scenario) -> Scenario:
    """``scenario`` with its RRT storing robot contacts in the tree."""
    rrt = replace(scenario.planner.rrt, search_with_manipulator_config=True)
    return replace(scenario, planner=replace(scenario.planner, rrt=rrt))


def edge_of_states(refined: list[ObjectState], original: list[ObjectState]) -> list[int]:
    """For each refined state, the index of the original state whose incoming motion it lies on.

    ``refine`` keeps every original state and inserts cuts before it, in order.
    """
    out, j = [], 0
    for s in refined:
        out.append(j)
        if j < len(original) and np.array_equal(s.pose, original[j].pose):
            j += 1
    return [min(e, len(original) - 1) for e in out]


def contact_sequence(l2: Level2, configs: list[FingerSet], edges: list[int]) -> list[L2Node] | None:
    """The Level-2 path of the fingers that hold the object at each timestep, or None.

    ``configs[i]`` carried the object into original state i (``configs[0]`` is unused);
    timestep t moves toward refined state t + 1, so it wants the set of that state's edge.
    The RRT checked its sets at its own resolution; Level 2 checks every timestep, so
    CMGMP's own rule is applied again here: take the stored set if it holds (a change of
    set is a relocation, which must be feasible), else keep the current set if it still
    holds, else relocate to the first set of the RRT's relocation sampler that holds.
    The fingers start where the scenario puts them (``Level2.root``).
    """
    task = l2.task
    path = [l2.root]
    per_step: list[FingerSet] = []
    for t in range(l2.T):
        current = path[-1].fingers
        free = l2.free_positions(history_of(per_step, task.n_fingers))
        stored = configs[max(edges[min(t + 1, l2.T - 1)], 1)]
        chosen = next((f for f in (stored, current) if _holds(l2, current, f, t, free)), None)
        if chosen is None:
            draws = dict.fromkeys(task.candidate_sets(l2.traj[t].pose, RELOCATION_SAMPLES))
            chosen = next((f for f in draws if _holds(l2, current, f, t, free)), None)
        if chosen is None:
            return None
        if chosen != current:
            path.append(L2Node(t=t, fingers=chosen, parent=path[-1]))
        per_step.append(chosen)
    return path


def _holds(l2: Level2, current: FingerSet, fingers: FingerSet, t: int, free) -> bool:
    return l2.finger_valid(fingers, t) and l2.transition_valid(current, fingers, t, free)


class CmgmpSearch:
    def __init__(self, task: Task, settings: SearchSettings, progress: Callable[[Progress], None] | None = None):
        self.task = task
        self.s = settings
        self.progress = progress
        self.rrt = RRT(task, task.scenario.start, settings)
        node0 = self.rrt.nodes[0]
        self.start = ObjectState(node0.pose, node0.contacts, self.rrt.modes(node0), -1, node0.pose[None, :])
        self.rejected_paths = 0

    def search(self) -> tuple[list[ObjectState], Level2, list[L2Node]] | None:
        """Grow the RRT until a path with a valid contact sequence reaches the goal, or the rollout
        budget (one rollout per RRT path attempt) or the time cap runs out."""
        clock = self.task.clock
        modes = self.start.modes
        attempt = 0
        while not clock.out_of_time() and clock.may_start_rollout():
            clock.start_rollout()
            mode = modes[attempt % len(modes)]
            attempt += 1
            states = self.rrt.search_new_path(0, mode)
            found = self._checked(states, mode) if states else None
            if states and found is None:
                self.rejected_paths += 1
            if self.progress is not None:
                self.progress(Progress(clock.rollouts, found is not None, 0.0, clock.elapsed(), len(self.rrt.nodes)))
            if found is not None:
                return found
        return None

    def _checked(self, states, mode) -> tuple[list[ObjectState], Level2, list[L2Node]] | None:
        task, opts = self.task, self.task.scenario.planner
        first = replace(self.start, mode_index=self.start.modes.index(tuple(mode)))
        traj = [first] + [s for _, s in states]
        configs = [None] + [self.rrt.nodes[i].config for i, _ in states]
        if any(c is None for c in configs[1:]):
            return None
        refined = refine(task, traj, opts, self.s)
        tips = task.scenario.goal.fingertips
        l2 = Level2(task, refined, self.s, None if tips is None else list(tips))
        path = contact_sequence(l2, configs, edge_of_states(refined, traj))
        if path is None or not all(c.ok for c in check_steps(l2, path)):  # the planner's own final check
            return None
        return traj, l2, path

    def reward(self, traj: list[ObjectState], l2: Level2, path: list[L2Node]) -> float:
        """The Level-1 reward HiDex would give this path (for the "reward" column; CMGMP ignores it)."""
        ratio = l2.total_finger_change(path) / max(l2.T - 1, 1)
        name = self.task.scenario.planner.level_1_reward
        return rewards.LEVEL1_REWARDS[name](level1_features(self.task, traj, ratio))


def plan_cmgmp(
    scenario: Scenario,
    seed: int = 0,
    time_limit: float | None = None,
    settings: SearchSettings | None = None,
) -> PlanResult:
    """Plan ``scenario`` the CMGMP way; the same ``PlanResult`` and statistics as ``plan_scenario``.

    The search tries at most ``planner.mcts.max_rollouts`` RRT paths; ``time_limit`` (s, default
    the planner's safety cap) caps it in wall time; there is no improvement phase.
    """
    problem = Problem.of(scenario, settings)
    return Cmgmp().solve(problem, termination(problem, time_limit, None), seed)


@dataclass(frozen=True)
class Cmgmp:
    """The CMGMP-style baseline (this module's docstring) behind the planners' one protocol."""

    progress: Callable[[Progress], None] | None = None  # shown a snapshot after every RRT path attempt
    name: ClassVar[str] = "cmgmp"

    def solve(self, problem: Problem, stop: Termination, seed: int = 0) -> PlanResult:
        """Plan ``problem`` with ``seed`` until ``stop`` (the first valid path wins); the plan in the
        problem's own units."""
        problem = replace(problem, scenario=with_manipulator_config(problem.scenario))
        clock = stop.clock()
        task = problem.task(np.random.default_rng(seed), clock)
        search = CmgmpSearch(task, problem.settings, self.progress)
        found = search.search()
        if found is not None:
            clock.solution_found()
        traj, l2, path = found if found is not None else (None, None, None)
        value = search.reward(traj, l2, path) if found is not None else 0.0
        view = _SearchView(task, search.rrt, len(search.rrt.nodes))
        stats = statistics_of(view, _Leaf(value), None if found is None else (l2, path), clock, seed)
        stats = stats.replace(rejected_paths=search.rejected_paths)
        if found is None:
            status, failure = no_first_solution(task, clock)
            return PlanResult(status, None, stats, failure)
        planner = {"algorithm": "cmgmp", "seed": seed, "time_limit_s": clock.limit,
                   "settings": asdict(problem.settings)}
        plan = make_plan(task, l2, path, seed, planner, stats.recorded())
        return result_in_units(PlanResult(PlanStatus.SOLVED, plan, stats), problem.units)
