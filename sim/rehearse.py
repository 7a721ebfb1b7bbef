"""Plans rehearsed in physics before they run: replan with another seed until one holds up.

Whether an open-loop plan reaches its goal is decided mostly by the plan, not by the world it
meets: 26 of 40 occluded_grasp plans reach it in all four or in none of four perturbed worlds
(docs/simulation.md). So a plan that fails in simulation is better replaced than executed.
A plan passes when it reaches the goal in the nominal world and in every one of ``worlds``
perturbed ones (``hidex.sim.perturb``); the attempts plan with the user's seed first, then
with seeds derived from it, so a seed always gives the same attempts and the same choice.
The first perturbed worlds are the spread's hardest corners for a grasp: slippery fingertips and
a heavier object, with the environment slippery, then grippy (the held-out trials that failed
after a rehearsal of random worlds had the fingertips' friction 4–10 % below nominal on
average). Further worlds come from a stream of their own, never the trials' worlds: trials run
after a rehearsal are held out from it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from hidex.errors import HidexError
from hidex.sim.forked import map_in_batches
from hidex.sim.perturb import DEFAULT_SPREAD, Draw, Perturbation, draws, run_trials

if TYPE_CHECKING:  # annotations only: the execution stack loads when worlds are run
    from hidex.hardware.config import Grip, RobotConfig
    from hidex.plan import Plan
    from hidex.robots.base import RobotModel
    from hidex.scenario.model import Scenario
    from hidex.sim.simulation import SimSettings

DEFAULT_ATTEMPTS = 4
REHEARSAL_STREAM = 1  # ``draws`` stream of the rehearsal worlds (the trials use stream 0)

PlanFor = Callable[[int], "Plan | str"]  # planner seed → a plan, or why there is none
Runner = Callable[["Plan"], Callable[[Draw], dict]]  # plan → (world → trial row); may raise HidexError


@dataclass(frozen=True)
class Rehearsal:
    """How plans are rehearsed: ``worlds`` perturbed worlds besides the nominal one, ``attempts`` plans at most."""

    worlds: int
    attempts: int = DEFAULT_ATTEMPTS
    spread: Perturbation = DEFAULT_SPREAD
    seed: int = 0  # the seed of the worlds drawn beyond the hard corners

    def __post_init__(self) -> None:
        if self.worlds < 0:
            raise HidexError(f"rehearsal worlds: expected a count ≥ 0, got {self.worlds}")
        if self.attempts < 1:
            raise HidexError(f"rehearsal attempts: expected at least 1, got {self.attempts}")


def attempt_seed(seed: int, attempt: int) -> int:
    """The planner seed of attempt ``attempt``: the user's own first, then independent ones derived from it."""
    if attempt == 0:
        return seed
    return int(np.random.SeedSequence([seed & 0xFFFFFFFF, attempt]).generate_state(1)[0])


def hard_corners(spread: Perturbation) -> list[Draw]:
    """The corners a grasp fears most: slippery fingertips, a heavy object, the environment slippery, then grippy."""
    f, m = spread.friction, spread.mass
    return [Draw(1, 1.0 - f, 1.0 - f, 1.0 + m), Draw(2, 1.0 + f, 1.0 - f, 1.0 + m)]


def rehearsal_worlds(rehearsal: Rehearsal) -> list[Draw]:
    """The nominal world (trial 0, all factors 1), the hard corners, then drawn worlds (trials up to ``worlds``)."""
    corners = hard_corners(rehearsal.spread)[:rehearsal.worlds]
    extra = rehearsal.worlds - len(corners)
    drawn = draws(rehearsal.spread, extra, rehearsal.seed, stream=REHEARSAL_STREAM) if extra else []
    return [Draw(0, 1.0, 1.0, 1.0)] + corners + [dataclasses.replace(d, trial=d.trial + 1 + len(corners))
                                                 for d in drawn]


@dataclass
class Attempt:
    """One planned (or unplanned) candidate and how it fared, world by world, until its first miss."""

    seed: int
    plan: Plan | None = None
    failure: str | None = None  # no plan, or the execution stack refused it
    runs: list[dict] = field(default_factory=list)

    @property
    def reached(self) -> int:
        return sum(r["reached_goal"] for r in self.runs)

    def to_json(self) -> dict:
        out = {"seed": self.seed, "reached": self.reached, "runs": len(self.runs),
               "causes": [r["cause"] for r in self.runs]}
        if self.failure is not None:
            out["failure"] = self.failure
        return out


@dataclass
class Rehearsed:
    """The attempts made, and the plan chosen: the first that passed, else the one that reached the goal most often."""

    rehearsal: Rehearsal
    attempts: list[Attempt]
    chosen: int | None  # index into ``attempts``; None when no attempt produced a plan
    passed: bool

    @property
    def plan(self) -> Plan | None:
        return None if self.chosen is None else self.attempts[self.chosen].plan

    def to_json(self) -> dict:
        v = self.rehearsal
        return {"worlds": v.worlds + 1, "spread": dataclasses.asdict(v.spread), "seed": v.seed,
                "passed": self.passed, "chosen": self.chosen, "attempts": [a.to_json() for a in self.attempts]}

    def describe(self) -> str:
        """One line for a person: what passed, or why nothing did."""
        n = self.rehearsal.worlds + 1
        worlds = "the nominal simulated world" if n == 1 else f"all {n} simulated worlds"
        if self.passed:
            a = self.attempts[self.chosen]
            return f"plan of seed {a.seed} (attempt {self.chosen + 1}) reached the goal in {worlds}"
        tried = ", ".join(f"seed {a.seed}: " + (a.failure or f"{a.reached}/{len(a.runs)} ({a.runs[-1]['cause']})")
                          for a in self.attempts)
        count = "1 attempt" if len(self.attempts) == 1 else f"{len(self.attempts)} attempts"
        return f"no plan reached the goal in {worlds} in {count} ({tried})"


def rehearse(plan_for: PlanFor, runner: Runner, seed: int, rehearsal: Rehearsal, workers: int = 1) -> Rehearsed:
    """Plan and simulate attempt after attempt until one reaches the goal in every rehearsal world.

    A candidate stops at its first miss (the nominal world first), so a failing plan costs one
    batch of runs. ``workers``: worlds simulated at once, each in a forked process
    (``hidex.sim.forked``); the runs recorded, and the choice, are the same for any count.
    """
    worlds = rehearsal_worlds(rehearsal)
    attempts: list[Attempt] = []
    for k in range(rehearsal.attempts):
        attempt = Attempt(attempt_seed(seed, k))
        attempts.append(attempt)
        planned = plan_for(attempt.seed)
        if isinstance(planned, str):
            attempt.failure = f"no plan: {planned}"
            continue
        attempt.plan = planned
        try:
            trial = runner(planned)
        except HidexError as exc:
            attempt.failure = f"not executable: {exc}"
            continue
        attempt.runs = map_in_batches(trial, worlds, workers, stop=lambda row: not row["reached_goal"])
        if attempt.reached == len(worlds):
            return Rehearsed(rehearsal, attempts, k, True)
    usable = [k for k, a in enumerate(attempts) if a.plan is not None and a.failure is None]
    best = max(usable, key=lambda k: attempts[k].reached, default=None)
    return Rehearsed(rehearsal, attempts, best, False)


def planner(scenario: Scenario, time_limit: float | None) -> PlanFor:
    """Plans straight from the planner: seed → its plan, or the planner's reason for having none."""
    from hidex.search import plan_scenario  # the planner loads only when a plan is asked for

    def plan_for(seed: int) -> Plan | str:
        result = plan_scenario(scenario, seed=seed, time_limit=time_limit)
        return result.plan if result.plan is not None else (result.failure or "the planner found none")

    return plan_for


def simulated(scenario: Scenario, config: RobotConfig, robot: RobotModel, grip: Grip | None, *,
              true_robot: RobotModel | None = None, settings: SimSettings | None = None) -> Runner:
    """``rehearse``'s runner for the whole execution stack in pybullet, as ``hidex-run --sim`` runs it:
    the plan prepared once (``prepare_plan``, which may refuse it), then one run per world."""
    from hidex.hardware.prepare import prepare_plan
    from hidex.scene.scene import Scene

    scene = Scene.from_scenario(scenario)

    def runner(plan: Plan) -> Callable[[Draw], dict]:
        prepared = prepare_plan(plan, scenario, robot, config, scene, grip)
        return lambda world: run_trials(prepared, plan, scenario, config, robot, [world],
                                        true_robot=true_robot, settings=settings)[0]

    return runner
