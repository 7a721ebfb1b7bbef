"""Recovered-versus-true errors of the procedures on mock rigs: ``python benchmarks/calibration.py [SEEDS]``.

Per seed and robot: hide a perturbed truth (``perturb`` defaults) in the mock devices, run the
jig procedure and a measurement session through the drivers, fit, and compare with the truth:
joint-offset error, the fitted frames' fingertip error over a fresh set of poses (where the
rig puts the fingertips versus where they are), and the wall time of each step. Noise: encoder
2e-4 rad / 2e-5 m per reading, tracker 5e-5 m / 5e-4 m per axis, one gross tracker outlier.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

import hidex.calibration
from hidex.calibration.estimate import estimate_frames, estimate_joint_zeros
from hidex.calibration.kinematics import readings_to_world, rig_kinematics, world_points
from hidex.calibration.mock import mock_rig, sim_config
from hidex.calibration.perturb import perturbed
from hidex.calibration.points import MeasuredPoints
from hidex.calibration.poses import jig_poses, measurement_poses
from hidex.calibration.procedures import jig_readings, record_session
from hidex.hardware.config import JOINT_UNITS, default_config, load_rig
from hidex.hardware.rig_model import RigCalibration

RIGS = str(Path(hidex.calibration.__file__).parent / "rigs")  # the shipped example rigs
NOISE = {"ddhand": (2e-4, 5e-5), "delta_array": (2e-5, 5e-4)}


def one(kind: str, seed: int) -> dict:
    nominal = load_rig(f"{RIGS}/{kind}.yaml").calibration
    robots = None if kind == "ddhand" else nominal.deltas.count
    truth = perturbed(rig_kinematics(nominal, robots), np.random.default_rng(seed))
    encoder_noise, tracker_noise = NOISE[kind]
    config = sim_config(default_config(kind))
    rng = np.random.default_rng(seed + 1000)
    kin = rig_kinematics(nominal, robots)
    true_kin = rig_kinematics(truth, robots)
    jig = jig_poses(kin)
    model = kin.local_ik(jig)[0]
    true_model = true_kin.local_ik(jig)[0]
    out: dict = {}
    with mock_rig(config, truth, robots, encoder_noise, rng) as mock:
        t = time.perf_counter()
        readings = jig_readings(mock.driver, len(jig), 8, lambda k: mock.seat(true_model[k]))
        joint_map, _ = estimate_joint_zeros(kin, model, readings)
        out["jig_s"] = time.perf_counter() - t
        out["offset_error"] = float(np.abs(joint_map.zero_offset - truth.joints.zero_offset).max())
        zeroed = dataclasses.replace(nominal, joints=joint_map)
        zkin = rig_kinematics(zeroed, robots)
        targets = zkin.joint_map.to_drive(zkin.local_ik(measurement_poses(zkin, 6))[0])
        tracked = []
        t = time.perf_counter()
        session = record_session(mock.driver, config, zkin, targets, 4, lambda k: tracked.append(mock.track(tracker_noise, rng)))
        out["record_s"] = time.perf_counter() - t
    xyz = np.concatenate(tracked)
    xyz[rng.integers(len(xyz))] += 10 * nominal.tolerance_m
    measured = MeasuredPoints(np.repeat(np.arange(len(targets)), zkin.fingers),
                              np.tile(np.arange(1, zkin.fingers + 1), len(targets)), xyz)
    t = time.perf_counter()
    calibrated, residuals = estimate_frames(zkin, session, measured, nominal.tolerance_m)
    out["fit_s"] = time.perf_counter() - t
    out["outliers"] = len(residuals.outliers)
    ckin = rig_kinematics(calibrated, robots)
    fresh = ckin.local_ik(measurement_poses(ckin, 9))[0]  # the rig's idea of the joints for fresh poses
    drive = ckin.joint_map.to_drive(fresh)
    physical = true_kin.joint_map.to_model(drive)
    true_tips = world_points(true_kin, true_kin.frame_poses(), true_kin.local_fk(physical))
    out["tip_error"] = float(np.linalg.norm(readings_to_world(ckin, drive) - true_tips, axis=2).max())
    before = rig_kinematics(dataclasses.replace(nominal), robots)
    out["tip_error_uncalibrated"] = float(np.linalg.norm(readings_to_world(before, drive) - true_tips, axis=2).max())
    return out


def summarise(values: list[float]) -> str:
    v = np.asarray(values)
    return f"median {np.median(v):.3g} [p10 {np.percentile(v, 10):.3g}, p90 {np.percentile(v, 90):.3g}, max {v.max():.3g}]"


def main(argv: list[str]) -> None:
    seeds = int(argv[0]) if argv else 10
    for kind in ("ddhand", "delta_array"):
        runs = [one(kind, s) for s in range(seeds)]
        unit = JOINT_UNITS[kind]
        print(f"{kind} ({seeds} seeds, tolerance {RigCalibration(kind).tolerance_m * 1e3:g} mm)")
        print(f"  joint offset error ({unit}):         {summarise([r['offset_error'] for r in runs])}")
        print(f"  fingertip error, calibrated (m):   {summarise([r['tip_error'] for r in runs])}")
        print(f"  fingertip error, nominal rig (m):  {summarise([r['tip_error_uncalibrated'] for r in runs])}")
        print(f"  outliers rejected (1 injected):    {summarise([r['outliers'] for r in runs])}")
        for step in ("jig_s", "record_s", "fit_s"):
            print(f"  {step:<33}  {summarise([r[step] for r in runs])}")


if __name__ == "__main__":
    main(sys.argv[1:])
