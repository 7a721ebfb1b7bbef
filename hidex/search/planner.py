"""The planner's entry point: scenario in, plan and statistics out (docs/algorithm.md §1.3, §8.7, §11).

``HiDex.solve(problem, stop, seed)`` runs the search on a ``Problem`` under its ``Termination`` and
returns a ``PlanResult`` (``hidex.search.result``), the protocol every planner follows
(``hidex.search.planners``); ``plan_scenario`` builds the ``Problem`` and the stop rules for it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import ClassVar

import numpy as np

from hidex.plan import plan_in_units
from hidex.scenario.model import Scenario
from hidex.search.level1 import L1Node, Level1, refine
from hidex.search.level2 import L2Node, Level2, fingers_per_step, level1_features
from hidex.search.level3 import check_steps, make_plan
from hidex.search.problem import Problem
from hidex.search.result import PlanResult, PlanStatistics, PlanStatus, Progress
from hidex.search.states import Clock, SearchSettings
from hidex.search.task import Task
from hidex.search.termination import Termination
from hidex.search.verify import verify_plan


# a search whose solution the step or final check refuses looks for another this many times
RETRIES_AFTER_REFUSAL = 2
DEFAULT_TIME_LIMIT = 300.0  # seconds: the wall-time safety cap when the caller gives none (budgets count work)


def best_complete_path(l2: Level2) -> list[L2Node] | None:
    """The highest-scoring root→node path of the tree whose fingers carry the object to the end."""
    best, best_score = None, 0.0
    stack = [l2.root]
    while stack:
        n = stack.pop()
        stack.extend(n.children.values())
        if l2.reached_end(n) and (l2.goal_fingertips is None or l2.terminal(n)):
            score = l2.score(n.path())
            if score > best_score:
                best, best_score = n.path(), score
    return best


def _finalise(l1: Level1, leaf: L1Node) -> tuple[Level2, list[L2Node]] | None:
    """§8.7: continue the leaf's own Level-2 tree with the final budgets, keep its best complete path."""
    task, opts = l1.task, l1.opts
    if leaf.value <= 0 or not l1.terminal(leaf):
        return None
    l2 = leaf.level2
    if l2 is None:
        l2 = Level2(task, refine(task, l1.trajectory(leaf), opts, l1.s), l1.s, l1.goal_fingertips())
    l1.clock.stop_improving_limits()
    l2.search(opts.mcts.final_l2_first_iterations, opts.mcts.final_l2_iterations)
    path = best_complete_path(l2)
    return None if path is None else (l2, path)


def no_first_solution(task: Task, clock: Clock) -> tuple[PlanStatus, str]:
    """Why a search ended without any solution: stopped, or out of budget or time, naming the
    likely cause when no finger can touch the object at the start pose (a robot out of reach, a
    workspace beside the object)."""
    if clock.stopped:
        return PlanStatus.STOPPED, f"stopped after {clock.elapsed():.3g} s, before a first solution"
    if clock.budget_spent:
        status, failure = PlanStatus.BUDGET_SPENT, f"no solution within {clock.rollouts} rollouts (planner.mcts.max_rollouts)"
    else:
        status, failure = PlanStatus.TIME_LIMIT, f"no solution within {clock.limit:g} s"
    if not task.reach(np.asarray(task.scenario.start, dtype=float)).any():
        status = PlanStatus.START_UNREACHABLE
        failure += f"; no finger reaches any of the object's {task.n_points} surface points at the start pose"
    return status, failure


def statistics_of(l1: Level1, leaf: L1Node, final: tuple[Level2, list[L2Node]] | None, clock: Clock,
                  seed: int) -> PlanStatistics:
    task = l1.task
    stats = PlanStatistics(
        solved=final is not None,
        solution_found_time_s=clock.first_solution,
        planning_time_s=clock.elapsed(),
        nodes_in_tree=l1.node_count,
        rrt_nodes=len(l1.rrt.nodes),
        solution_length=None,
        travel_distance_ratio=None,
        finger_relocations=None,
        finger_change=None,
        env_contact_changes=None,
        grasp_centroid_distance=None,
        reward=float(leaf.value) if final is not None else 0.0,
        seed=seed,
        time_limit_hit=clock.elapsed() > clock.limit,
        rollouts=clock.rollouts,
        first_solution_rollout=clock.first_solution_rollout,
        friction_margin=None,
        holding_margin=None,
        holding_robustness=None,
    )
    if final is None:
        return stats
    l2, path = final
    per_step = fingers_per_step(path, len(l2.traj))
    feats = level1_features(task, l2.traj, 0.0)
    length = task.scenario.planner.grasp_measure_length
    grasp = l2.level2_features(path).grasp_centroid_distance
    return stats.replace(
        solution_length=len(l2.traj),
        travel_distance_ratio=feats.travel_distance_ratio,
        finger_relocations=len(path) - 1,
        finger_change=l2.total_finger_change(path),
        env_contact_changes=int(feats.env_contact_changes),
        grasp_centroid_distance=grasp * length if length > 0 else -1.0,
        level2_nodes=l2.nodes,
        friction_margin=min(l2.margins.friction(f, t, False) for t, f in enumerate(per_step)),
        holding_margin=min((l2.holding_margin(a, b, t) for t, (a, b) in enumerate(zip(per_step, per_step[1:]), 1)
                            if a != b), default=1.0),
        holding_robustness=l2.path_margin(path),
    )


def plan_scenario(
    scenario: Scenario,
    seed: int = 0,
    time_limit: float | None = None,
    settings: SearchSettings | None = None,
    progress: Callable[[Progress], None] | None = None,
    stop: Callable[[], bool] | Termination | None = None,
) -> PlanResult:
    """Plan ``scenario`` with ``seed``, in the planner's working unit; the plan is in the scenario's.

    The search ends by ``termination``: the scenario's rollout budget, ``time_limit`` (s, default
    ``DEFAULT_TIME_LIMIT``, a safety cap) and ``stop`` (a callable asked as the search goes, or a
    ``Termination`` of its own); a stop ends it early with the best plan found so far (anytime:
    ``hidex-plan``'s first Ctrl-C). Once a solution exists the search improves it for the
    scenario's ``planner.mcts.improve_rollouts`` Level-1 rollouts (with ``reference_improve_by_time``:
    until its ``max_time`` seconds, as the reference does). ``progress`` gets a ``Progress``
    snapshot after every rollout.
    """
    problem = Problem.of(scenario, settings)
    return HiDex(progress).solve(problem, termination(problem, time_limit, stop), seed)


@dataclass(frozen=True)
class HiDex:
    """The three-level search (docs/algorithm.md), anytime: a stop keeps the best plan so far."""

    progress: Callable[[Progress], None] | None = None  # shown a snapshot after every Level-1 rollout
    name: ClassVar[str] = "hidex"

    def solve(self, problem: Problem, stop: Termination, seed: int = 0) -> PlanResult:
        """Plan ``problem`` with ``seed`` until ``stop``; the plan in the problem's own units."""
        return result_in_units(_plan(problem, seed, stop, self.progress), problem.units)


def termination(problem: Problem, time_limit: float | None, stop: Callable[[], bool] | Termination | None) -> Termination:
    """The stop rules of a search: the wall-time cap, the scenario's rollout budget and the caller's."""
    rules = (Termination.wall_time(DEFAULT_TIME_LIMIT if time_limit is None else time_limit)
             | Termination.rollouts(problem.scenario.planner.mcts.max_rollouts))
    if stop is None:
        return rules
    return rules | (stop if isinstance(stop, Termination) else Termination.user(stop))


def result_in_units(result: PlanResult, units: str) -> PlanResult:
    """A result planned in the working unit, its plan and length statistics in ``units``."""
    plan = None if result.plan is None else plan_in_units(result.plan, units)
    if plan is result.plan:
        return result
    stats = result.statistics.replace(grasp_centroid_distance=plan.statistics.get("grasp_centroid_distance"))
    return PlanResult(result.status, plan, stats, result.failure)


def _plan(problem: Problem, seed: int, rules: Termination, progress: Callable[[Progress], None] | None) -> PlanResult:
    settings = problem.settings
    rng = np.random.default_rng(seed)
    mcts = problem.scenario.planner.mcts
    clock = rules.clock()
    if settings.reference_improve_by_time:
        clock.improve_until = mcts.max_time
    else:
        clock.improve_rollouts = mcts.improve_rollouts
    task = problem.task(rng, clock)
    l1 = Level1(task, settings, clock, progress)
    refusals: list[PlanResult] = []
    while True:
        result, leaf = _solution(problem, l1, seed)
        if result.status not in (PlanStatus.STEP_CHECK_FAILED, PlanStatus.FINAL_CHECK_FAILED):
            break
        refusals.append(result)
        if len(refusals) > RETRIES_AFTER_REFUSAL or clock.stopped or clock.elapsed() > clock.limit:
            break
        # Another solution of the same tree, with the improvement budget once more: the search's
        # checks accepted a plan the step or final check refuses, which is rare and seed-specific.
        l1.reject(leaf)
        clock.improve_again(mcts.improve_rollouts, mcts.max_time if settings.reference_improve_by_time else math.inf)
    if refusals and result.status is not PlanStatus.SOLVED:  # why the first one was refused
        first = refusals[0]
        more = f" (and {len(refusals) - 1} other solutions of this search)" if len(refusals) > 1 else ""
        return PlanResult(first.status, None, result.statistics.replace(solved=False), first.failure + more)
    return result


def _solution(problem: Problem, l1: Level1, seed: int) -> tuple[PlanResult, L1Node]:
    """Level 1's best solution, finalised, made into a plan and checked from scratch."""
    task, clock, settings = l1.task, l1.clock, problem.settings
    leaf = l1.search()
    final = _finalise(l1, leaf)
    status, failure = PlanStatus.SOLVED, ""
    if final is not None:
        l2, path = final
        bad = [c for c in check_steps(l2, path) if not c.ok]
        if bad:
            final, status, failure = None, PlanStatus.STEP_CHECK_FAILED, bad[0].reason
    elif clock.first_solution is None:
        status, failure = no_first_solution(task, clock)
    else:
        status, failure = PlanStatus.NO_CONTACT_SEQUENCE, "the final Level-2 search found no complete contact sequence"
    stats = statistics_of(l1, leaf, final, clock, seed)
    if final is None:
        return PlanResult(status, None, stats, failure), leaf
    l2, path = final
    planner = {"seed": seed, "time_limit_s": clock.limit, "settings": asdict(settings)}
    # Wall-clock figures stay out of the file, so one seed gives the same plan byte for byte.
    plan = make_plan(task, l2, path, seed, planner, stats.recorded())
    # The plan as a file, checked from scratch like hidex-plan --verify and hidex-run's pre-flight:
    # a plan the planner returns is one they accept (a kept contact drifting past the projection
    # tolerance over a step's dense path, flip_pinch under quasistatic mechanics, was not).
    problems = verify_plan(plan, problem.scenario, settings)
    if problems:
        return PlanResult(PlanStatus.FINAL_CHECK_FAILED, None, stats.replace(solved=False),
                          f"the final check refused the plan: {problems[0]}"), leaf
    return PlanResult(PlanStatus.SOLVED, plan, stats), leaf
