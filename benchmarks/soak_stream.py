"""Soak the execution stack: stream plans to the mock robots for a while, with faults at random times.

    python benchmarks/soak_stream.py [--minutes 30] [--fault-rate 0.5] [--seed 0] [--json OUT]

Runs ``hidex-run --plan PLAN --no-physics --json --log RUN.mcap`` again and again, alternating
the recorded DDHand and delta-array plans of tests/data/plans (every robot plan there) (the protocol peers on the
virtual CAN FD bus and the pty serial line, their first-order joints standing in for physics),
until the time is up. With probability ``--fault-rate`` a run gets one fault drill
(``--inject-fault KIND@SECONDS``, kind and time drawn). Each run is checked:

- without a drill: it completed (exit 0) with no deadline miss;
- with one: it ended in a controlled stop (exit 1, or 130 for the Ctrl-C drill) and the report
  names the fault;
- always: one JSON report on stdout, no traceback on stderr, and the MCAP log reads back with
  its run info and its report.

Prints one JSON summary: runs, drills by kind, the runs that broke a rule, deadline misses
outside drills.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np

PLANS = Path(__file__).resolve().parents[1] / "tests" / "data" / "plans"
ROBOT_KINDS = ("ddhand", "delta_array")


def recorded_runs() -> list[tuple[str, str]]:
    """(robot, plan file name) of every recorded plan for a robot (tests/data/record_plans.py)."""
    runs = []
    for path in sorted(PLANS.glob("*.json")):
        kind = json.loads(path.read_text())["robot"]["kind"]
        if kind in ROBOT_KINDS:
            runs.append((kind, path.name))
    return runs

DRILLS = ("host-silent", "device-silent", "bus-off", "corrupt-frame", "drop-bytes", "stuck-joint", "sigint")


def read_log(path: Path) -> dict[str, int]:
    """Messages per topic of a run's MCAP log (raises if it does not read back whole)."""
    from mcap.reader import make_reader

    counts: Counter = Counter()
    with path.open("rb") as f:
        for _, channel, message in make_reader(f).iter_messages():
            json.loads(message.data)
            counts[channel.topic] += 1
    return dict(counts)


def one_run(robot: str, plan: Path, drill: tuple[str, float] | None, folder: Path, index: int) -> dict:
    log = folder / f"run-{index}.mcap"
    argv = ["hidex-run", "--robot", robot, "--plan", str(plan), "--no-physics", "--json", "--log", str(log)]
    if drill is not None:
        argv += ["--inject-fault", f"{drill[0]}@{drill[1]:.2f}"]
    started = time.monotonic()
    p = subprocess.run(argv, capture_output=True, text=True, timeout=600)
    row = {"index": index, "robot": robot, "plan": plan.name, "drill": drill, "exit": p.returncode,
           "wall_s": time.monotonic() - started, "problems": []}
    try:
        report = json.loads(p.stdout)
    except json.JSONDecodeError:
        row["problems"].append("no JSON report")
        return row
    row.update(fault=report.get("fault"), deadline_misses=report.get("deadline_misses"))
    if "Traceback" in p.stderr:
        row["problems"].append("traceback on stderr")
    if drill is None:
        if p.returncode != 0 or report.get("fault") is not None:
            row["problems"].append(f"a clean run ended {p.returncode} ({report.get('fault')})")
        if report.get("deadline_misses"):
            row["problems"].append(f"{report['deadline_misses']} deadline misses without a fault")
    else:
        expected = 130 if drill[0] == "sigint" else 1
        if p.returncode != expected or report.get("fault") is None:
            row["problems"].append(f"drill {drill[0]} ended {p.returncode} ({report.get('fault')})")
    try:
        topics = read_log(log)
        if not topics.get("/run/info") or not topics.get("/run/report"):
            row["problems"].append(f"log lacks its info or report: {sorted(topics)}")
    except Exception as error:  # noqa: BLE001 — a log that does not read is what the soak looks for
        row["problems"].append(f"log unreadable: {error}")
    log.unlink(missing_ok=True)
    return row


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--minutes", type=float, default=30.0)
    p.add_argument("--fault-rate", type=float, default=0.5)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", type=Path)
    args = p.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    rows: list[dict] = []
    runs = recorded_runs()
    ends = time.monotonic() + 60.0 * args.minutes
    with tempfile.TemporaryDirectory() as tmp:
        while time.monotonic() < ends:
            robot, name = runs[len(rows) % len(runs)]
            drill = None
            if rng.random() < args.fault_rate:
                drill = (str(rng.choice(DRILLS)), float(rng.uniform(0.2, 3.0)))
            row = one_run(robot, PLANS / name, drill, Path(tmp), len(rows))
            rows.append(row)
            print(f"run {row['index']}: {robot} {name} drill={drill} exit={row['exit']} "
                  f"{'; '.join(row['problems']) or 'ok'}", file=sys.stderr, flush=True)
    clean = [r for r in rows if r["drill"] is None]
    summary = {
        "runs": len(rows),
        "clean_runs": len(clean),
        "drills": dict(Counter(r["drill"][0] for r in rows if r["drill"])),
        "deadline_misses_outside_drills": sum(r.get("deadline_misses") or 0 for r in clean),
        "runs_breaking_a_rule": [r for r in rows if r["problems"]],
        "minutes": args.minutes,
    }
    print(json.dumps(summary))
    if args.json:
        args.json.write_text(json.dumps({"summary": summary, "runs": rows}, indent=1) + "\n")
    return 0 if not summary["runs_breaking_a_rule"] else 1


if __name__ == "__main__":
    sys.exit(main())
