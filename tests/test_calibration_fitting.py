"""The fits on synthetic noisy data: known offsets and frames recovered within their noise bounds.

Bounds. Every estimate here is linear least squares (the rigid fit after linearising the
rotation), so its error is Gaussian with a covariance known from the design: an offset
averaged over N readings has σ/√N; a frame's translation at the points' centroid σ/√n per
axis and its rotation about axis a σ/√λ with λ the smallest eigenvalue of Σ(|p|²I − ppᵀ)
over the centred points. We assert 4.5 of those sigmas (per-axis values combined as the
length of a 3-vector: its 99.99 % quantile is 4.4 σ), so a correct fit fails with
probability below 1e-4 per check, while an estimator off by a fraction of the offsets fails.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from hidex.calibration.fitting import (
    CalibrationFailed,
    MeasurementError,
    apply_pose,
    check_residuals,
    fit_joint_map,
    fit_rigid,
)
from hidex.calibration.kinematics import rig_kinematics
from hidex.calibration.estimate import estimate_joint_zeros
from hidex.calibration.poses import jig_poses, measurement_poses
from hidex.hardware.rig_model import JointMap, RigCalibration

SIGMAS = 4.5
NAMES = ("j1", "j2", "j3", "j4")


def rotation_bound(local: np.ndarray, sigma: float) -> float:
    p = local - local.mean(axis=0)
    M = np.sum(np.einsum("ni,ni->n", p, p))[None, None] * np.eye(3) - p.T @ p
    return SIGMAS * sigma / np.sqrt(np.linalg.eigvalsh(M).min())


def random_pose(rng: np.random.Generator, shift: float) -> np.ndarray:
    return np.concatenate((rng.normal(0, shift, 3), Rotation.random(random_state=rng.integers(1 << 31)).as_quat()))


@pytest.mark.parametrize("seed", range(5))
def test_joint_offsets_and_signs_are_recovered_within_the_noise_bound(seed):
    rng = np.random.default_rng(seed)
    poses, readings, sigma = 4, 8, 2e-4
    model = rng.uniform(-1.5, 1.0, (poses, 4))
    sign, offset = np.array([1.0, -1.0, -1.0, 1.0]), rng.normal(0, 0.05, 4)
    w = (sign * model + offset)[:, None, :] + rng.normal(0, sigma, (poses, readings, 4))
    fit = fit_joint_map(model, w.mean(axis=1), np.ones(4), 0.05, NAMES)
    assert np.array_equal(fit.sign, sign) and fit.sign_measured.all()
    assert np.all(np.abs(fit.zero_offset - offset) <= SIGMAS * sigma / np.sqrt(poses * readings))


def test_a_joint_that_did_not_move_keeps_its_nominal_sign_and_still_gets_its_offset():
    model = np.array([[0.1, 0.5], [0.1, 0.9]])
    fit = fit_joint_map(model, model * [-1, 1] + [0.2, 0.3], np.array([-1.0, 1.0]), 0.05, ("a", "b"))
    assert list(fit.sign_measured) == [False, True] and np.allclose(fit.zero_offset, [0.2, 0.3])


def test_a_wrong_encoder_scale_is_not_taken_for_a_zero():
    model = np.array([[0.0], [0.5], [1.0]])
    with pytest.raises(MeasurementError, match="j1: readings change by 1.300 per model unit"):
        fit_joint_map(model, 1.3 * model, np.ones(1), 0.05, NAMES)
    with pytest.raises(MeasurementError, match="at one or more known poses"):
        fit_joint_map(np.zeros((0, 1)), np.zeros((0, 1)), np.ones(1), 0.05, NAMES)


@pytest.mark.parametrize("kind", ["ddhand", "delta_array"])
def test_jig_readings_give_back_the_joint_map_through_the_kinematics(kind):
    nominal = RigCalibration(kind)
    kin = rig_kinematics(nominal, None if kind == "ddhand" else 2)
    model, ok = kin.local_ik(jig_poses(kin))
    assert ok.all() and np.ptp(model, axis=0).min() >= kin.min_spread  # every sign is measurable
    truth = JointMap(np.where(np.arange(model.shape[1]) % 2, -1.0, 1.0), np.linspace(-0.01, 0.02, model.shape[1]))
    joint_map, residuals = estimate_joint_zeros(kin, model, truth.to_drive(model))
    assert np.array_equal(joint_map.sign, truth.sign) and np.allclose(joint_map.zero_offset, truth.zero_offset)
    assert residuals.values.max() < 1e-9


@pytest.mark.parametrize("seed", range(6))
def test_a_frame_is_recovered_within_the_noise_bound(seed):
    rng = np.random.default_rng(seed)
    sigma = 5e-5
    local = rng.uniform(-0.03, 0.03, (12, 3)) * [1, 0, 1] + [0, 0, -0.06]  # DDHand-like: coplanar, hand y = 0
    if seed % 2:
        local[:, 1] = rng.uniform(-0.02, 0.02, 12)  # delta-like: 3-D
    truth = random_pose(rng, 0.1)
    world = apply_pose(truth, local) + rng.normal(0, sigma, local.shape)
    fit = fit_rigid(local, world, floor=5e-5, what="test")
    centroid = local.mean(axis=0)
    assert np.linalg.norm(apply_pose(fit.pose, centroid) - apply_pose(truth, centroid)) <= SIGMAS * sigma / np.sqrt(12)
    angle = (Rotation.from_quat(fit.pose[3:]) * Rotation.from_quat(truth[3:]).inv()).magnitude()
    assert angle <= rotation_bound(local, sigma)


def test_gross_outliers_are_rejected_and_named():
    rng = np.random.default_rng(7)
    local = rng.uniform(-0.02, 0.02, (15, 3))
    truth = random_pose(rng, 0.05)
    world = apply_pose(truth, local) + rng.normal(0, 1e-4, local.shape)
    world[[3, 11]] += [[0.01, 0, 0], [0, -0.02, 0.005]]
    fit = fit_rigid(local, world, floor=5e-5, what="test")
    assert fit.outliers == (3, 11)
    assert np.allclose(fit.pose[:3], truth[:3], atol=5e-4)


def test_points_without_a_rigid_relation_fail_the_tolerance_or_the_outlier_budget():
    rng = np.random.default_rng(3)
    local = rng.uniform(-0.02, 0.02, (10, 3))
    fit = fit_rigid(local, rng.uniform(-0.02, 0.02, (10, 3)), floor=5e-5, what="hand frame")
    with pytest.raises(CalibrationFailed, match="exceeds the 1 mm tolerance"):
        check_residuals(fit.residuals[fit.inliers], 1e-3, "frames")
    world = apply_pose(random_pose(rng, 0.05), local)
    world[:5] += rng.normal(0, 0.02, (5, 3))  # half the points far off: no two thirds agree within 1 mm
    with pytest.raises(CalibrationFailed, match="more than a third of the 10 points"):
        fit_rigid(local, world, floor=5e-5, what="hand frame", threshold=1e-3)


@pytest.mark.parametrize(
    "local, words",
    [
        (np.array([[0, 0, 0], [0.01, 0, 0]], float), "2 measured points; a frame needs at least 3"),
        (np.array([[0, 0, 0], [0.01, 0, 0], [0.02, 0, 0], [0.05, 0, 0]], float), "lie on one line"),
        (np.array([[0, 0, 0], [0.01, 1e-5, 0], [0.02, 0, 0], [0.05, 0, 2e-5]], float), "lie on one line"),
        (np.zeros((5, 3)), "lie on one line"),
    ],
)
def test_degenerate_measurement_sets_are_refused(local, words):
    with pytest.raises(MeasurementError, match=words):
        fit_rigid(local, local + 1.0, floor=5e-5, what="delta robot 2")


def test_residuals_over_the_tolerance_fail_with_the_point_named():
    check_residuals(np.array([1e-4, 9.9e-4]), 1e-3, "frames")
    with pytest.raises(CalibrationFailed, match=r"frames: residual 1\.200 mm at point 1 finger 2 exceeds the 1 mm"):
        check_residuals(np.array([1e-4, 1.2e-3]), 1e-3, "frames", ["point 0 finger 1", "point 1 finger 2"])


@settings(max_examples=25, deadline=None)
@given(st.integers(3, 40), st.integers(0, 2**32 - 1))
def test_noise_free_frames_are_exact_for_any_measurement_pose_count(count, seed):
    rng = np.random.default_rng(seed)
    kin = rig_kinematics(RigCalibration("ddhand"))
    local = measurement_poses(kin, min(count, 25)).reshape(-1, 3)
    truth = random_pose(rng, 0.2)
    fit = fit_rigid(local, apply_pose(truth, local), floor=5e-5, what="hand frame")
    assert fit.residuals.max() < 1e-9 and not fit.outliers
