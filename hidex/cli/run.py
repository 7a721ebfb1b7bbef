"""``hidex-run``: execute a plan on the DDHand or the delta array — simulated or real — and log it.

    hidex-run --robot ddhand occluded_grasp --plan plan.json [--sim | --hardware --rig RIG.yaml]
              [--log RUN.mcap] [--json] [--inject-fault KIND[@SECONDS]]

Exit codes: 0 the plan was executed; 1 the run stopped on a fault (the report says which);
2 bad input or a pre-flight refusal (nothing moved); 130 stopped by SIGINT/SIGTERM.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from hidex.cli.common import fail, run_cli
from hidex.hardware.progress import ProgressBar
from hidex.errors import HidexError
from hidex.hardware.can_driver import DDHandCanDriver
from hidex.hardware.config import ROBOT_KINDS, RobotConfig, default_config, load_rig
from hidex.hardware.executor import Executor, RunReport
from hidex.hardware.faults import INJECTABLE, INTERRUPTED, Injection, parse_injection
from hidex.hardware.prepare import PreparedRun, approach, prepare_plan
from hidex.hardware.run_log import RunLog
from hidex.hardware.serial_driver import DeltaSerialDriver
from hidex.plan import Plan, PlanFormatError
from hidex.robots import make_robot
from hidex.robots.base import RobotModel
from hidex.scenario import Scenario, load
from hidex.scene.scene import Scene

EXIT_FAULT, EXIT_INTERRUPTED = 1, 130


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="hidex-run", description="Execute a HiDex plan on a robot and log the run.")
    p.add_argument("scenario", metavar="SCENARIO", nargs="?",
                   help="shipped scenario name, YAML file or reference task folder (default: the plan's scenario)")
    p.add_argument("--robot", required=True, choices=ROBOT_KINDS)
    p.add_argument("--plan", metavar="PLAN.json", type=Path, help="execute this plan instead of planning")
    p.add_argument("--seed", type=int, default=0, help="planner seed (without --plan)")
    p.add_argument("--time-limit", type=float, metavar="S", help="planning time limit in seconds (without --plan)")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--sim", action="store_true", help="mock device on the same wire (default)")
    mode.add_argument("--hardware", action="store_true", help="the real robot, configured by --rig")
    p.add_argument("--rig", metavar="RIG.yaml", type=Path, help="rig file: link, limits, safety (with --hardware)")
    p.add_argument("--log", metavar="RUN.mcap", type=Path, help="MCAP log (default: runs/<robot>-<scenario>-<time>.mcap)")
    p.add_argument("--json", action="store_true", help="print the run report as one JSON object")
    p.add_argument("--inject-fault", metavar="KIND[@SECONDS]", help=f"simulation drill: one of {', '.join(INJECTABLE)}")
    p.add_argument("--assets", metavar="DIR", type=Path, help="folder that ${assets} in scenario paths refers to")
    return p


def run(args: argparse.Namespace) -> int:
    if args.hardware and args.rig is None:
        return fail("--hardware needs --rig RIG.yaml (the link and limits of the real robot)")
    if args.rig is not None and not args.hardware:
        return fail("--rig is only used with --hardware")
    if args.inject_fault and args.hardware:
        return fail("--inject-fault is a simulation drill; it is refused with --hardware")
    injection = parse_injection(args.inject_fault) if args.inject_fault else None
    config = load_rig(args.rig, args.robot) if args.hardware else default_config(args.robot)
    scenario, plan = _scenario_and_plan(args)
    if plan is None:
        return EXIT_FAULT
    robot = make_robot(scenario)
    prepared = prepare_plan(plan, scenario, robot, config, Scene.from_scenario(scenario))
    log_path = args.log or Path("runs") / f"{args.robot}-{scenario.name}-{time.strftime('%Y%m%d-%H%M%S')}.mcap"
    with RunLog(log_path, config.control_rate_hz, config.log_decimation, prepared.joint_names) as log:
        log.info({"scenario": scenario.name, "robot": args.robot, "mode": "hardware" if args.hardware else "sim",
                  "config_source": config.source, **prepared.info()})
        timeline, step_times = prepared.timeline()
        log.plan(plan, scenario, timeline, step_times, prepared.fingertips.points)
        bar = ProgressBar(f"hidex-run {args.robot}", prepared.trajectory.duration)
        if args.json:
            bar.enabled = False
        try:
            report = _execute(prepared, config, robot, log, injection, bar, args.hardware)
        finally:
            bar.close()
    return _output(report, prepared, log_path, args.json)


def _scenario_and_plan(args: argparse.Namespace) -> tuple[Scenario, Plan | None]:
    if args.plan is not None:
        try:
            plan = Plan.read(args.plan)
        except PlanFormatError as exc:
            raise HidexError(str(exc)) from None
        return load(args.scenario or plan.scenario_name, assets=args.assets), plan
    if args.scenario is None:
        raise HidexError("give a SCENARIO to plan, or --plan PLAN.json")
    scenario = load(args.scenario, assets=args.assets)
    try:
        from hidex.search import plan_scenario
    except ImportError:
        raise HidexError("planning is not available yet: run hidex-plan elsewhere and pass --plan PLAN.json") from None
    result = plan_scenario(scenario, seed=args.seed, time_limit=args.time_limit)
    plan = result if isinstance(result, Plan) else getattr(result, "plan", None)
    if plan is None:
        print(f"error: no plan for {scenario.name}: {getattr(result, 'failure', 'the planner found none')}",
              file=sys.stderr)
    return scenario, plan


def _execute(prepared: PreparedRun, config: RobotConfig, robot: RobotModel, log: RunLog, injection: Injection | None,
             progress: ProgressBar, hardware: bool) -> RunReport:
    traj = prepared.trajectory
    joints = traj.positions.shape[1]

    def lead_in(measured):
        return approach(prepared, measured, config, robot)

    def execute(driver) -> RunReport:
        return Executor(driver, traj, config, prepared.limits, log, injection, progress, lead_in).run()

    if hardware:
        driver = DDHandCanDriver(config) if config.kind == "ddhand" else DeltaSerialDriver(config, joints)
        return execute(driver)
    from hidex.sim.peers.harness import simulated_ddhand, simulated_delta

    lower, upper = prepared.limits.lower, prepared.limits.upper
    if config.kind == "ddhand":
        with simulated_ddhand(config, lower, upper, traj.positions[0], injection, traj.duration) as sim:
            return execute(DDHandCanDriver(dataclasses.replace(config, link=sim.link), sim.bus_factory))
    with simulated_delta(config, lower, upper, traj.positions[0], injection, traj.duration) as sim:
        return execute(DeltaSerialDriver(dataclasses.replace(config, link=sim.link), joints))


def _output(report: RunReport, prepared: PreparedRun, log_path: Path, as_json: bool) -> int:
    out = report.to_json()
    out["log"] = str(log_path)
    out["path_deviation_m"] = prepared.retiming.max_deviation_m
    out["retiming_s"] = prepared.retiming.compute_s
    out["bus_load_worst"] = prepared.link_load.worst
    if as_json:
        print(json.dumps(out, default=lambda o: dataclasses.asdict(o) if dataclasses.is_dataclass(o) else str(o)))
    else:
        status = "completed" if report.fault is None else f"stopped: {report.fault}: {report.message}"
        print(f"{report.robot}: {status}")
        print(f"  played {report.duration_s:.3f} of {report.planned_duration_s:.3f} s at {report.control_rate_hz:g} Hz, "
              f"{report.frames_sent} frames, {report.deadline_misses} deadline misses, "
              f"max tracking error {report.max_joint_tracking_error}")
        print(f"  log: {log_path}")
    if report.fault is None:
        return 0
    if not as_json:
        print(f"error: {report.fault}: {report.message}", file=sys.stderr)
    return EXIT_INTERRUPTED if report.fault == INTERRUPTED else EXIT_FAULT


def main(argv: Sequence[str] | None = None) -> int:
    return run_cli(build_parser(), run, argv)


if __name__ == "__main__":
    sys.exit(main())
