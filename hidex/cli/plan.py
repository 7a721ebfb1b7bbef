"""``hidex-plan``: plan a scenario, or list, validate and verify.

    hidex-plan SCENARIO [--seed N] [--time-limit S] [--out PLAN.json|PLAN.mcap] [--json]
    hidex-plan --list
    hidex-plan SCENARIO --validate [--assets DIR]
    hidex-plan --verify PLAN.json [SCENARIO]

Exit codes (``EXIT_CODES``): 0 solved (or valid); 1 no solution within the limit, or with
``--verify`` an invalid plan (one ``invalid:`` line per problem on stdout); 2 bad input; 130
interrupted before a solution was found.
"""

from __future__ import annotations

import argparse
import json
import math
import signal
import sys
from collections.abc import Sequence
from pathlib import Path

from hidex.cli.common import (
    EXIT_INTERRUPTED, add_scenario_argument, check_planner_options, check_writable, fail, load_plan, load_scenario,
    run_cli, warn,
)
from hidex.api import solve, verify as verify_plan
from hidex.cli.interrupt import Interrupt
from hidex.plan import Plan
from hidex.progress import ProgressBar
from hidex.scenario import Scenario, list_scenarios
from hidex.scenario.checks import scenario_warnings
from hidex.search import PLANNERS, PlanResult, Progress, SearchSettings
from hidex.search.planner import DEFAULT_TIME_LIMIT

EXIT_CODES = """exit codes:
  0    solved (a first Ctrl-C keeps the best plan found so far), or with --validate / --verify: valid
  1    no solution within the time limit, or with --verify: the plan is invalid (one "invalid:" line
       per problem; hidex-run refuses such a plan)
  2    bad input: an unreadable scenario or plan file, a bad option
  130  interrupted before a solution was found"""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hidex-plan", description="Plan dexterous manipulation for a scenario, or check a scenario.",
        epilog=EXIT_CODES, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    add_scenario_argument(parser, required=False)
    parser.add_argument("--list", action="store_true", help="list the shipped scenarios and exit")
    parser.add_argument("--validate", action="store_true", help="check the scenario without planning")
    parser.add_argument("--verify", metavar="PLAN", type=Path,
                        help="re-check a plan file against its scenario: every check hidex-run's pre-flight makes "
                             "(docs/plan-format.md)")
    parser.add_argument("--seed", type=int, default=None, help="random seed (default: the scenario's planner.seed)")
    parser.add_argument("--time-limit", type=float, default=None, metavar="S",
                        help=f"safety cap on planning time in seconds (default {DEFAULT_TIME_LIMIT:g}); the search itself is "
                             "budgeted in rollouts (planner.mcts.max_rollouts), so one seed gives one plan")
    parser.add_argument("--out", type=Path, metavar="FILE",
                        help="write the plan: .json (hidex.plan/1) or .mcap (a Foxglove scene of the plan)")
    parser.add_argument("--json", action="store_true", help="print the statistics as one JSON object on stdout")
    parser.add_argument("--render", type=Path, metavar="KEYFRAMES.png", help="draw the plan's keyframes as a PNG strip")
    parser.add_argument("--sliding", action="store_true",
                        help="also extend along every sliding mode (full sticking/sliding enumeration)")
    parser.add_argument("--selection", choices=("reference", "paper"), default="reference",
                        help="Level-1 selection rule: the reference's (v + v_est, uniform prior) or the paper's")
    parser.add_argument("--planner", choices=tuple(PLANNERS), default="hidex",
                        help="the planner: HiDex's three-level search, or the CMGMP baseline of the paper's Table I")
    return parser


def run(args: argparse.Namespace) -> int:
    if args.list:
        print_list()
        return 0
    if args.verify is not None:
        return verify(args)
    if args.scenario is None:
        return fail("give a SCENARIO (a name from --list, a YAML file or a task folder), or --list")
    scenario = load_scenario(args)
    warn(scenario_warnings(scenario))
    if args.validate:
        print(summary(scenario))
        return 0
    return plan(args, scenario)


def plan(args: argparse.Namespace, scenario: Scenario) -> int:
    check_planner_options(args.seed, args.time_limit)
    if args.out is not None and args.out.suffix not in (".json", ".mcap"):
        return fail(f"--out {args.out}: the file must end in .json or .mcap")
    if args.render is not None:
        from hidex.sim.render import check_image_path

        check_image_path(args.render)
    check_writable(args.out, "--out")
    check_writable(args.render, "--render")
    seed = scenario.planner.seed if args.seed is None else args.seed
    settings = SearchSettings(enumerate_sliding=args.sliding, level1_selection=args.selection)
    progress = ProgressLine() if sys.stderr.isatty() else None
    try:
        with InterruptStops() as interrupted:
            result = solve(scenario, seed=seed, planner=args.planner, time_limit=args.time_limit, settings=settings,
                           progress=progress, stop=interrupted)
    finally:
        if progress is not None:
            progress.close()
    warn(grip_warnings(result.plan))
    if result.plan is not None and args.out is not None:
        write_plan(result.plan, scenario, args.out)
    if result.plan is not None and args.render is not None:
        from hidex.sim.render import write_plan_keyframes

        write_plan_keyframes(args.render, result.plan, scenario)
    if args.json:
        print(json.dumps(_json_safe(result.statistics.to_json())))
    else:
        print(describe(scenario, result))
    if result.solved:
        return 0
    return EXIT_INTERRUPTED if interrupted() else 1


def InterruptStops() -> Interrupt:
    """While planning, the first Ctrl-C stops the search where it is and keeps the best plan found
    so far (an anytime planner's answer); a second one aborts as usual (the commands' one handler,
    ``hidex.cli.interrupt``; in a thread other than the main one Ctrl-C keeps its usual meaning)."""
    return Interrupt((signal.SIGINT,), "\nstopping: keeping the best plan found so far (Ctrl-C again to abort)")


def grip_warnings(plan_: Plan | None) -> list[str]:
    """For a robot's plan: fingers asked to press beyond the default rig's grip, which hidex-run
    warns of too, told here while the scenario is still being written."""
    from hidex.hardware.config import ROBOT_KINDS, default_config
    from hidex.hardware.preflight import force_warnings

    if plan_ is None or plan_.robot not in ROBOT_KINDS:
        return []
    return force_warnings(plan_, default_config(plan_.robot).grip)


def write_plan(plan_: Plan, scenario: Scenario, path: Path) -> None:
    """The plan as JSON or as a Foxglove scene (``check_writable`` made its folder)."""
    if path.suffix == ".mcap":
        from hidex.hardware.run_log import write_plan_scene

        write_plan_scene(plan_, scenario, path)
    else:
        plan_.write(path)


def describe(scenario: Scenario, result: PlanResult) -> str:
    st = result.statistics
    if not result.solved:
        return f"{scenario.name}: no solution ({result.failure}); {st['nodes_in_tree']} nodes, {st['planning_time_s']:.2f} s"
    return (
        f"{scenario.name}: solved in {st['solution_found_time_s']:.2f} s (planning {st['planning_time_s']:.2f} s), "
        f"{st['solution_length']} states, {st['finger_relocations']} finger relocations, "
        f"{st['env_contact_changes']} contact changes, reward {st['reward']:.3f}, seed {st['seed']}"
    )


def verify(args: argparse.Namespace) -> int:
    plan_, scenario = load_plan(args.verify, args.scenario, args.assets)
    problems = verify_plan(plan_, scenario)
    if args.json:
        print(json.dumps({"valid": not problems, "problems": problems}))
    elif problems:
        for p in problems:
            print(f"invalid: {p}")
        count = len(problems)
        print(f"{args.verify}: not a valid plan for {scenario.name} ({count} problem{'s' if count != 1 else ''})",
              file=sys.stderr)
    else:
        print(f"valid: {args.verify} ({len(plan_.steps)} steps) for {scenario.name}")
    return 1 if problems else 0


def _json_safe(stats: dict) -> dict:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in stats.items()}


class ProgressLine:
    """A live status line on stderr while planning (terminals only), refreshed at most 10 times a second:
    the commands' one progress line (``hidex.progress.ProgressBar``) without a total, wiped at the end."""

    def __init__(self):
        self.bar = ProgressBar("", keep=False)

    def __call__(self, progress: Progress) -> None:
        solved = "solved" if progress.solved else "searching"
        self.bar.update(0, f"  {progress.elapsed_s:6.1f} s  nodes {progress.nodes:5d}  best reward "
                           f"{progress.best_value:.3f}  {solved}  ")

    def close(self) -> None:
        self.bar.close()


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
