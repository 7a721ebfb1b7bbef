"""``hidex-plan``: list, validate and (soon) plan scenarios.

    hidex-plan --list
    hidex-plan SCENARIO --validate [--assets DIR]
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from hidex.cli.common import add_scenario_argument, fail, load_scenario, run_cli
from hidex.scenario import Scenario, list_scenarios


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hidex-plan", description="Plan dexterous manipulation for a scenario, or check a scenario."
    )
    add_scenario_argument(parser, required=False)
    parser.add_argument("--list", action="store_true", help="list the shipped scenarios and exit")
    parser.add_argument("--validate", action="store_true", help="check the scenario without planning")
    return parser


def run(args: argparse.Namespace) -> int:
    if args.list:
        print_list()
        return 0
    if args.scenario is None:
        return fail("give a SCENARIO (a name from --list, a YAML file or a task folder), or --list")
    scenario = load_scenario(args)
    if args.validate:
        print(summary(scenario))
        return 0
    return fail("planning is not available yet")


def print_list() -> None:
    infos = list_scenarios()
    name_width = max(len(i.name) for i in infos)
    robot_width = max(len(i.robot) for i in infos)
    for info in infos:
        print(f"{info.name:<{name_width}}  {info.robot:<{robot_width}}  {info.description}")


def summary(s: Scenario) -> str:
    """One line: what the planner will work on."""
    shape = s.object.shape
    dims = {
        "box": lambda: "x".join(f"{v:g}" for v in shape.size),
        "cylinder": lambda: f"r{shape.radius:g} h{shape.height:g}",
        "ellipsoid": lambda: "x".join(f"{v:g}" for v in shape.semi_axes),
        "mesh": lambda: f"{shape.path.name} x{shape.scale:g}",
    }[shape.kind]()
    return (
        f"ok: {s.name}: robot {s.robot.kind} ({_count(s.robot.finger_count, 'finger')}), units {s.units}, "
        f"object {shape.kind} {dims}, {_count(len(s.object.surface), 'surface point')}, "
        f"{_count(len(s.environment), 'environment part')}, {s.dynamics}"
    )


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def main(argv: Sequence[str] | None = None) -> int:
    return run_cli(build_parser(), run, argv)


if __name__ == "__main__":
    sys.exit(main())
