"""``hidex-bench``: reproduce the paper's experiments, and time the mechanics hot paths.

    hidex-bench table1|table2|table3|fig5 [--runs N] [--time-limit S] [--seed S0] [--out DIR]
                [--workers N] [--ray ADDRESS] [--assets DIR] [--baseline-time-limit S]
                [--objects A,B] [--steps 3,5,8] [--points 10,50,200]
    hidex-bench mechanics [--samples N] [--seed S]

Each table command prints the paper's layout with our median [IQR] beside the paper's
values and writes DIR/<name>.csv (every run; an interrupted batch resumes from it) and
DIR/<name>.json (the summary); fig5 also writes DIR/fig5.png. Run i uses seed S0 + i.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from collections.abc import Sequence
from pathlib import Path

from hidex.bench import mechanics
from hidex.bench.batch import default_workers, run_batch
from hidex.bench.experiments import (
    TABLE2_OBJECTS, TABLES, fig5_runs, table1_runs, table2_runs, table3_runs,
)
from hidex.bench.report import SPREAD, fig5_summary, format_fig5, format_table, plot_fig5, summarise, write_json
from hidex.cli.common import check_planner_options, fail, run_cli
from hidex.cli.interrupt import Interrupt
from hidex.errors import HidexError
from hidex.scenario.fields import assets_folder

EXPERIMENTS = ("table1", "table2", "table3", "fig5")
DEFAULT_RUNS = {"table1": 100, "table2": 100, "table3": 100, "fig5": 10}  # the paper's counts
DEFAULT_TIME_LIMIT = {"table1": 10.0, "table2": 30.0, "table3": 30.0, "fig5": 60.0}
DEFAULT_BASELINE_TIME_LIMIT = 60.0
DEFAULT_STEPS = (3, 5, 8, 12)
HELP = {
    "table1": "Table I: extrinsic dexterity, HiDex vs the CMGMP ablation",
    "table2": "Table II: in-hand reorientation of YCB objects, random start and goal",
    "table3": "Table III: 5-finger hand with and without reference fingertips",
    "fig5": "Fig. 5: Level-2 planning time vs search-space size, relocation vs per-timestep",
}
DEFAULT_POINTS = (10, 50, 200)


def _int_list(text: str) -> tuple[int, ...]:
    try:
        values = tuple(int(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated integers, got {text!r}") from None
    if not values or min(values) < 1:
        raise argparse.ArgumentTypeError(f"expected positive integers, got {text!r}")
    return values


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hidex-bench", description="Reproduce the HiDex paper's experiments.")
    sub = parser.add_subparsers(dest="command", required=True)
    for name in EXPERIMENTS:
        p = sub.add_parser(name, help=HELP[name])
        p.add_argument("--runs", type=int, default=DEFAULT_RUNS[name],
                       help=f"runs per table cell (default {DEFAULT_RUNS[name]}, the paper's)")
        p.add_argument("--time-limit", type=float, default=DEFAULT_TIME_LIMIT[name], metavar="S",
                       help=f"per-run planning time cap in seconds (default {DEFAULT_TIME_LIMIT[name]:g})")
        p.add_argument("--seed", type=int, default=0, metavar="S0", help="run i uses seed S0 + i (default 0)")
        p.add_argument("--out", type=Path, default=Path("bench-results"), metavar="DIR",
                       help="where the CSV, JSON (and PNG) go (default ./bench-results)")
        p.add_argument("--workers", type=int, default=default_workers(), metavar="N",
                       help="local worker processes (default: the number of cores)")
        p.add_argument("--ray", metavar="ADDRESS",
                       help="run on a Ray cluster instead ('auto', 'ray://host:port', or 'local' for a new local one)")
        p.add_argument("--quiet", action="store_true", help="no progress bar")
        if name in ("table1", "fig5"):
            p.add_argument("--baseline-time-limit", type=float, default=DEFAULT_BASELINE_TIME_LIMIT, metavar="S",
                           help="time cap of the baseline runs (CMGMP, per-timestep Level 2); default 60")
        if name in ("table2", "table3"):
            p.add_argument("--assets", type=Path, metavar="DIR",
                           help="folder of the YCB meshes and point files (default: $HIDEX_ASSETS, else the shipped ones)")
        if name == "table2":
            p.add_argument("--objects", metavar="A,B", help="only these scenarios (default: all of Table II)")
        if name == "fig5":
            p.add_argument("--steps", type=_int_list, default=DEFAULT_STEPS, metavar="T,...",
                           help=f"trajectory lengths (default {','.join(map(str, DEFAULT_STEPS))})")
            p.add_argument("--points", type=_int_list, default=DEFAULT_POINTS, metavar="N,...",
                           help=f"candidate point counts (default {','.join(map(str, DEFAULT_POINTS))})")
    m = sub.add_parser("mechanics", help="time the mechanics hot paths (cs modes, force checks, integration)")
    m.add_argument("--samples", type=int, default=2000, help="calls per measurement (default 2000)")
    m.add_argument("--seed", type=int, default=0)
    return parser


def _assets(args: argparse.Namespace) -> str:
    assets = assets_folder(args.assets)
    if not assets.is_dir():
        raise HidexError(f"--assets {assets}: no such folder")
    return str(assets)


def _objects(text: str | None) -> tuple[str, ...] | None:
    if text is None:
        return None
    names = tuple(text.split(","))
    unknown = [n for n in names if n not in TABLE2_OBJECTS]
    if unknown:
        raise HidexError(f"--objects: {', '.join(unknown)} not in Table II (choose from {', '.join(TABLE2_OBJECTS)})")
    return names


def _check(args: argparse.Namespace) -> None:
    if args.runs < 1:
        raise HidexError(f"--runs: must be ≥ 1, got {args.runs}")
    check_planner_options(args.seed, args.time_limit)
    if getattr(args, "baseline_time_limit", 1.0) <= 0:
        raise HidexError(f"--baseline-time-limit: must be > 0, got {args.baseline_time_limit:g}")
    if args.workers < 1:
        raise HidexError(f"--workers: must be ≥ 1, got {args.workers}")


def _runs(args: argparse.Namespace) -> list:
    if args.command == "table1":
        return table1_runs(args.runs, args.seed, args.time_limit, args.baseline_time_limit)
    if args.command == "table2":
        return table2_runs(args.runs, args.seed, args.time_limit, _assets(args), _objects(args.objects))
    if args.command == "table3":
        return table3_runs(args.runs, args.seed, args.time_limit, _assets(args))
    return fig5_runs(args.runs, args.seed, args.time_limit, args.baseline_time_limit, args.steps, args.points)


def _settings(args: argparse.Namespace, load: tuple[float, float]) -> dict:
    keys = ("runs", "seed", "time_limit", "baseline_time_limit", "workers", "ray", "steps", "points", "objects")
    out = {k: getattr(args, k) for k in keys if hasattr(args, k)}
    out.update(spread=SPREAD, cores=os.cpu_count(), load_average_start=load[0], load_average_end=load[1])
    return out


def run(args: argparse.Namespace) -> int:
    if args.command == "mechanics":
        if args.samples < 10:
            return fail(f"--samples: must be ≥ 10, got {args.samples}")
        print(mechanics.report(args.samples, args.seed))
        return 0
    _check(args)
    runs = _runs(args)
    out: Path = args.out
    load_start = os.getloadavg()[0]
    rows = run_batch(runs, out / f"{args.command}.csv", args.workers, args.ray, progress=not args.quiet)
    settings = _settings(args, (load_start, os.getloadavg()[0]))
    if args.command == "fig5":
        summary = fig5_summary(rows)
        plot_fig5(summary, out / "fig5.png")
        write_json(out / "fig5.json", {"experiment": "fig5", "settings": settings, "grid": summary})
        print(format_fig5(summary))
        print(f"\nwrote {out / 'fig5.csv'}, {out / 'fig5.json'}, {out / 'fig5.png'}")
        return 0
    table = TABLES[args.command]
    summaries = [s for s in summarise(table, rows) if s["ours"]["runs"]]  # --objects may pick a subset
    write_json(out / f"{args.command}.json", {"experiment": args.command, "settings": settings, "columns": summaries})
    print(format_table(table, summaries))
    print(f"\nwrote {out / (args.command + '.csv')}, {out / (args.command + '.json')}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    # A scheduler's SIGTERM stops a batch like Ctrl-C: finished rows are in the CSV, the pool shuts down.
    with Interrupt((signal.SIGTERM,), abort=True):
        return run_cli(build_parser(), run, argv)


if __name__ == "__main__":
    sys.exit(main())
