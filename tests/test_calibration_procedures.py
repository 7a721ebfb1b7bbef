"""The procedures against the mock peers: known encoder offsets and frames recovered through the drivers.

Bounds (see test_calibration_fitting.py for the reasoning): an offset averaged over N readings
of noise σ quantised to a step q (the wire's resolution: 1e-4 rad DDHand, 2 µm delta) has
standard deviation √(σ² + q²/12)/√N; a frame fitted to n tracked points of noise σ has its
centroid within 4.5 σ/√n and its rotation within 4.5 σ/√λ_min. Encoders are exact in the
frame tests, so only the tracker noise enters.
"""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from hidex.calibration.estimate import estimate_frames, estimate_joint_zeros
from hidex.calibration.fitting import apply_pose
from hidex.calibration.kinematics import rig_kinematics
from hidex.calibration.mock import mock_rig, sim_config
from hidex.calibration.points import MeasuredPoints
from hidex.calibration.poses import jig_poses, measurement_poses
from hidex.calibration.procedures import jig_readings, record_session
from hidex.hardware.rig_model import DeltaFrames, HandFrame, JointMap, RigCalibration
from hidex.hardware.config import default_config
from test_calibration_fitting import SIGMAS, rotation_bound

LSB = {"ddhand": 1e-4, "delta_array": 2e-6}


def ddhand_truth(joints: JointMap | None = None) -> RigCalibration:
    pose = np.concatenate(([0.0021, -0.0013, 0.1117], Rotation.from_rotvec([0.004, -0.006, 0.012]).as_quat()))
    return RigCalibration("ddhand", joints, HandFrame(pose))


def delta_truth(robots: int, joints: JointMap | None = None) -> RigCalibration:
    rng = np.random.default_rng(11)
    poses = [np.concatenate(([0.0433 * i + 0.0008, -0.0011, -0.0539], Rotation.from_rotvec(rng.normal(0, 0.01, 3)).as_quat()))
             for i in range(robots)]
    return RigCalibration("delta_array", joints, deltas=DeltaFrames(np.array(poses), 0.0))


@pytest.mark.parametrize("kind, sigma", [("ddhand", 2e-4), ("delta_array", 2e-5)])
def test_joint_zeros_and_signs_are_recovered_from_the_mock_within_the_noise_bound(kind, sigma):
    robots = None if kind == "ddhand" else 2
    joints = 4 if kind == "ddhand" else 6
    signs = np.array([1.0, -1.0, 1.0, 1.0]) if kind == "ddhand" else np.ones(joints)
    offsets = np.radians([2.0, -1.5, 0.7, 3.0]) if kind == "ddhand" else np.linspace(-0.002, 0.003, joints)
    if kind == "delta_array":
        signs[4], offsets[4] = -1.0, 0.1035  # a potentiometer wired the other way round
    true_map = JointMap(signs, offsets)
    truth = ddhand_truth(true_map) if kind == "ddhand" else delta_truth(2, true_map)
    nominal = RigCalibration(kind, None, truth.hand, truth.deltas)
    kin = rig_kinematics(nominal, robots)
    model, ok = kin.local_ik(jig_poses(kin))
    assert ok.all()
    readings = 8
    with mock_rig(sim_config(default_config(kind)), truth, robots, sigma, np.random.default_rng(1)) as mock:
        w = jig_readings(mock.driver, len(model), readings, lambda k: mock.seat(model[k]))
    joint_map, residuals = estimate_joint_zeros(kin, model, w)
    assert np.array_equal(joint_map.sign, signs)
    bound = SIGMAS * np.sqrt(sigma**2 + LSB[kind] ** 2 / 12) / np.sqrt(len(model) * readings)
    assert np.abs(joint_map.zero_offset - offsets).max() <= bound
    assert residuals.values.max() < 0.05 * truth.tolerance_m


@pytest.mark.parametrize("kind", ["ddhand", "delta_array"])
def test_frames_are_recovered_from_tracked_fingertips_within_the_noise_bound(kind):
    robots = None if kind == "ddhand" else 2
    truth = ddhand_truth() if kind == "ddhand" else delta_truth(2)
    believed = RigCalibration(kind)  # the frames are what we are after; joints are exact
    kin = rig_kinematics(believed, robots)
    poses = measurement_poses(kin, 6 if kind == "ddhand" else 4)
    model, ok = kin.local_ik(poses)
    sigma, rng = 1e-4, np.random.default_rng(5)
    tracked = []
    with mock_rig(sim_config(default_config(kind)), truth, robots, 0.0, np.random.default_rng(0)) as mock:
        session = record_session(mock.driver, sim_config(default_config(kind)), kin, model, 1,
                                 lambda k: tracked.append(mock.track(sigma, rng)))
    fingers = kin.fingers
    measured = MeasuredPoints(np.repeat(np.arange(len(model)), fingers), np.tile(np.arange(1, fingers + 1), len(model)),
                              np.concatenate(tracked))
    calibrated, residuals = estimate_frames(kin, session, measured, truth.tolerance_m)
    assert not residuals.outliers and residuals.values.max() < 5 * sigma
    true_frames, fitted = rig_kinematics(truth, robots).frame_poses(), rig_kinematics(calibrated, robots).frame_poses()
    quantisation = 0.08 * LSB[kind] if kind == "ddhand" else LSB[kind]  # reading resolution at the fingertip
    noise = np.hypot(sigma, quantisation)
    groups = [np.arange(len(model))] if kind == "ddhand" else [np.arange(len(model))] * fingers
    for f, _ in enumerate(groups):
        local = (poses[:, :, :] if kind == "ddhand" else poses[:, f : f + 1, :]).reshape(-1, 3)
        centroid = local.mean(axis=0)
        t_err = np.linalg.norm(apply_pose(fitted[f], centroid) - apply_pose(true_frames[f], centroid))
        angle = (Rotation.from_quat(fitted[f][3:]) * Rotation.from_quat(true_frames[f][3:]).inv()).magnitude()
        assert t_err <= SIGMAS * noise / np.sqrt(len(local))
        assert angle <= rotation_bound(local, noise)
