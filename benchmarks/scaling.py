"""How the time to a first solution grows with the candidate contact points and the environment parts.

Run: ``python benchmarks/scaling.py [--seeds 10] [--reference-seeds 5] [--no-reference] [--json FILE]``; the
reference runs when ``HIDEX_REFERENCE_DATA`` and ``HIDEX_REFERENCE_RUNNER`` name its folders and run script.

The task is block_flip (one fingertip tips a unit cube 90° over its edge, quasidynamic), which
is the reference's ``reorient`` folder in our format:

* **candidate points** (``--points``, default 50 100 200 400): ours samples that many points on
  the cube (``object.surface_points.sample.count``); the reference keeps that many of its
  folder's 400-point file (``maximum_surface_contact_points``).
* **environment parts** (``--parts``, default 1 5 10 20): the table plus 0, 4, 9 or 19 clutter
  boxes (0.5 cube each) on a ring of radius 2.5 around the start, clear of the cube's path
  (it moves 0.5 along −x and its fingertip stays within about 1 of the start). The reference
  reads at most 20 parts (``block_1`` … ``block_20``), hence the largest count.

Every variant runs the same seeds one at a time, in this process for ours
(``hidex.search.plan_scenario``) and through ``run-reference.sh`` for the reference (a temp
task folder per variant). The table gives, per variant, the solved count and the median and
interquartile range of ``solution_found_time_s`` over the solved runs (wall-clock seconds:
run it on a quiet machine and report the load, which this script prints), and the median CPU
seconds of the whole run (ours: this process's ``time.process_time()`` around ``plan_scenario``,
loading excluded; the reference: the runner's child CPU time, its copy of the folder and the
planner's loading included), the fairer figure on a loaded machine.

Neither planner improves its first solution here: ours with ``planner.mcts.improve_rollouts: 0``,
the reference with ``mcts_options.max_time: 0.001`` (it checks the time only after a first
solution). What happens after the first solution does not change when it was found, and the
runs are several times shorter. Ours also counts how many plans pass ``verify_plan``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

TASK = "block_flip"
REFERENCE_TASK = "reorient"  # the reference folder block_flip translates
# The reference's task folders and its run script, where the user has them (unset: ours only)
REFERENCE_DATA = Path(os.environ.get("HIDEX_REFERENCE_DATA", ""))
REFERENCE_RUNNER = Path(os.environ.get("HIDEX_REFERENCE_RUNNER", ""))
TABLE = {"name": "table", "box": {"size": [10, 10, 1]}, "pose": [0, 0, -0.4999, 0, 0, 0, 1]}  # block_flip's
CLUTTER_SIZE = 0.5
CLUTTER_RING = 2.5


def clutter_centres(count: int) -> list[list[float]]:
    """``count`` box centres evenly on a ring of radius 2.5 around the start, resting on the table.
    Their nearest faces are 2.25 from the cube's start centre; the cube and its fingertip never
    get farther than about 1.2 from it. The first box sits at −x, the side the cube tips toward."""
    out = []
    for i in range(count):
        a = math.pi + 2 * math.pi * i / max(count, 1)
        out.append([round(CLUTTER_RING * math.cos(a), 6), round(CLUTTER_RING * math.sin(a), 6), CLUTTER_SIZE / 2])
    return out


def our_overrides(points: int | None, parts: int | None) -> dict:
    ov: dict = {"planner.mcts.improve_rollouts": 0}
    if points is not None:
        ov["object.surface_points.sample.count"] = points
    if parts is not None:
        env = [TABLE] + [
            {"name": f"clutter_{i + 1}", "box": {"size": [CLUTTER_SIZE] * 3}, "pose": [*c, 0, 0, 0, 1]}
            for i, c in enumerate(clutter_centres(parts - 1))
        ]
        ov["environment"] = env
    return ov


def run_ours(points: int | None, parts: int | None, seed: int, time_limit: float) -> dict:
    from hidex.scenario import load
    from hidex.search import plan_scenario
    from hidex.search.verify import verify_plan

    scenario = load(TASK, overrides=our_overrides(points, parts))
    cpu = time.process_time()
    result = plan_scenario(scenario, seed=seed, time_limit=time_limit)
    cpu = time.process_time() - cpu
    stats = result.statistics
    valid = result.plan is not None and not verify_plan(result.plan, scenario)
    return {"planner": "ours", "seed": seed, "solved": bool(result.solved),
            "solution_found_time_s": stats.get("solution_found_time_s"), "verified": valid,
            "rollouts": stats.get("first_solution_rollout"), "cpu_s": round(cpu, 3),
            "candidate_points": len(scenario.object.surface), "environment_parts": len(scenario.environment)}


def reference_folder(work: Path, points: int | None, parts: int | None) -> Path:
    """A copy of the reference's reorient folder with the variant's points and parts."""
    src = REFERENCE_DATA / REFERENCE_TASK
    dst = work / f"{REFERENCE_TASK}_p{points or 'd'}_e{parts or 'd'}"
    if dst.exists():
        shutil.rmtree(dst)
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("output.csv"))
    setup = yaml.safe_load((dst / "setup.yaml").read_text())
    if points is not None:
        setup["maximum_surface_contact_points"] = points
    if parts is not None:
        if parts > 20:
            raise ValueError("the reference reads at most 20 environment blocks")
        env = {"block_1": setup["environment"]["block_1"]}  # its table, as ours
        for i, c in enumerate(clutter_centres(parts - 1)):
            env[f"block_{i + 2}"] = {"dimension": [CLUTTER_SIZE] * 3, "location": c}
        setup["environment"] = env
    setup["mcts_options"]["max_time"] = 0.001  # stop right after the first solution
    (dst / "setup.yaml").write_text(yaml.safe_dump(setup, sort_keys=False))
    return dst


def run_reference(folder: Path, seed: int, time_limit: float) -> dict:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run([str(REFERENCE_RUNNER), str(folder), str(seed), str(int(math.ceil(time_limit)))],
                         capture_output=True, text=True, timeout=time_limit + 60)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    # CPU of the runner and everything it waited for (the planner, and its copy of the folder)
    cpu = round((after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime), 3)
    lines = [line for line in out.stdout.splitlines() if line.startswith("{")]
    if not lines:
        return {"planner": "reference", "seed": seed, "solved": False, "solution_found_time_s": None,
                "error": (out.stderr or out.stdout).strip()[-300:]}
    row = json.loads(lines[-1])
    return {"planner": "reference", "seed": seed, "solved": bool(row["solved"]),
            "solution_found_time_s": row["solution_found_time_s"], "crashed": row["crashed"],
            "timed_out": row["timed_out"], "wall_s": row["wall_s"], "cpu_s": cpu}


def summary(rows: list[dict]) -> dict:
    times = [r["solution_found_time_s"] for r in rows if r["solved"] and r["solution_found_time_s"] is not None]
    cpus = [r["cpu_s"] for r in rows if r["solved"] and r.get("cpu_s") is not None]
    out = {"runs": len(rows), "solved": sum(r["solved"] for r in rows)}
    if cpus:
        out["cpu_median"] = float(np.median(cpus))
    if "verified" in (rows[0] if rows else {}):
        out["verified"] = sum(bool(r.get("verified")) for r in rows)
    if times:
        q1, med, q3 = np.percentile(times, [25, 50, 75])
        out.update(median=float(med), q1=float(q1), q3=float(q3), max=float(max(times)))
    return out


def cell(s: dict | None) -> tuple[str, str, str]:
    """Solved (and verified), first-solution wall seconds median [IQR], CPU seconds median."""
    if s is None:
        return "–", "–", "–"
    solved = f"{s['solved']}/{s['runs']}" + (f" ({s['verified']} verify)" if "verified" in s else "")
    cpu = f"{s['cpu_median']:.2f}" if "cpu_median" in s else "–"
    if "median" not in s:
        return solved, "–", cpu
    return solved, f"{s['median']:.2f} [{s['q1']:.2f}–{s['q3']:.2f}]", cpu


def load_text() -> str:
    one, five, fifteen = os.getloadavg()
    return f"load average {one:.2f}, {five:.2f}, {fifteen:.2f} on {os.cpu_count()} CPUs"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=10, help="seeds 0..N-1 for ours (default 10)")
    p.add_argument("--reference-seeds", type=int, default=None, help="seeds for the reference (default: --seeds)")
    p.add_argument("--no-reference", action="store_true", help="ours only")
    p.add_argument("--points", type=int, nargs="*", default=[50, 100, 200, 400])
    p.add_argument("--parts", type=int, nargs="*", default=[1, 5, 10, 20])
    p.add_argument("--time-limit", type=float, default=30.0, help="per run, both planners (s)")
    p.add_argument("--json", type=str, help="write every run's row here")
    args = p.parse_args(argv)
    ref_seeds = args.seeds if args.reference_seeds is None else args.reference_seeds
    use_ref = not args.no_reference
    if use_ref and not (REFERENCE_RUNNER.is_file() and (REFERENCE_DATA / REFERENCE_TASK / "setup.yaml").is_file()):
        print("reference skipped: set HIDEX_REFERENCE_DATA (the reference's task folders) and HIDEX_REFERENCE_RUNNER "
              "(its run-reference.sh)", file=sys.stderr)
        use_ref = False

    variants = [("candidate points", n, None) for n in args.points] + [("environment parts", None, k) for k in args.parts]
    print(f"# {TASK} scaling, {time.strftime('%Y-%m-%d %H:%M')}, start: {load_text()}", flush=True)
    rows: list[dict] = []
    results: dict[tuple, dict] = {}
    with tempfile.TemporaryDirectory(prefix="hidex-scaling-") as tmp:
        for axis, points, parts in variants:
            key = (axis, points if points is not None else parts)
            mine = []
            for seed in range(args.seeds):
                row = run_ours(points, parts, seed, args.time_limit) | {"axis": axis, "value": key[1]}
                mine.append(row)
                print(json.dumps(row), flush=True)
            results[key + ("ours",)] = summary(mine)
            rows += mine
            if use_ref:
                folder = reference_folder(Path(tmp), points, parts)
                theirs = []
                for seed in range(ref_seeds):
                    row = run_reference(folder, seed, args.time_limit) | {"axis": axis, "value": key[1]}
                    theirs.append(row)
                    print(json.dumps(row), flush=True)
                results[key + ("reference",)] = summary(theirs)
                rows += theirs
            print(f"# {axis} {key[1]}: ours {results[key + ('ours',)]}"
                  + (f", reference {results[key + ('reference',)]}" if use_ref else "") + f"; {load_text()}", flush=True)

    print(f"\n# end: {load_text()}\n")
    for axis in ("candidate points", "environment parts"):
        values = [v for a, v, *_ in [(k[0], k[1]) for k in results] if a == axis]
        values = list(dict.fromkeys(values))
        if not values:
            continue
        print(f"| {axis} | ours solved | ours first solution (s wall), median [IQR] | ours CPU s | "
              f"reference solved | reference first solution (s wall), median [IQR] | reference CPU s |")
        print("| --- | --- | --- | --- | --- | --- | --- |")
        for v in values:
            o = cell(results.get((axis, v, "ours")))
            r = cell(results.get((axis, v, "reference")))
            print(f"| {v} | {o[0]} | {o[1]} | {o[2]} | {r[0]} | {r[1]} | {r[2]} |")
        print()
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
