"""Which robustness measure predicts physics? Margins of saved plans against their simulated outcomes.

    python benchmarks/margins_vs_physics.py --plan-dir DIR --runs TABLE.json [TABLE.json ...] [--json OUT]

``TABLE.json`` is what ``python -m hidex.sim.success --plan-dir DIR --trials N --json TABLE.json``
writes: per plan (task, seed) whether the nominal run and each perturbed world reached the goal.
For every plan with a row, each measure of ``MEASURES`` is computed from the plan and its
scenario (``hidex.search.verify.plan_step_margins``: the weakest step), and its Pearson
correlation with the plan's success fraction (nominal and perturbed runs together) is printed,
over all plans and per task (a measure that is the same for every plan of a task has none there).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

MEASURES = ("friction", "wrench", "holding_friction", "holding_wrench", "goal_distance")


def plan_measures(path: Path) -> dict[str, float]:
    from hidex.geometry.pose import PoseMetric
    from hidex.plan import Plan
    from hidex.scenario import load
    from hidex.search.verify import plan_step_margins

    plan = Plan.read(path)
    scenario = load(plan.scenario_name)
    plan.scenario_hash = scenario.content_hash  # a scenario edited in its comments only
    margins = plan_step_margins(plan, scenario)
    holding = [m for m in margins if m.holding_friction is not None]
    o = scenario.planner
    metric = PoseMetric(o.characteristic_length, o.rrt.weight_translation, o.rrt.weight_rotation)
    return {
        "friction": min(m.friction for m in margins),
        "wrench": min(m.wrench for m in margins),
        "holding_friction": min((m.holding_friction for m in holding), default=1.0),
        "holding_wrench": min((m.holding_wrench for m in holding), default=2.0),
        # negated, so that larger is better like the margins: 0 at the goal, −1 on the tolerance's edge
        "goal_distance": -metric(plan.steps[-1].pose, scenario.goal.pose) / scenario.goal.tolerance,
    }


def success_fraction(row: dict) -> float:
    trials = row.get("robustness") or {"reached": 0, "runs": 0}
    return (int(row["reached_goal"]) + trials["reached"]) / (1 + trials["runs"])


def correlation(x: list[float], y: list[float]) -> float | None:
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if len(x) < 3 or x.std() == 0 or y.std() == 0:
        return None
    return float(np.corrcoef(x, y)[0, 1])


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--plan-dir", type=Path, required=True)
    p.add_argument("--runs", type=Path, nargs="+", required=True)
    p.add_argument("--json", type=Path)
    args = p.parse_args(argv)
    rows = [r for f in args.runs for r in json.loads(f.read_text())]
    table = []
    for r in rows:
        path = args.plan_dir / f"{r['task']}-{r['seed']}.json"
        if not path.exists() or r.get("cause") in ("no plan", "not executable"):
            continue
        table.append({"task": r["task"], "seed": r["seed"], "success": success_fraction(r), **plan_measures(path)})
    groups = {"all": table} | {t: [r for r in table if r["task"] == t] for t in dict.fromkeys(r["task"] for r in table)}
    print("| plans | " + " | ".join(MEASURES) + " |")
    print("| --- |" + " --- |" * len(MEASURES))
    for name, mine in groups.items():
        cells = []
        for m in MEASURES:
            c = correlation([r[m] for r in mine], [r["success"] for r in mine])
            cells.append("–" if c is None else f"{c:+.2f}")
        print(f"| {name} ({len(mine)}) | " + " | ".join(cells) + " |")
    if args.json:
        args.json.write_text(json.dumps(table, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
