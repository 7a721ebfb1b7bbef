"""``hidex-run``: execute a plan on the DDHand or the delta array — simulated or real — and log it.

    hidex-run --robot ddhand occluded_grasp --plan plan.json [--sim | --hardware] [--rig RIG.yaml]
              [--log RUN.mcap] [--json] [--inject-fault KIND[@SECONDS]]
              [--render KEYFRAMES.png] [--video RUN.mp4|RUN.gif] [--grip-force N | --no-grip] [--no-physics]
              [--trials N] [--rehearse N [--attempts K]]

The joints come from the rig's calibration (``hidex.calibration.adapter.calibrated_robot``).
With ``--sim`` the mock device on the wire moves a pybullet robot (hidex.sim): the report then
says where the object ended, whether it reached the goal and, if not, why. ``--sim --rig``
executes with the rig the host believes against the nominal robot of the scenario (what a
calibration that is off by the rig's values does to the object).
``--rehearse N`` simulates the plan first, in the nominal world and N perturbed ones, and
replans with seeds derived from ``--seed`` until a plan reaches the goal in all of them
(``hidex.sim.rehearse``); with ``--hardware`` that check runs before the real robot moves.

Before anything moves, pre-flight checks the plan like ``hidex-plan --verify`` (whatever file it
came from: poses, contacts, modes, fingers and the forces and fingertips executed), then the robot's
reach and limits on the retimed trajectory (hidex.hardware.preflight).

Exit codes (``EXIT_CODES``): 0 the task was done — the plan was streamed to the end and, in the
physics simulation, the object reached the goal (with ``--no-physics`` and ``--hardware`` there is
no outcome to judge: 0 when the stream completed); 1 the run stopped on a fault, the simulated
object missed the goal (stderr says why: ``error: object missed the goal (drift): …``) or the
planner found no plan; 2 bad input, a pre-flight refusal or a failed rehearsal (nothing moved); 130 stopped by
SIGINT/SIGTERM. With ``--trials`` the code is the nominal run's (the trials are in the report).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from hidex.calibration.adapter import calibrated_robot
from hidex.cli.common import (
    EXIT_BAD_INPUT, EXIT_INTERRUPTED, check_planner_options, check_writable, fail, load_plan, run_cli, warn,
)
from hidex.cli.interrupt import Interrupt
from hidex.errors import HidexError
from hidex.hardware import driver
from hidex.hardware.config import JOINT_UNITS, ROBOT_KINDS, RobotConfig, default_config, load_rig
from hidex.hardware.executor import RunReport, StopRequest, execute
from hidex.hardware.faults import INJECTABLE, INTERRUPTED, ExecutionFault, Injection, parse_injection
from hidex.hardware.listener import Listener, ProgressListener
from hidex.hardware.preflight import PlanRefused
from hidex.hardware.prepare import PreparedRun, prepare_plan
from hidex.hardware.run_log import RunLog
from hidex.progress import ProgressBar
from hidex.robots import make_robot
from hidex.scenario import Scenario, load
from hidex.scene.scene import Scene
from hidex.sim.forked import default_workers
from hidex.sim.perturb import Perturbation, draws, run_trials, summary
from hidex.sim.perturb import add_arguments as add_trial_arguments
from hidex.sim.rehearse import DEFAULT_ATTEMPTS, PlanFor, Rehearsal, planner, rehearse, simulated

if TYPE_CHECKING:
    from hidex.sim.outcome import PhysicsOutcome

EXIT_FAULT = 1
EXIT_CODES = """exit codes:
  0    the task was done: the plan was streamed to the end and, in the physics simulation, the object
       reached the goal (--no-physics and --hardware judge no outcome: 0 when the stream completed)
  1    the run stopped on a fault, the simulated object missed the goal (stderr says why), or no plan
       was found; with --trials the code is the nominal run's, the trials are in the report
  2    bad input, a pre-flight refusal (the plan fails the checks of hidex-plan --verify, or the
       robot cannot follow it), or no plan held up in --rehearse: nothing moved
  130  stopped by SIGINT/SIGTERM"""


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="hidex-run", description="Execute a HiDex plan on a robot and log the run.",
                                epilog=EXIT_CODES, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenario", metavar="SCENARIO", nargs="?",
                   help="shipped scenario name, YAML file or reference task folder (default: the plan's scenario)")
    p.add_argument("--robot", required=True, choices=ROBOT_KINDS)
    p.add_argument("--plan", metavar="PLAN.json", type=Path, help="execute this plan instead of planning")
    p.add_argument("--seed", type=int, default=0, help="planner seed (without --plan)")
    p.add_argument("--time-limit", type=float, metavar="S", help="planning time limit in seconds (without --plan)")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--sim", action="store_true", help="mock device on the same wire (default)")
    mode.add_argument("--hardware", action="store_true", help="the real robot, configured by --rig")
    p.add_argument("--rig", metavar="RIG.yaml", type=Path,
                   help="rig file: link, limits, safety, grip, calibration (with --sim: the rig the host believes)")
    p.add_argument("--log", metavar="RUN.mcap", type=Path, help="MCAP log (default: runs/<robot>-<scenario>-<time>.mcap)")
    p.add_argument("--json", action="store_true", help="print the run report as one JSON object")
    p.add_argument("--inject-fault", metavar="KIND[@SECONDS]", help=f"simulation drill: one of {', '.join(INJECTABLE)}")
    p.add_argument("--assets", metavar="DIR", type=Path, help="folder that ${assets} in scenario paths refers to")
    grip = p.add_mutually_exclusive_group()
    grip.add_argument("--grip-force", type=float, metavar="N",
                      help="the least force each held finger presses with (default: the rig's grip.min_force)")
    grip.add_argument("--no-grip", action="store_true",
                      help="command held fingers exactly onto the planned contacts (they then press with no force)")
    p.add_argument("--no-physics", action="store_true",
                   help="simulation without pybullet: the peers' first-order joints (fast drills; no object "
                        "outcome: exit 0 when the stream completed)")
    trials = p.add_argument_group("robustness (simulation): the plan again in worlds drawn around the scenario's")
    add_trial_arguments(trials)
    trials.add_argument("--trial-seed", type=int, default=0, metavar="S", help="seed of the drawn worlds (default 0)")
    check = p.add_argument_group("rehearsal (simulation before execution): replan until a plan holds up")
    check.add_argument("--rehearse", type=int, metavar="N",
                       help="first simulate the plan in the nominal world and N perturbed ones (the spread's "
                            "slippery, heavy corners, then worlds drawn from --trial-seed, never the trials'); "
                            "execute only a plan reaching the goal in all")
    check.add_argument("--attempts", type=int, metavar="K",
                       help=f"with --rehearse: plans tried at most, the first with --seed (default {DEFAULT_ATTEMPTS})")
    p.add_argument("--render", metavar="KEYFRAMES.png", type=Path, help="a strip of keyframes of the simulated run")
    p.add_argument("--video", metavar="RUN.mp4", type=Path, help="a video of the simulated run (.mp4 or .gif)")
    return p


def run(args: argparse.Namespace) -> int:
    check_planner_options(args.seed, args.time_limit)
    check_planner_options(args.trial_seed, None, "--trial-seed")
    if args.hardware and args.rig is None:
        return fail("--hardware needs --rig RIG.yaml (the link and limits of the real robot)")
    if args.grip_force is not None and not (math.isfinite(args.grip_force) and args.grip_force >= 0):
        return fail(f"--grip-force: expected a force ≥ 0 in newtons, got {args.grip_force:g}")
    if args.inject_fault and args.hardware:
        return fail("--inject-fault is a simulation drill; it is refused with --hardware")
    physics = not (args.hardware or args.no_physics)
    if (args.render or args.video) and not physics:
        return fail("--render and --video need the physics simulation (--sim without --no-physics)")
    if args.render is not None or args.video is not None:  # pybullet loads for physics only
        from hidex.sim.render import check_image_path, check_video_path

        if args.render is not None:
            check_image_path(args.render)
        if args.video is not None:
            check_video_path(args.video)
    for path, option in ((args.log, "--log"), (args.render, "--render"), (args.video, "--video")):
        check_writable(path, option)
    if args.trials < 0:
        return fail(f"--trials: expected a count ≥ 0, got {args.trials}")
    if args.trials and not physics:
        return fail("--trials needs the physics simulation (--sim without --no-physics)")
    if args.rehearse is not None and args.rehearse < 0:
        return fail(f"--rehearse: expected a count ≥ 0 of perturbed worlds, got {args.rehearse}")
    if args.attempts is not None and (args.rehearse is None or args.plan is not None or args.attempts < 1):
        return fail("--attempts: expected a count ≥ 1, with --rehearse and without --plan "
                    "(a given plan is not replanned)")
    spread = Perturbation(args.perturb_friction, args.perturb_mass)
    rehearsal = None
    if args.rehearse is not None:
        attempts = 1 if args.plan is not None else args.attempts or DEFAULT_ATTEMPTS
        rehearsal = Rehearsal(args.rehearse, attempts, spread, args.trial_seed)
    injection = parse_injection(args.inject_fault) if args.inject_fault else None
    config = default_config(args.robot) if args.rig is None else load_rig(args.rig, args.robot)
    if args.hardware:  # the link first: a missing adapter need not wait for the planner
        try:
            driver.probe(config)
        except ExecutionFault as fault:
            return fail(f"--hardware: {fault.message}; nothing was planned or moved")
    scenario, plan_for = _scenario_and_planner(args)
    if args.plan is None and scenario.robot.kind != args.robot:  # before planning, which would be in vain
        if scenario.robot.kind not in ROBOT_KINDS:
            return fail(f"--robot {args.robot}: scenario '{scenario.name}' has free sphere fingertips, "
                        "which plan (hidex-plan) but drive no robot")
        return fail(f"--robot {args.robot}: scenario '{scenario.name}' is for the {scenario.robot.kind} "
                    f"(--robot {scenario.robot.kind})")
    robot = calibrated_robot(scenario, config.calibration)  # what the host believes
    truth = make_robot(scenario)  # what the simulation moves: the scenario's nominal robot
    grip = None if args.no_grip else config.grip
    if grip is not None and args.grip_force is not None:
        grip = dataclasses.replace(grip, min_force=args.grip_force)
    extra = {}
    if rehearsal is not None:
        checked = rehearse(plan_for, simulated(scenario, config, robot, grip, true_robot=truth), args.seed, rehearsal,
                           workers=default_workers())
        if not checked.passed:
            raise HidexError(f"rehearsal: {checked.describe()}; nothing was executed")
        plan = checked.plan
        extra["rehearsal"] = {**checked.to_json(), "summary": checked.describe()}
    else:
        plan = plan_for(args.seed)
        if isinstance(plan, str):
            print(f"error: no plan for {scenario.name}: {plan}", file=sys.stderr)
            return EXIT_FAULT
    source = str(args.plan) if args.plan is not None else f"the plan for {scenario.name} (seed {args.seed})"
    try:
        prepared = prepare_plan(plan, scenario, robot, config, Scene.from_scenario(scenario), grip, source)
    except PlanRefused as refused:  # every problem on its own line
        for line in refused.lines:
            print(f"error: {line}", file=sys.stderr)
        return EXIT_BAD_INPUT
    warn(prepared.warnings)
    log_path = args.log or Path("runs") / f"{args.robot}-{scenario.name}-{time.strftime('%Y%m%d-%H%M%S')}.mcap"
    with RunLog(log_path, config.control_rate_hz, config.log_decimation, prepared.joint_names) as log:
        log.info({"scenario": scenario.name, "robot": args.robot, "mode": "hardware" if args.hardware else "sim",
                  "config_source": config.source, **prepared.info()})
        timeline, step_times = prepared.timeline()
        log.plan(plan, scenario, timeline, step_times, prepared.fingertips.points)
        bar = ProgressBar(f"hidex-run {args.robot}", prepared.trajectory.duration, enabled=not args.json)
        listeners = [log, ProgressListener(bar)]
        with Interrupt(repeat="ignore") as stop:  # SIGINT/SIGTERM: a controlled stop
            if physics:
                from hidex.sim.simulation import simulate

                run_ = simulate(prepared, scenario, config, robot, true_robot=truth, listeners=listeners,
                                injection=injection, stop=stop, plan=plan)
                report, outcome = run_.report, run_.outcome
            else:
                report, outcome, run_ = _execute(prepared, config, listeners, injection, stop, args.hardware), None, None
    if run_ is not None:
        extra["physics"] = {**outcome.to_json(), "real_time_factor": run_.real_time_factor,
                            "physics_hz": run_.physics_hz, "grip": None if grip is None else dataclasses.asdict(grip)}
        if args.render is not None or args.video is not None:
            from hidex.sim.render import run_keyframes, write_keyframes, write_video

            if args.render is not None:
                write_keyframes(args.render, scenario, truth, run_keyframes(run_.recording, prepared))
            if args.video is not None:
                write_video(args.video, scenario, truth, run_.recording)
        if args.trials:
            rows = run_trials(prepared, plan, scenario, config, robot, draws(spread, args.trials, args.trial_seed),
                              true_robot=truth, workers=default_workers())
            extra["robustness"] = summary(rows, spread, args.trial_seed)
    return _output(report, outcome, prepared, log_path, args.json, extra)


def _scenario_and_planner(args: argparse.Namespace) -> tuple[Scenario, PlanFor]:
    """The scenario, and where plans come from: ``--plan``'s file whatever the seed, else the planner
    (seed → a plan, or why there is none)."""
    if args.plan is not None:
        plan, scenario = load_plan(args.plan, args.scenario, args.assets)
        return scenario, lambda seed: plan
    if args.scenario is None:
        raise HidexError("give a SCENARIO to plan, or --plan PLAN.json")
    scenario = load(args.scenario, assets=args.assets)
    return scenario, planner(scenario, args.time_limit)


def _execute(prepared: PreparedRun, config: RobotConfig, listeners: list[Listener], injection: Injection | None,
             stop: StopRequest, hardware: bool) -> RunReport:
    """A run without physics: on the real robot, or against the protocol peers alone (``--no-physics``)."""
    joints = prepared.trajectory.positions.shape[1]
    if hardware:
        return execute(prepared, driver.open_driver(config, joints), listeners, injection, config=config, stop=stop)
    from hidex.sim.peers.harness import simulated_device

    traj, limits = prepared.trajectory, prepared.limits
    injection = injection and injection.aimed(traj.positions, traj.rate_hz)
    with simulated_device(config, limits.lower, limits.upper, traj.positions[0], injection, traj.duration) as peer:
        device = driver.open_driver(config, joints, link=peer.link, **peer.driver_options)
        return execute(prepared, device, listeners, injection, config=config, stop=stop)


def _tracking(report: RunReport) -> str:
    error = report.max_joint_tracking_error
    return "not measured" if error is None else f"{error:.3g} {JOINT_UNITS.get(report.robot, '')}".rstrip()


def _output(report: RunReport, outcome: PhysicsOutcome | None, prepared: PreparedRun, log_path: Path, as_json: bool,
            extra: dict) -> int:
    """The report (with the simulated outcome's fields when there is one), printed; the exit code."""
    out = {**report.to_json(), **(outcome.report_fields() if outcome is not None else {}), **extra}
    out["log"] = str(log_path)
    out["path_deviation_m"] = prepared.retiming.max_deviation_m
    out["retiming_s"] = prepared.retiming.compute_s
    out["bus_load_worst"] = prepared.link_load.worst
    out["warnings"] = list(prepared.warnings)
    if as_json:
        print(json.dumps(out, default=lambda o: dataclasses.asdict(o) if dataclasses.is_dataclass(o) else str(o)))
    else:
        status = "completed" if report.fault is None else f"stopped: {report.fault}: {report.message}"
        print(f"{report.robot}: {status}")
        print(f"  played {report.duration_s:.3f} of {report.planned_duration_s:.3f} s at {report.control_rate_hz:g} Hz, "
              f"{report.frames_sent} frames, {report.deadline_misses} deadline misses, "
              f"max tracking error {_tracking(report)}")
        if "physics" in extra:
            ph = extra["physics"]
            verdict = "reached the goal" if ph["reached_goal"] else f"missed the goal ({ph['failure']})"
            print(f"  object {verdict}: {_distance_to_goal(ph)}; physics {ph['real_time_factor'] or 0:.2f}× real time")
        if "rehearsal" in extra:
            print(f"  rehearsed: {extra['rehearsal']['summary']}")
        if "robustness" in extra:
            rb = extra["robustness"]
            low, high = rb["interval"]
            print(f"  perturbed worlds (friction ±{rb['spread']['friction']:.0%}, mass ±{rb['spread']['mass']:.0%}): "
                  f"{rb['reached']} of {rb['runs']} reached the goal (95 % interval {low:.0%}–{high:.0%})")
        print(f"  log: {log_path}")
    if report.fault is not None:
        if not as_json:
            print(f"error: {report.fault}: {report.message}", file=sys.stderr)
        return EXIT_INTERRUPTED if report.fault == INTERRUPTED else EXIT_FAULT
    physics = extra.get("physics")
    if physics is not None and not physics["reached_goal"]:  # the stream completed, the task was not done
        if not as_json:
            print(f"error: object missed the goal ({physics['failure']}): {_distance_to_goal(physics)}", file=sys.stderr)
        return EXIT_FAULT
    return 0


def _distance_to_goal(ph: dict) -> str:
    return (f"{1000 * ph['object_final_position_error']:.1f} mm, {ph['object_final_rotation_error_rad']:.3f} rad from "
            f"it (metric {ph['goal_metric']:.3f}, tolerance {ph['goal_tolerance']:g})")


def main(argv: Sequence[str] | None = None) -> int:
    return run_cli(build_parser(), run, argv)


if __name__ == "__main__":
    sys.exit(main())
