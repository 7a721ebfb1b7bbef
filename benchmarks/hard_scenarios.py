"""Measure the hard extrinsic-dexterity scenarios: solved seeds, CPU seconds to the first solution.

Run: ``python benchmarks/hard_scenarios.py [NAME_OR_FILE ...] [--seeds 0-9] [--cpu-limit 30]
[--set KEY=JSON ...] [--json FILE]``.

Each seed plans once, in this process, one after another, with the scenario's own planner
options and ``planner.mcts.improve_rollouts: 0`` (the search stops at its first solution, so the
CPU time measured is the time to the first solution, its final Level-2 search and the plan's
check included). A run counts as solved when it returns a plan within ``--cpu-limit`` seconds of
process CPU time and that plan passes ``verify_plan``. CPU time, not wall time, because the
machine these figures were taken on is shared; the wall limit is generous (``--wall-limit``) so
load does not cut runs, and the search's own budget is in rollouts, so the outcome per seed does
not depend on load.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

from hidex.scenario import load
from hidex.search import plan_scenario
from hidex.search.verify import verify_plan

DEFAULT_NAMES = ("step_up", "over_bump", "pivot_against_block", "lay_down", "corner_regrasp", "shelf_regrasp")


def parse_seeds(text: str) -> list[int]:
    """``0-9`` or ``0,3,5`` → the seeds."""
    if "-" in text:
        lo, hi = text.split("-")
        return list(range(int(lo), int(hi) + 1))
    return [int(s) for s in text.split(",")]


def run_one(scenario, seed: int, cpu_limit: float, wall_limit: float) -> dict:
    """One planning run; its outcome, CPU and wall seconds."""
    c0, t0 = time.process_time(), time.perf_counter()
    result = plan_scenario(scenario, seed=seed, time_limit=wall_limit,
                           stop=lambda: time.process_time() - c0 > cpu_limit)
    cpu, wall = time.process_time() - c0, time.perf_counter() - t0
    problems = verify_plan(result.plan, scenario) if result.plan is not None else None
    ok = bool(result.solved and problems == [] and cpu <= cpu_limit)
    st = result.statistics
    return {"seed": seed, "solved": ok, "cpu_s": round(cpu, 2), "wall_s": round(wall, 2),
            "rollouts": st.get("rollouts"), "steps": st.get("solution_length"),
            "verify_problems": None if problems is None else len(problems),
            "failure": None if ok else (result.failure or "over the CPU limit")}


def measure(name: str, seeds: list[int], cpu_limit: float, wall_limit: float, overrides: dict) -> dict:
    """Every seed of one scenario; a summary line is printed as it goes."""
    scenario = load(name, overrides={"planner.mcts.improve_rollouts": 0, **overrides})
    runs = []
    for seed in seeds:
        runs.append(run_one(scenario, seed, cpu_limit, wall_limit))
        print(json.dumps(runs[-1]), flush=True)
    solved = [r["cpu_s"] for r in runs if r["solved"]]
    summary = {"scenario": scenario.name, "solved": len(solved), "runs": len(runs),
               "median_cpu_s": round(statistics.median(solved), 2) if solved else None,
               "max_cpu_s": max(solved) if solved else None,
               "verified": all(r["verify_problems"] in (None, 0) for r in runs),
               "load_1min": round(os.getloadavg()[0], 2), "runs_detail": runs}
    print("SUMMARY", json.dumps({k: v for k, v in summary.items() if k != "runs_detail"}), flush=True)
    return summary


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", default=list(DEFAULT_NAMES))
    ap.add_argument("--seeds", default="0-9")
    ap.add_argument("--cpu-limit", type=float, default=30.0)
    ap.add_argument("--wall-limit", type=float, default=120.0)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=JSON", help="a scenario override")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    overrides = {k: json.loads(v) for k, v in (s.split("=", 1) for s in args.set)}
    out = [measure(n, parse_seeds(args.seeds), args.cpu_limit, args.wall_limit, overrides) for n in args.names]
    if args.json:
        args.json.write_text(json.dumps(out, indent=1))
    print(markdown(out))
    return 0


def markdown(summaries: list[dict]) -> str:
    """The docs/tasks.md table: solved, median [max] CPU seconds to the first solution, returned plans that verify."""
    lines = ["| scenario | solved/10 | CPU s to first solution, median [max] | verified |", "| --- | --- | --- | --- |"]
    for s in summaries:
        cpu = f"{s['median_cpu_s']:.1f} [{s['max_cpu_s']:.1f}]" if s["solved"] else "–"
        plans = [r for r in s["runs_detail"] if r["verify_problems"] is not None]  # runs that returned a plan
        verified = f"{sum(r['verify_problems'] == 0 for r in plans)}/{len(plans)} plans"
        lines.append(f"| `{s['scenario']}` | {s['solved']}/{s['runs']} | {cpu} | {verified} |")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
