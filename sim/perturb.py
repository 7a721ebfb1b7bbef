"""A simulated world a little off the planner's model, to ask how robust one plan is.

A real rig's friction and the object's mass are never the scenario's numbers. Re-running the
same plan in worlds drawn around them tells a plan that works from one that works only at the
nominal values: in the nominal world a run is deterministic, so a single run cannot say that.
Only the physics is drawn; the host, the plan and the judging keep the scenario as it is.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy.stats import binomtest

from hidex.errors import HidexError
from hidex.scenario.model import Scenario
from hidex.sim.forked import map_in_batches

if TYPE_CHECKING:  # annotations only: the execution stack loads when worlds are run
    from hidex.hardware.config import RobotConfig
    from hidex.hardware.prepare import PreparedRun
    from hidex.plan import Plan
    from hidex.robots.base import RobotModel
    from hidex.sim.simulation import SimSettings


@dataclass(frozen=True)
class Perturbation:
    """Relative spreads, each drawn uniformly in [1 − x, 1 + x] per trial (0: nominal)."""

    friction: float = 0.0  # the environment's and the fingertips' friction, each drawn on its own
    mass: float = 0.0  # the object's weight (mass; the centre of mass stays)

    def __post_init__(self) -> None:
        for name in ("friction", "mass"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and 0.0 <= value < 1.0):
                raise HidexError(f"perturbation {name}: expected a fraction in [0, 1), got {value!r}")


DEFAULT_SPREAD = Perturbation(friction=0.2, mass=0.1)  # the command lines' --perturb-* defaults


def add_arguments(parser: argparse.ArgumentParser | argparse._ArgumentGroup) -> None:
    """``--trials``, ``--perturb-friction`` and ``--perturb-mass`` on an argparse parser or group."""
    parser.add_argument("--trials", type=int, default=0, metavar="N",
                        help="also run the plan in N worlds with friction and mass drawn (default 0)")
    parser.add_argument("--perturb-friction", type=float, default=DEFAULT_SPREAD.friction, metavar="F",
                        help="each friction coefficient times U(1-F, 1+F) in those worlds "
                             f"(default {DEFAULT_SPREAD.friction:g})")
    parser.add_argument("--perturb-mass", type=float, default=DEFAULT_SPREAD.mass, metavar="M",
                        help=f"the object's mass times U(1-M, 1+M) in those worlds (default {DEFAULT_SPREAD.mass:g})")


@dataclass(frozen=True)
class Draw:
    """The factors one trial's world was built with."""

    trial: int
    environment_friction: float
    robot_friction: float
    mass: float

    def to_json(self) -> dict:
        return dataclasses.asdict(self)


def draws(spread: Perturbation, trials: int, seed: int, stream: int = 0) -> list[Draw]:
    """``trials`` factor sets from ``seed`` (the same seed, the same worlds).

    ``stream`` > 0 draws an independent family from the same seed (``hidex.sim.rehearse``'s
    worlds, which the trials must not share)."""
    if trials < 1:
        raise HidexError(f"trials: expected at least 1, got {trials}")
    rng = np.random.default_rng(seed if stream == 0 else [seed, stream])
    out = []
    for k in range(trials):
        env, tip, mass = (float(u) for u in rng.uniform(-1.0, 1.0, 3))
        out.append(Draw(k, 1.0 + spread.friction * env, 1.0 + spread.friction * tip, 1.0 + spread.mass * mass))
    return out


def perturbed(scenario: Scenario, draw: Draw) -> Scenario:
    """``scenario`` with ``draw``'s friction and mass: the world to simulate, not to plan or judge with."""
    friction = dataclasses.replace(scenario.friction,
                                   environment=scenario.friction.environment * draw.environment_friction,
                                   robot=scenario.friction.robot * draw.robot_friction)
    obj = dataclasses.replace(scenario.object, weight=np.asarray(scenario.object.weight, dtype=float) * draw.mass)
    return dataclasses.replace(scenario, friction=friction, object=obj)


def run_trials(prepared: PreparedRun, plan: Plan, scenario: Scenario, config: RobotConfig, robot: RobotModel,
               worlds: list[Draw], *, true_robot: RobotModel | None = None,
               settings: SimSettings | None = None, workers: int = 1) -> list[dict]:
    """``prepared`` executed once in each of ``worlds`` (``draws``), each judged against the
    scenario's own goal: per trial its factors, whether it reached the goal, why not.
    ``robot``, ``true_robot`` and ``settings`` as in ``simulate``; ``workers`` worlds at once
    (``hidex.sim.forked``)."""
    from hidex.sim.outcome import judge  # pybullet loads only when worlds are run
    from hidex.sim.simulation import SimSettings, simulate

    settings = settings or SimSettings()

    def trial(draw: Draw) -> dict:
        run = simulate(prepared, perturbed(scenario, draw), config, robot, true_robot=true_robot, settings=settings)
        outcome = judge(run.report, run.recording, prepared, plan, scenario)
        return {**draw.to_json(), "reached_goal": outcome.reached_goal, "goal_metric": outcome.goal_metric,
                "cause": outcome.failure or "reached"}

    return map_in_batches(trial, worlds, workers)


def wilson(k: int, n: int) -> tuple[float, float]:
    """The 95 % Wilson interval of the fraction k/n (n ≥ 1)."""
    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    return float(ci.low), float(ci.high)


def summary(rows: list[dict], spread: Perturbation, seed: int) -> dict:
    """How many trials reached the goal, with the 95 % Wilson interval of that fraction."""
    reached = sum(r["reached_goal"] for r in rows)
    return {"spread": dataclasses.asdict(spread), "seed": seed, "runs": len(rows), "reached": reached,
            "interval": list(wilson(reached, len(rows))), "trials": rows}
