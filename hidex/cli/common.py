"""What every HiDex command shares: loading a scenario from arguments, and bad input → exit 2.

A command is written as ``def run(args) -> int`` around an argparse parser and started with
``run_cli``; any ``HidexError`` it raises becomes one ``error: …`` line on stderr and
exit code 2 (no traceback), as the README promises (bad input: exit 2, one line naming the file and field).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from hidex.errors import HidexError
from hidex.files import UnreadableFile, kind_of
from hidex.plan import Plan, PlanFormatError
from hidex.scenario import Scenario, load
from hidex.scenario.shipped import shipped_names

EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130  # Ctrl-C, as a shell reports SIGINT


def add_scenario_argument(parser: argparse.ArgumentParser, required: bool = True) -> None:
    """``SCENARIO`` (shipped name, YAML file or reference task folder) and ``--assets DIR``."""
    parser.add_argument(
        "scenario",
        metavar="SCENARIO",
        nargs=None if required else "?",
        help="a shipped scenario name (see --list), a scenario YAML file, or a reference task folder",
    )
    parser.add_argument(
        "--assets",
        metavar="DIR",
        type=Path,
        help="folder that ${assets} in scenario paths refers to (default: $HIDEX_ASSETS, else the shipped YCB meshes)",
    )


def check_writable(path: Path | None, option: str) -> None:
    """An output file the command will write, tried before any work: its folder made, the file
    creatable (a plan planned for minutes is not lost to a folder it cannot write into)."""
    if path is None:
        return
    try:
        existed = kind_of(path) != "missing"
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path, "a"):
            pass
    except UnreadableFile as exc:
        raise HidexError(f"{option} {path}: cannot write it ({str(exc).removeprefix('cannot read it (')}") from None
    except OSError as exc:
        raise HidexError(f"{option} {path}: cannot write it ({exc.strerror or exc})") from None
    if not existed:
        path.unlink()


def load_scenario(args: argparse.Namespace, overrides: Mapping[str, Any] | None = None) -> Scenario:
    return load(args.scenario, assets=args.assets, overrides=overrides)


def load_plan(path: Path, scenario: str | None, assets: Path | None = None) -> tuple[Plan, Scenario]:
    """A plan file and the scenario it is checked or run against: ``scenario`` when given, else the
    shipped scenario the plan names. A plan of one's own scenario file needs that file named."""
    try:
        plan = Plan.read(path)
    except PlanFormatError as exc:
        raise HidexError(str(exc)) from None
    if scenario is None and plan.scenario_name not in shipped_names():
        raise HidexError(f"{path} was made for scenario {plan.scenario_name!r}, which is not a shipped one: "
                         "give its YAML file or task folder as SCENARIO")
    return plan, load(scenario or plan.scenario_name, assets=assets)


def check_planner_options(seed: int | None, time_limit: float | None, seed_option: str = "--seed") -> None:
    """``--seed`` and ``--time-limit`` refused before anything runs (numpy seeds are never negative)."""
    if seed is not None and seed < 0:
        raise HidexError(f"{seed_option}: must be ≥ 0, got {seed}")
    if time_limit is not None and not time_limit > 0:
        raise HidexError(f"--time-limit: must be > 0, got {time_limit:g}")


def fail(message: str) -> int:
    """Print one ``error:`` line to stderr; returns the bad-input exit code."""
    print("error: " + " ".join(str(message).splitlines()), file=sys.stderr)
    return EXIT_BAD_INPUT


def warn(messages: Sequence[str]) -> None:
    """One ``warning:`` line on stderr per message: what may go wrong, though nothing refused the work."""
    for message in messages:
        print(f"warning: {message}", file=sys.stderr)


def run_cli(
    parser: argparse.ArgumentParser, run: Callable[[argparse.Namespace], int], argv: Sequence[str] | None = None
) -> int:
    """Parse ``argv`` and call ``run``; a ``HidexError`` is reported in one line with its exit code."""
    args = parser.parse_args(argv)
    try:
        return run(args)
    except HidexError as exc:
        fail(str(exc))
        return exc.exit_code
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # the reader went away (e.g. ``| head``): stop quietly
        sys.stderr.close()
        return 0
