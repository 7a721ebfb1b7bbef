"""Record the planner plans the tests read from tests/data/plans/ (real plans, small and fast to check).

    python tests/data/record_plans.py [NAME ...]      # default: every plan in PLANS

Each is ``plan_scenario(load(name), seed=seed)`` (budgeted in rollouts, so any machine load), written as NAME-SEED.json after
``verify_plan`` passed it. A plan names its scenario's content hash: when a shipped scenario
changes, the tests re-plan it for the session (tests/recorded_plans.py) and warn until it is
recorded again here.
"""

from __future__ import annotations

import sys
from pathlib import Path

FOLDER = Path(__file__).resolve().parent / "plans"
# scenario -> seed: two DDHand tasks (quasistatic, relocations with holding forces; occluded_grasp's
# plate leaves the table), a delta-array one, a free-sphere one in unitless lengths, a quasidynamic one
PLANS = {"occluded_grasp": 4, "peg_in_hole_side": 3, "passage_6": 0, "pick_card": 0, "block_flip": 0}


def record(name: str, seed: int, folder: Path = FOLDER):
    """Plan ``name`` with ``seed``; the verified plan, written to ``folder``, or None if none was found."""
    from hidex.scenario import load
    from hidex.search import plan_scenario
    from hidex.search.verify import verify_plan

    scenario = load(name)
    result = plan_scenario(scenario, seed=seed)
    if not result.solved:
        return None
    problems = verify_plan(result.plan, scenario)
    if problems:  # a planner bug: never recorded
        raise RuntimeError(f"{name} seed {seed}: the planner's plan fails the verifier:\n  " + "\n  ".join(problems))
    folder.mkdir(parents=True, exist_ok=True)
    result.plan.write(folder / f"{name}-{seed}.json")
    return result.plan


def main(names: list[str]) -> int:
    for name in names or list(PLANS):
        plan = record(name, PLANS[name])
        print(f"{name}-{PLANS[name]}.json: " + ("no plan within the time limit" if plan is None else
                                                 f"{len(plan.steps)} steps"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
