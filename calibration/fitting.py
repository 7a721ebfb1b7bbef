"""The two estimates calibration makes: per-joint zero maps and rigid frames from point pairs.

* ``fit_joint_map``: readings w of a joint at known model positions q follow w = s·q + o.
  With spread in q the slope is fitted and must be ±1 (anything else is a wrong encoder
  scale, not a zero); without spread the rig's nominal sign is kept and only o is fitted.
* ``fit_rigid``: world = R·local + t by Kabsch (scipy's ``Rotation.align_vectors``) with
  outlier rejection in two stages. First, distances: a rigid motion keeps every pairwise
  distance, so a point whose distances to the others disagree (median over its partners)
  beyond a robust threshold is dropped before any fit — this needs no initial estimate and
  works with a handful of points, where a least-squares fit would absorb a gross error.
  Then residuals: the worst point is dropped while its residual exceeds the threshold,
  refitting each time. Thresholds are 4.5 robust sigmas, never below ``floor``.
  Degenerate sets — fewer than 3 points, or points (nearly) on one line, which leave the
  rotation about that line undetermined — are refused before fitting.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from hidex.errors import HidexError

SCALE_TOLERANCE = 0.05  # |slope| must be within 5 % of 1
MIN_POINTS = 3
MIN_LINE_RATIO = 0.02  # second over first singular value of the centred points
MIN_OFF_LINE_M = 1e-3  # RMS distance of the points from their best-fit line
OUTLIER_SIGMAS = 4.5  # above the 99.9 % quantile (4.03 σ) of a 3-D Gaussian residual's length
MAXWELL_MEDIAN = 1.5382  # median of the length of a 3-D standard normal vector
HALF_NORMAL_MEDIAN = 0.6745 * 2**0.5  # median of |a distance error| (two noisy ends) in units of σ
MAX_OUTLIER_FRACTION = 1.0 / 3.0


class MeasurementError(HidexError):
    """A measurement set that cannot determine what is asked (too few points, collinear, bad scale)."""


class CalibrationFailed(HidexError):
    """The fit is done but disagrees with the measurements beyond the tolerance (exit 1)."""

    exit_code = 1


@dataclass(frozen=True)
class JointFit:
    sign: np.ndarray  # (J,) ±1
    zero_offset: np.ndarray  # (J,)
    sign_measured: np.ndarray  # (J,) bool: False where the poses did not move the joint enough
    residuals: np.ndarray  # (K, J) readings minus the fitted map, drive units


def fit_joint_map(model: np.ndarray, readings: np.ndarray, nominal_sign: np.ndarray, min_spread: float,
                  names: tuple[str, ...]) -> JointFit:
    """Per-joint ``readings ≈ sign · model + zero_offset`` over K known poses (K, J)."""
    q, w = np.atleast_2d(np.asarray(model, float)), np.atleast_2d(np.asarray(readings, float))
    if q.shape != w.shape or len(q) == 0:
        raise MeasurementError(f"joint zeros need readings at one or more known poses, got {len(w)}")
    sign = np.array(nominal_sign, dtype=float)
    measured = np.ptp(q, axis=0) >= min_spread
    for j in np.flatnonzero(measured):
        slope = np.polyfit(q[:, j], w[:, j], 1)[0]
        if abs(abs(slope) - 1.0) > SCALE_TOLERANCE:
            raise MeasurementError(f"{names[j]}: readings change by {slope:.3f} per model unit, expected ±1 "
                                   "(a wrong encoder scale, or the joint did not move between the poses)")
        sign[j] = np.sign(slope)
    offset = (w - sign * q).mean(axis=0)
    return JointFit(sign, offset, measured, w - (sign * q + offset))


@dataclass(frozen=True)
class RigidFit:
    pose: np.ndarray  # (7,) world-from-local [x, y, z, qx, qy, qz, qw]
    residuals: np.ndarray  # (n,) |world − fitted| of every point, inliers and outliers
    inliers: np.ndarray  # (n,) bool

    @property
    def outliers(self) -> tuple[int, ...]:
        return tuple(int(i) for i in np.flatnonzero(~self.inliers))


def check_spread(local: np.ndarray, what: str) -> None:
    """Refuse point sets that cannot fix a rotation: too few, or all on (nearly) one line."""
    if len(local) < MIN_POINTS:
        raise MeasurementError(f"{what}: {len(local)} measured points; a frame needs at least {MIN_POINTS} "
                               "not on one line")
    s = np.linalg.svd(local - local.mean(axis=0), compute_uv=False)
    off_line = float(np.sqrt(np.sum(s[1:] ** 2) / len(local)))
    if s[0] == 0.0 or s[1] < MIN_LINE_RATIO * s[0] or off_line < MIN_OFF_LINE_M:
        raise MeasurementError(f"{what}: the measured points lie on one line (RMS {off_line * 1e3:.3f} mm off it); "
                               "the rotation about that line is undetermined — measure poses off the line")


def _kabsch(local: np.ndarray, world: np.ndarray) -> np.ndarray:
    cl, cw = local.mean(axis=0), world.mean(axis=0)
    rotation, _ = Rotation.align_vectors(world - cw, local - cl)
    return np.concatenate((cw - rotation.apply(cl), rotation.as_quat()))


def apply_pose(pose: np.ndarray, points: np.ndarray) -> np.ndarray:
    return Rotation.from_quat(pose[3:]).apply(points) + pose[:3]


def inverse_pose(pose: np.ndarray) -> np.ndarray:
    inverse = Rotation.from_quat(pose[3:]).inv()
    return np.concatenate((-inverse.apply(pose[:3]), inverse.as_quat()))


def fit_rigid(local: np.ndarray, world: np.ndarray, floor: float, what: str,
              threshold: float | None = None) -> RigidFit:
    """world ≈ R·local + t with outlier rejection; ``threshold`` (m) replaces the robust one."""
    local, world = np.asarray(local, float).reshape(-1, 3), np.asarray(world, float).reshape(-1, 3)
    check_spread(local, what)
    inliers = ~_distance_outliers(local, world, floor, threshold)
    _check_budget(inliers, what, threshold or floor)
    check_spread(local[inliers], f"{what} (without outliers)")
    while True:
        pose = _kabsch(local[inliers], world[inliers])
        residuals = np.linalg.norm(apply_pose(pose, local) - world, axis=1)
        limit = threshold if threshold is not None else max(
            OUTLIER_SIGMAS * np.median(residuals[inliers]) / MAXWELL_MEDIAN, floor)
        candidates = np.where(inliers, residuals, -np.inf)
        worst = int(np.argmax(candidates))
        if candidates[worst] <= limit:
            return RigidFit(pose, residuals, inliers)
        inliers[worst] = False
        _check_budget(inliers, what, limit)
        check_spread(local[inliers], f"{what} (without outliers)")


def _distance_outliers(local: np.ndarray, world: np.ndarray, floor: float, threshold: float | None) -> np.ndarray:
    """Points whose distances to the others change between the frames (median over partners)."""
    error = np.abs(np.linalg.norm(world[:, None] - world[None], axis=2) - np.linalg.norm(local[:, None] - local[None], axis=2))
    np.fill_diagonal(error, np.nan)
    score = np.nanmedian(error, axis=1)
    limit = threshold if threshold is not None else max(OUTLIER_SIGMAS * np.median(score) / HALF_NORMAL_MEDIAN, floor)
    return score > limit


def _check_budget(inliers: np.ndarray, what: str, limit: float) -> None:
    if (~inliers).sum() > MAX_OUTLIER_FRACTION * len(inliers):
        raise CalibrationFailed(f"{what}: more than a third of the {len(inliers)} points disagree with any rigid "
                                f"frame by over {limit * 1e3:.3f} mm; check the pairing of measured points")


def check_residuals(residuals: np.ndarray, tolerance: float, what: str, labels: list[str] | None = None) -> None:
    """Fail when any fingertip residual exceeds the tolerance (the paper's start error bound)."""
    r = np.asarray(residuals, dtype=float)
    if r.size and r.max() > tolerance:
        k = int(np.argmax(r))
        where = labels[k] if labels else f"point {k}"
        raise CalibrationFailed(f"{what}: residual {r[k] * 1e3:.3f} mm at {where} exceeds the "
                                f"{tolerance * 1e3:g} mm tolerance ({int((r > tolerance).sum())} of {r.size} points over)")
