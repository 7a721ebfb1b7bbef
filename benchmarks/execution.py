"""Execution-stack benchmark: retiming cost, host loop jitter, device queue depth, link load.

    python benchmarks/execution.py [--reference-folders DIR] [--seed N] [--repeat N] [--json]

The DDHand is measured on the shipped DDHand scenarios: each is planned with ``--seed``
(default 0), its plan turned into fingertip and joint waypoints as ``hidex-run`` does, and the
result retimed and streamed through the simulated drive. With ``--reference-folders DIR`` (a copy
of the reference release's ``data`` folder) the reference's saved DDHand plans are used
instead (their output.csv linkage end points → the DDHand model's joints). The delta array is
measured on a smooth 6-robot carriage path through the simulated modules on a pty.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

import numpy as np

from hidex.hardware.config import default_config
from hidex.hardware.driver import link_load, open_driver
from hidex.hardware.executor import Spread, execute
from hidex.hardware.fingertips import fingertip_path
from hidex.hardware.preflight import joint_waypoints
from hidex.hardware.prepare import PreparedRun
from hidex.hardware.retiming import KinematicLimits, retime
from hidex.robots import make_robot
from hidex.scenario import list_scenarios, load
from hidex.scene import Scene
from hidex.search import plan_scenario
from hidex.sim.peers.harness import simulated_device

REFERENCE_TASKS = ("ddhand_flip_pinch", "ddhand_occluded_grasp", "ddhand_peg_in_hole_side", "ddhand_peg_in_hole_upward",
                   "ddhand_push_reorient")


def reference_joints(data: Path, task: str, robot) -> np.ndarray:
    ends = np.loadtxt(data / "ddhand_tasks" / task / "output.csv", delimiter=",", usecols=(0, 1, 2, 3))
    ik = robot.joints_from_end_points(ends)
    if not ik.ok.all():
        raise SystemExit(f"{task}: reference end points outside the model's limits: {ik.reasons[int(np.argmin(ik.ok))]}")
    return ik.joints


def planned_joints(name: str, seed: int, grip):
    """Joint waypoints of a shipped DDHand scenario's plan as ``hidex-run`` executes it (held fingers
    gripping), and the scenario's robot model."""
    scenario = load(name)
    result = plan_scenario(scenario, seed=seed)
    if not result.solved:
        raise SystemExit(f"{name}: no plan with seed {seed}: {result.failure}")
    robot = make_robot(scenario)
    path = fingertip_path(result.plan, robot, Scene.from_scenario(scenario), grip, scenario.friction.robot)
    return joint_waypoints(path, robot), robot


def ddhand_paths(data: Path | None, seed: int, grip) -> dict:
    """(joint waypoints, robot model) per plan: the shipped DDHand scenarios planned with ``seed``,
    or the reference's saved plans."""
    if data is not None:
        robot = make_robot(load("occluded_grasp"))  # end points are hand-frame: any DDHand scenario's model
        return {task: (reference_joints(data, task, robot), robot) for task in REFERENCE_TASKS}
    names = [info.name for info in list_scenarios() if info.robot == "ddhand"]
    return {name: planned_joints(name, seed, grip) for name in names}


def _prepared(traj, limits: KinematicLimits, cfg) -> PreparedRun:
    """A retimed trajectory as ``execute`` takes it (the checks of ``prepare_joint_path`` are not measured here)."""
    return PreparedRun(traj, limits, None, (), None, None, config=cfg)


def bench_ddhand(data: Path | None, seed: int, repeat: int) -> dict:
    cfg = default_config("ddhand")
    lower, upper = make_robot(load("occluded_grasp")).joint_limits()  # the same for every DDHand scenario
    limits = KinematicLimits.build(lower, upper, cfg.limits)
    out = {}
    for task, (q, model) in ddhand_paths(data, seed, cfg.grip).items():
        costs = []
        for _ in range(repeat):
            traj, report = retime(q, limits, cfg.control_rate_hz, model, cfg.safety.path_deviation_bound_m)
            costs.append(report.compute_s)
        with simulated_device(cfg, lower, upper, traj.positions[0], None, traj.duration) as sim:
            run = execute(_prepared(traj, limits, cfg), open_driver(cfg, link=sim.link, **sim.driver_options))
        out[task] = {
            "waypoints": len(q), "samples": len(traj.positions), "duration_s": traj.duration,
            "retiming_s": Spread.of(costs), "max_deviation_mm": report.max_deviation_m * 1e3,
            "subdivisions": report.subdivisions, "rest_waypoints": report.rest_waypoints,
            "fault": run.fault, "deadline_misses": run.deadline_misses, "frames_sent": run.frames_sent,
            "wall_time_s": run.wall_time_s, "device_s_per_wall_s": run.duration_s / run.wall_time_s,
            "host_loop_interval_s": run.host_loop_interval_s, "queue_level": run.queue_level,
            "queue_slack_s": run.queue_slack_s, "host_stalls_over_slack": run.host_stalls_over_slack,
        }
    load_ = link_load(cfg, 4)
    return {"bus_load": {"nominal": load_.nominal, "worst": load_.worst, "streams": load_.lines}, "tasks": out}


def bench_delta(repeat: int) -> dict:
    cfg = default_config("delta_array")
    rng = np.random.default_rng(0)
    joints = 18
    s = np.linspace(0, 1, 40)[:, None]
    phase = rng.uniform(0, 2 * np.pi, joints)
    q = 0.05 + 0.015 * np.sin(4 * np.pi * s + phase)
    limits = KinematicLimits.build(np.full(joints, 0.005), np.full(joints, 0.0985), cfg.limits)
    costs = []
    for _ in range(repeat):
        traj, report = retime(q, limits, cfg.control_rate_hz)
        costs.append(report.compute_s)
    with simulated_device(cfg, limits.lower, limits.upper, traj.positions[0], None, traj.duration) as sim:
        run = execute(_prepared(traj, limits, cfg), open_driver(cfg, joints, link=sim.link, **sim.driver_options))
    load_ = link_load(cfg, joints)
    return {"samples": len(traj.positions), "duration_s": traj.duration, "retiming_s": Spread.of(costs),
            "fault": run.fault, "deadline_misses": run.deadline_misses, "frames_sent": run.frames_sent,
            "wall_time_s": run.wall_time_s, "host_loop_interval_s": run.host_loop_interval_s,
            "queue_level_ticks": run.queue_level, "queue_slack_s": run.queue_slack_s,
            "host_stalls_over_slack": run.host_stalls_over_slack,
            "line_load": {"worst": load_.worst, "streams": load_.lines}}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python benchmarks/execution.py", description=__doc__.splitlines()[0])
    p.add_argument("--reference-folders", type=Path, metavar="DIR", default=None,
                   help="the reference release's data folder: time its saved DDHand plans instead of ours")
    p.add_argument("--seed", type=int, default=0, help="planner seed of the shipped DDHand scenarios (default 0)")
    p.add_argument("--repeat", type=int, default=5, help="retiming repetitions per plan")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    started = time.perf_counter()
    result = {"ddhand": bench_ddhand(args.reference_folders, args.seed, args.repeat), "delta_array": bench_delta(args.repeat)}
    result["bench_wall_s"] = time.perf_counter() - started
    text = json.dumps(result, indent=None if args.json else 1,
                      default=lambda o: dataclasses.asdict(o) if dataclasses.is_dataclass(o) else o)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
