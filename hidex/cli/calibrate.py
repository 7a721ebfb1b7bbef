"""``hidex-calibrate``: measure a rig's joint zeros and frames, check them, write the rig file.

    hidex-calibrate joint-zeros      --rig RIG.yaml --out NEW.yaml [--jig JIG.csv]        # DDHand
    hidex-calibrate carriage-offsets --rig RIG.yaml --out NEW.yaml [--jig JIG.csv]        # delta array
    hidex-calibrate record --rig RIG.yaml --out SESSION.csv [--poses N | --plan PLAN.json]
    hidex-calibrate frames --rig RIG.yaml --session SESSION.csv --measured POINTS.csv --out NEW.yaml
    hidex-calibrate verify --rig RIG.yaml --session SESSION.csv --measured POINTS.csv [--out NEW.yaml]
    hidex-calibrate simulate --rig RIG.yaml --sim TRUTH.yaml --plan PLAN.json              # what miscalibration does
    hidex-calibrate perturb --rig RIG.yaml --out TRUTH.yaml [--seed N]                    # a mock's truth

Device steps use the rig file's link, or with ``--sim TRUTH.yaml`` mock devices whose true
encoders and frames are TRUTH.yaml. Exit codes: 0 done and within the tolerance (1 mm DDHand,
2 cm delta array); 1 residuals over the tolerance (nothing written); 2 bad input.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from hidex.calibration.adapter import calibrated_robot
from hidex.calibration.effect import execution_error
from hidex.calibration.estimate import Residuals, estimate_frames, estimate_joint_zeros, verification_residuals
from hidex.calibration.fitting import CalibrationFailed, MeasurementError, check_residuals
from hidex.calibration.kinematics import RobotKinematics, rig_kinematics
from hidex.calibration.mock import MockRig, mock_rig, sim_config
from hidex.calibration.perturb import perturbed
from hidex.calibration.points import read_points, read_session, write_points, write_session
from hidex.calibration.poses import jig_poses, measurement_poses
from hidex.calibration.procedures import hardware_driver, jig_readings, record_session
from hidex.hardware.rig_model import ProcedureRecord
from hidex.calibration.rig_write import now_iso, read_document, write_rig
from hidex.cli.common import load_plan, run_cli
from hidex.cli.interrupt import Interrupt
from hidex.errors import HidexError
from hidex.hardware.config import RobotConfig, load_rig
from hidex.hardware.driver import Driver
from hidex.plan import Plan
from hidex.scenario import Scenario

JOINT_PROCEDURES = {"joint-zeros": "ddhand", "carriage-offsets": "delta_array"}


# ---- arguments -------------------------------------------------------------------------------

def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="hidex-calibrate", description="Calibrate a DDHand or delta-array rig.")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def command(name: str, help_text: str, out: str | None) -> argparse.ArgumentParser:
        c = sub.add_parser(name, help=help_text, description=help_text)
        c.add_argument("--rig", type=Path, required=True, metavar="RIG.yaml", help="the rig file to start from")
        if out:
            c.add_argument("--out", type=Path, required=out == "required", metavar="FILE", help="where to write")
        c.add_argument("--robots", type=int, metavar="N", help="delta robots, when the rig does not say")
        c.add_argument("--json", action="store_true", help="print one JSON object")
        return c

    def device_options(c: argparse.ArgumentParser) -> None:
        c.add_argument("--readings", type=int, default=8, metavar="N", help="readings averaged per pose (default 8)")
        c.add_argument("--sim", type=Path, metavar="TRUTH.yaml", help="mock devices whose truth is this rig file")
        c.add_argument("--encoder-noise", type=float, default=0.0, metavar="X",
                       help="--sim: encoder noise per reading (rad or m, standard deviation)")
        c.add_argument("--seed", type=int, default=0, help="--sim: seed of the simulated noise")

    for name, kind in JOINT_PROCEDURES.items():
        what = "DDHand joint zeros" if kind == "ddhand" else "delta carriage offsets"
        c = command(name, f"{what}: the fingertips seated at known jig poses, encoder readings fitted", "required")
        c.add_argument("--jig", type=Path, metavar="JIG.csv", help="jig poses, robot frame (default: built in)")
        device_options(c)
    c = command("record", "move through measurement poses, record the joint readings (a session)", "required")
    c.add_argument("--poses", type=int, default=6, metavar="N", help="measurement poses (default 6)")
    c.add_argument("--plan", type=Path, metavar="PLAN.json", help="instead: the plan's start pose (a start-pose check)")
    c.add_argument("--scenario", metavar="SCENARIO", help="with --plan: the plan's scenario (default: named in the plan)")
    c.add_argument("--dwell", type=float, metavar="S", help="hardware: wait S seconds per pose instead of asking")
    device_options(c)
    c.add_argument("--measured-out", type=Path, metavar="POINTS.csv", help="--sim: where the simulated tracker writes")
    c.add_argument("--tracker-noise", type=float, default=0.0, metavar="M", help="--sim: tracker noise (m, per axis)")
    c.add_argument("--tracker-outliers", type=int, default=0, metavar="N", help="--sim: gross tracker errors to add")
    for name, help_text, out in (("frames", "fit the hand pose or the delta base frames to measured fingertips",
                                  "required"),
                                 ("verify", "residual per measured point against the rig as it is", "optional")):
        c = command(name, help_text, out)
        c.add_argument("--session", type=Path, required=True, metavar="SESSION.csv")
        c.add_argument("--measured", type=Path, required=True, metavar="POINTS.csv")
        if name == "frames":
            c.add_argument("--outlier-threshold", type=float, metavar="M", help="reject points beyond this (m)")
    c = command("simulate", "stream a plan with this rig to mock devices whose truth is --sim: fingertip errors",
                None)
    c.add_argument("--plan", type=Path, required=True, metavar="PLAN.json")
    c.add_argument("--scenario", metavar="SCENARIO", help="the plan's scenario (default: named in the plan)")
    c.add_argument("--sim", type=Path, required=True, metavar="TRUTH.yaml", help="the rig as it really is")
    c = command("perturb", "a randomly miscalibrated copy of the rig: the truth of a mock rig", "required")
    c.add_argument("--seed", type=int, default=0)
    c.add_argument("--joint-offset", type=float, metavar="X", help="offset std (default 0.03 rad / 2 mm)")
    c.add_argument("--shift", type=float, metavar="M", help="frame translation std (default 3 mm / 1 mm)")
    c.add_argument("--tilt", type=float, default=0.01, metavar="RAD", help="frame rotation std (default 0.01 rad)")
    return p


# ---- shared steps ----------------------------------------------------------------------------

def _load(args: argparse.Namespace, kind: str | None = None) -> tuple[RobotConfig, RobotKinematics, dict]:
    config = load_rig(args.rig)
    if kind is not None and config.kind != kind:
        other = next(name for name, k in JOINT_PROCEDURES.items() if k == config.kind)
        raise HidexError(f"{args.rig}: a {config.kind} rig; {args.command} calibrates a {kind} (use {other})")
    kin = rig_kinematics(config.calibration, args.robots)
    return config, kin, read_document(args.rig)


@contextmanager
def _device(args: argparse.Namespace, config: RobotConfig,
            kin: RobotKinematics) -> Iterator[tuple[Driver, MockRig | None, RobotConfig]]:
    """The driver (and the mock with ``--sim``) and the config to stream with."""
    if args.sim is None:
        yield hardware_driver(config, len(kin.joint_names)), None, config
        return
    truth = load_rig(args.sim, config.kind).calibration
    config = sim_config(config)
    with mock_rig(config, truth, kin.fingers, args.encoder_noise, np.random.default_rng(args.seed)) as mock:
        yield mock.driver, mock, config


def _ask(message: str) -> None:
    if not sys.stdin.isatty():
        raise HidexError(f"{message}: needs an operator at a terminal (or --sim / --dwell)")
    input(f"{message}, then press Enter ")


def _record(method: str, residuals: Residuals, tolerance: float) -> ProcedureRecord:
    inliers = residuals.inlier_values
    return ProcedureRecord(now_iso(), method, len(residuals.values), float(np.sqrt(np.mean(inliers ** 2))),
                           float(inliers.max()), tolerance, tuple(float(r) for r in residuals.values),
                           residuals.outliers)


def _report(args: argparse.Namespace, procedure: str, residuals: Residuals, tolerance: float,
            extra: dict, write: Callable[[], None] | None) -> int:
    """Write when within the tolerance, print the per-point residuals, fail over the tolerance."""
    inliers = residuals.inlier_values
    passed = bool(inliers.max() <= tolerance)
    if passed and write is not None:
        write()
    out = {"procedure": procedure, "passed": passed, "tolerance_m": tolerance, "points": len(residuals.values),
           "rms_m": float(np.sqrt(np.mean(inliers ** 2))), "max_m": float(inliers.max()),
           "residuals": [{"point": label, "residual_m": float(r), "outlier": i in residuals.outliers}
                         for i, (label, r) in enumerate(zip(residuals.labels, residuals.values))], **extra}
    if args.json:
        print(json.dumps(out))
    else:
        print(f"{procedure}: {out['points']} points, rms {out['rms_m'] * 1e3:.3f} mm, max {out['max_m'] * 1e3:.3f} mm "
              f"(tolerance {tolerance * 1e3:g} mm){'' if passed else ': FAILED'}")
        for item in out["residuals"]:
            flag = "  outlier (rejected)" if item["outlier"] else ""
            print(f"  {item['point']:<22} {item['residual_m'] * 1e3:9.3f} mm{flag}")
        if passed and write is not None:
            print(f"wrote {args.out}")
    check_residuals(inliers, tolerance, procedure,
                    [label for i, label in enumerate(residuals.labels) if i not in residuals.outliers])
    return 0


# ---- commands --------------------------------------------------------------------------------

def _read_jig(path: Path, kin: RobotKinematics) -> np.ndarray:
    points = read_points(path)
    poses = sorted(set(points.point.tolist()))
    jig = np.full((len(poses), kin.fingers, 3), np.nan)
    for k, p in enumerate(poses):
        for f in range(kin.fingers):
            xyz = points.lookup(p, f + 1)
            if xyz is None:
                raise MeasurementError(f"{path}: jig pose {p} has no position for finger {f + 1}")
            jig[k, f] = xyz
    return jig


def joint_zeros(args: argparse.Namespace) -> int:
    kind = JOINT_PROCEDURES[args.command]
    config, kin, document = _load(args, kind)
    jig = _read_jig(args.jig, kin) if args.jig else jig_poses(kin)
    model, ok = kin.local_ik(jig)
    if not ok.all():
        raise MeasurementError(f"jig pose {int(np.argmin(ok.all(axis=1)))} is outside the rig's reach or joint limits")
    with _device(args, config, kin) as (driver, mock, _):
        if mock is not None:
            true_model = mock.truth.local_ik(jig)[0]
            seat = lambda k: mock.seat(true_model[k])  # noqa: E731 - the simulated jig
        else:
            seat = lambda k: _ask(f"seat the fingertips in jig pose {k} ({jig[k].round(4).tolist()} m, robot frame)")  # noqa: E731
        readings = jig_readings(driver, len(jig), args.readings, seat)
    joint_map, residuals = estimate_joint_zeros(kin, model, readings)
    measured = "all" if kin.min_spread <= np.ptp(model, axis=0).min() else "some"
    method = f"jig, {len(jig)} poses x {args.readings} readings, signs measured for {measured} joints"
    tolerance = kin.calibration.tolerance_m
    record = _record(method, residuals, tolerance)
    calibrated = dataclasses.replace(kin.calibration, joints=joint_map,
                                     records={**kin.calibration.records, "joint_zeros": record})
    extra = {"sign": joint_map.sign.tolist(), "zero_offset": joint_map.zero_offset.tolist(), "out": str(args.out)}
    return _report(args, args.command, residuals, tolerance, extra, lambda: write_rig(args.out, document, calibrated))


def _plan(args: argparse.Namespace) -> tuple[Plan, Scenario]:
    return load_plan(args.plan, args.scenario)


def _plan_start_targets(args: argparse.Namespace, kin: RobotKinematics) -> np.ndarray:
    plan, scenario = _plan(args)
    robot = calibrated_robot(scenario, kin.calibration)
    first = plan.steps[0]
    points = np.array([f.point if f is not None else [np.nan] * 3 for f in first.fingers], dtype=float)
    normals = np.array([f.normal if f is not None else [0.0] * 3 for f in first.fingers], dtype=float)
    tips = robot.fingertip_positions(first.pose, points, normals) * robot.metres_per_unit
    ik = robot.inverse_kinematics(tips[None])
    if not ik.ok[0]:
        raise HidexError(f"{args.plan}: the start pose is unreachable on this rig: {ik.reasons[0]}")
    return ik.joints


def _tracker_outliers(xyz: np.ndarray, count: int, size: float, rng: np.random.Generator) -> np.ndarray:
    if count > len(xyz):
        raise HidexError(f"--tracker-outliers: {count} outliers among {len(xyz)} measured points")
    out = xyz.copy()
    direction = rng.normal(size=(count, 3))
    out[rng.choice(len(xyz), count, replace=False)] += size * direction / np.linalg.norm(direction, axis=1)[:, None]
    return out


def record(args: argparse.Namespace) -> int:
    config, kin, _ = _load(args)
    if args.sim is not None and args.measured_out is None:
        raise HidexError("--sim: name the simulated tracker's output with --measured-out POINTS.csv")
    if args.plan is not None:
        targets = _plan_start_targets(args, kin)
    else:
        model, _ = kin.local_ik(measurement_poses(kin, args.poses))
        targets = kin.joint_map.to_drive(model)
    rng = np.random.default_rng(args.seed + 1)  # the tracker's noise, independent of the encoders'
    tracked: list[np.ndarray] = []
    with _device(args, config, kin) as (driver, mock, stream_config):
        if mock is not None:
            at_pose = lambda k: tracked.append(mock.track(args.tracker_noise, rng))  # noqa: E731
        elif args.dwell is not None:
            at_pose = lambda k: time.sleep(args.dwell)  # noqa: E731
        else:
            at_pose = lambda k: _ask(f"pose {k}: measure every fingertip (point {k})")  # noqa: E731
        with Interrupt(repeat="ignore") as stop:  # SIGINT/SIGTERM during a move: a controlled stop
            session = record_session(driver, stream_config, kin, targets, args.readings, at_pose, stop)
    write_session(args.out, session, f"hidex-calibrate record {now_iso()} rig {args.rig}")
    out = {"procedure": "record", "poses": len(targets), "session": str(args.out)}
    if mock is not None:
        xyz = np.concatenate(tracked)
        xyz = _tracker_outliers(xyz, args.tracker_outliers, 10 * kin.calibration.tolerance_m, rng)
        points = np.repeat(np.arange(len(targets)), kin.fingers)
        fingers = np.tile(np.arange(1, kin.fingers + 1), len(targets))
        write_points(args.measured_out, points, fingers, xyz, f"simulated tracker, truth {args.sim}")
        out["measured"] = str(args.measured_out)
    print(json.dumps(out) if args.json else f"recorded {len(targets)} poses to {args.out}")
    return 0


def frames(args: argparse.Namespace) -> int:
    config, kin, document = _load(args)
    session = read_session(args.session, tuple(kin.joint_names))
    measured = read_points(args.measured)
    tolerance = kin.calibration.tolerance_m
    calibrated, residuals = estimate_frames(kin, session, measured, tolerance, args.outlier_threshold)
    method = (f"Kabsch on {len(residuals.values)} tracked fingertips ({args.measured.name}), "
              f"{len(residuals.outliers)} outliers rejected")
    calibrated = dataclasses.replace(calibrated, records={**calibrated.records,
                                                          "frames": _record(method, residuals, tolerance)})
    if kin.kind == "ddhand":
        extra = {"hand_pose": calibrated.hand.pose.tolist()}
    else:
        extra = {"base_poses": calibrated.deltas.base_poses.tolist()}
    extra["out"] = str(args.out)
    return _report(args, "frames", residuals, tolerance, extra, lambda: write_rig(args.out, document, calibrated))


def verify(args: argparse.Namespace) -> int:
    config, kin, document = _load(args)
    session = read_session(args.session, tuple(kin.joint_names))
    residuals = verification_residuals(kin, session, read_points(args.measured))
    tolerance = kin.calibration.tolerance_m
    write = None
    if args.out is not None:
        method = f"{len(residuals.values)} tracked fingertips ({args.measured.name}) against the rig"
        c = kin.calibration
        checked = dataclasses.replace(c, records={**c.records,
                                                  "verification": _record(method, residuals, tolerance)})
        write = lambda: write_rig(args.out, document, checked)  # noqa: E731
    return _report(args, "verify", residuals, tolerance, {}, write)


def simulate(args: argparse.Namespace) -> int:
    config, kin, _ = _load(args)
    plan, scenario = _plan(args)
    truth = load_rig(args.sim, config.kind).calibration
    result = execution_error(plan, scenario, config, kin.calibration, truth)
    out = {"procedure": "simulate", "start_error_m": result.start_error_m, "max_error_m": result.max_error_m,
           "median_error_m": result.median_error_m, "feedback_samples": result.feedback_samples,
           "tolerance_m": result.tolerance_m, "within_tolerance": result.within_tolerance,
           "fault": result.report.fault}
    if args.json:
        print(json.dumps(out))
    else:
        print(f"{scenario.name} on {args.rig} (truth {args.sim}): fingertip error at the start "
              f"{result.start_error_m * 1e3:.3f} mm, median {result.median_error_m * 1e3:.3f} mm, max "
              f"{result.max_error_m * 1e3:.3f} mm over {result.feedback_samples} feedback samples "
              f"(tolerance {result.tolerance_m * 1e3:g} mm)")
    if result.report.fault is not None:
        raise CalibrationFailed(f"the simulated run stopped: {result.report.fault}: {result.report.message}")
    if not result.within_tolerance:
        raise CalibrationFailed(f"{args.rig} misplaces the fingertips by up to {result.max_error_m * 1e3:.3f} mm "
                                f"on the rig {args.sim} (tolerance {result.tolerance_m * 1e3:g} mm)")
    return 0


def perturb(args: argparse.Namespace) -> int:
    config, kin, document = _load(args)
    truth = perturbed(kin, np.random.default_rng(args.seed), args.joint_offset, args.shift, args.tilt)
    write_rig(args.out, document, truth)
    print(json.dumps({"procedure": "perturb", "out": str(args.out)}) if args.json else f"wrote {args.out}")
    return 0


COMMANDS = {"joint-zeros": joint_zeros, "carriage-offsets": joint_zeros, "record": record, "frames": frames,
            "verify": verify, "simulate": simulate, "perturb": perturb}


def run(args: argparse.Namespace) -> int:
    try:
        return COMMANDS[args.command](args)
    except CalibrationFailed as failure:
        print(f"error: calibration failed: {failure}", file=sys.stderr)
        return failure.exit_code


def main(argv: Sequence[str] | None = None) -> int:
    return run_cli(build_parser(), run, argv)


if __name__ == "__main__":
    sys.exit(main())
