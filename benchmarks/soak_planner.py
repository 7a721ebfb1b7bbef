"""Soak the planner: many runs over the shipped scenarios, and many plans in one process.

    python benchmarks/soak_planner.py runs [--runs 1000] [--time-limit 2] [--jobs 2] [--seed 0] [--json OUT]
    python benchmarks/soak_planner.py memory [--plans 200] [--time-limit 5] [--json OUT]

``runs``: each run plans one shipped scenario, drawn with a random seed, under a short wall-time
cap, in a worker process, so a crash of any kind (an exception that is not a HidexError, a
worker that dies) is counted with its scenario and seed instead of ending the soak. Reports the
counts of solved, unsolved and crashed runs per scenario.

``memory``: plans the robot scenarios one after another in this process through the Python API
and samples the resident set size after each plan; a planner that keeps something per run
(a cache that is never cleared, a tree that outlives its search) shows as a rising line.
Reports the RSS after the first plan, the last, and the least-squares slope over the second half.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
import traceback
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

import numpy as np

ROBOT_TASKS = ("occluded_grasp", "cube_reorient", "flip_pinch", "peg_in_hole_side", "peg_in_hole_upward",
               "passage_2", "passage_6", "planar_reorient_5", "planar_reorient_6")


def plan_once(name: str, seed: int, time_limit: float) -> dict:
    """One run; never raises for the planner's own outcomes, reports anything else as a crash."""
    from hidex.errors import HidexError
    from hidex.scenario import load
    from hidex.search import plan_scenario
    from hidex.search.verify import verify_plan

    started = time.perf_counter()
    try:
        scenario = load(name)
        result = plan_scenario(scenario, seed=seed, time_limit=time_limit)
        problems = verify_plan(result.plan, scenario) if result.plan is not None else []
        outcome = "solved" if result.solved else "unsolved"
        if problems:
            outcome, detail = "invalid plan", problems[0]
        else:
            detail = result.failure
    except HidexError as error:
        outcome, detail = "refused", str(error)
    except Exception:  # noqa: BLE001 — a soak counts every other exception as a crash
        outcome, detail = "crashed", traceback.format_exc(limit=4)
    return {"scenario": name, "seed": seed, "outcome": outcome, "detail": detail,
            "seconds": time.perf_counter() - started}


def soak_runs(runs: int, time_limit: float, jobs: int, seed: int) -> list[dict]:
    from hidex.scenario.shipped import shipped_names

    names = shipped_names()
    rng = np.random.default_rng(seed)
    work = [(names[int(rng.integers(len(names)))], int(rng.integers(0, 2**31)), time_limit) for _ in range(runs)]
    rows: list[dict] = []
    pending = list(work)
    while pending:  # a worker that dies breaks the pool: count the run it was on, go on with a new pool
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            futures = [pool.submit(plan_once, *w) for w in pending]
            for i, future in enumerate(futures):
                try:
                    rows.append(future.result())
                except BrokenProcessPool:
                    name, run_seed, _ = pending[i]
                    rows.append({"scenario": name, "seed": run_seed, "outcome": "crashed",
                                 "detail": "the worker process died", "seconds": None})
                    pending = pending[i + 1:]
                    break
                if len(rows) % 50 == 0:
                    print(f"{len(rows)}/{runs} runs", file=sys.stderr, flush=True)
            else:
                pending = []
    return rows


def _rss_mib() -> float:
    with open(f"/proc/{os.getpid()}/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def soak_memory(plans: int, time_limit: float) -> dict:
    import hidex

    scenarios = {name: hidex.load(name) for name in ROBOT_TASKS}
    rss, solved = [], 0
    for i in range(plans):
        name = ROBOT_TASKS[i % len(ROBOT_TASKS)]
        result = hidex.solve(scenarios[name], seed=i // len(ROBOT_TASKS), time_limit=time_limit)
        solved += result.solved
        del result
        rss.append(_rss_mib())
        if (i + 1) % 20 == 0:
            print(f"{i + 1}/{plans} plans, RSS {rss[-1]:.0f} MiB", file=sys.stderr, flush=True)
    half = np.arange(len(rss) // 2, len(rss))
    slope = float(np.polyfit(half, np.asarray(rss)[half], 1)[0]) if len(half) > 1 else 0.0
    return {"plans": plans, "solved": solved, "rss_first_mib": rss[0], "rss_last_mib": rss[-1],
            "rss_max_mib": max(rss), "slope_mib_per_plan_second_half": slope, "rss_mib": rss}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("runs")
    r.add_argument("--runs", type=int, default=1000)
    r.add_argument("--time-limit", type=float, default=2.0)
    r.add_argument("--jobs", type=int, default=2)
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--json", type=str)
    m = sub.add_parser("memory")
    m.add_argument("--plans", type=int, default=200)
    m.add_argument("--time-limit", type=float, default=5.0)
    m.add_argument("--json", type=str)
    args = p.parse_args(argv)
    if args.command == "runs":
        rows = soak_runs(args.runs, args.time_limit, args.jobs, args.seed)
        counts = Counter(r["outcome"] for r in rows)
        print(json.dumps({"runs": len(rows), **counts}))
        for name in sorted({r["scenario"] for r in rows}):
            mine = Counter(r["outcome"] for r in rows if r["scenario"] == name)
            print(f"{name}: " + ", ".join(f"{k} {v}" for k, v in sorted(mine.items())))
        for row in rows:
            if row["outcome"] in ("crashed", "invalid plan"):
                print(f"{row['outcome']}: {row['scenario']} seed {row['seed']}: {row['detail']}")
        out = rows
    else:
        out = soak_memory(args.plans, args.time_limit)
        print(json.dumps({k: v for k, v in out.items() if k != "rss_mib"}))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f)
    return 0


if __name__ == "__main__":
    sys.exit(main())
