"""From recorded readings and measured points to a calibrated rig (no devices involved).

* ``estimate_joint_zeros``: jig poses (known model joints) + readings → a new joint map and
  fingertip residuals (the joint residuals seen through the forward kinematics).
* ``estimate_frames``: a session's readings (→ robot-frame fingertips through the rig's joint
  map and FK) paired with world measurements → the hand pose (one rigid fit over both
  fingers) or each delta robot's base pose (one fit per robot).
* ``verification_residuals``: where the rig says each fingertip is versus where it was measured.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from hidex.calibration.fitting import MeasurementError, fit_joint_map, fit_rigid
from hidex.calibration.kinematics import HandKinematics, RobotKinematics, readings_to_world
from hidex.calibration.points import MeasuredPoints, Session
from hidex.hardware.rig_model import DeltaFrames, FingertipGeometry, HandFrame, JointMap, RigCalibration

OUTLIER_FLOOR_FRACTION = 0.05  # a residual under 5 % of the tolerance is never an outlier


@dataclass(frozen=True)
class Residuals:
    """Fingertip residuals (m) with a label per point and the rejected ones."""

    values: np.ndarray
    labels: list[str]
    outliers: tuple[int, ...] = ()

    @property
    def inlier_values(self) -> np.ndarray:
        return np.delete(self.values, list(self.outliers))


def estimate_joint_zeros(kin: RobotKinematics, model: np.ndarray, readings: np.ndarray) -> tuple[JointMap, Residuals]:
    """The joint map that explains ``readings`` (K, J) at the known ``model`` joints (K, J)."""
    fit = fit_joint_map(model, readings, kin.joint_map.sign, kin.min_spread, kin.joint_names)
    old = kin.joint_map
    joint_map = JointMap(fit.sign, fit.zero_offset, old.lower, old.upper)
    error = kin.local_fk(model) - kin.local_fk(joint_map.to_model(readings))
    values = np.linalg.norm(error, axis=-1)  # (K, F)
    labels = [f"pose {k} finger {f + 1}" for k in range(values.shape[0]) for f in range(values.shape[1])]
    return joint_map, Residuals(values.ravel(), labels)


@dataclass(frozen=True)
class Pairs:
    """Measured world points with the robot-frame fingertips recorded at the same poses."""

    finger: np.ndarray  # (n,) 0-based
    local: np.ndarray  # (n, 3)
    world: np.ndarray  # (n, 3)
    predicted_row: np.ndarray  # (n,) session row of each pair
    labels: list[str]


def pair(kin: RobotKinematics, session: Session, measured: MeasuredPoints, local: np.ndarray) -> Pairs:
    rows = {int(p): i for i, p in enumerate(session.point)}
    finger, row_of, world, labels = [], [], [], []
    for p, f, xyz in zip(measured.point, measured.finger, measured.xyz):
        if int(p) not in rows:
            raise MeasurementError(f"{measured.source}: point {p} is not a pose of the session {session.source}")
        if f > kin.fingers:
            raise MeasurementError(f"{measured.source}: point {p}: finger {f}, but the rig has {kin.fingers}")
        finger.append(f - 1)
        row_of.append(rows[int(p)])
        world.append(xyz)
        labels.append(f"point {p} finger {f}")
    finger, row_of = np.array(finger, int), np.array(row_of, int)
    return Pairs(finger, local[row_of, finger].reshape(-1, 3), np.array(world).reshape(-1, 3), row_of, labels)


def estimate_frames(kin: RobotKinematics, session: Session, measured: MeasuredPoints, tolerance: float,
                    threshold: float | None = None) -> tuple[RigCalibration, Residuals]:
    """The rig with its hand pose or delta base poses fitted to the measurements."""
    local = kin.local_fk(kin.joint_map.to_model(session.readings))
    pairs = pair(kin, session, measured, local)
    floor = OUTLIER_FLOOR_FRACTION * tolerance
    residuals = np.zeros(len(pairs.finger))
    inliers = np.ones(len(pairs.finger), dtype=bool)
    c = kin.calibration
    if isinstance(kin, HandKinematics):
        fit = fit_rigid(pairs.local, pairs.world, floor, "hand frame", threshold)
        residuals, inliers = fit.residuals, fit.inliers
        tip = c.hand.fingertip if c.hand is not None else FingertipGeometry()
        calibrated = dataclasses.replace(c, hand=HandFrame(fit.pose, tip))
    else:
        poses = []
        for f in range(kin.fingers):
            mine = pairs.finger == f
            fit = fit_rigid(pairs.local[mine], pairs.world[mine], floor, f"delta robot {f + 1}", threshold)
            residuals[mine], inliers[mine] = fit.residuals, fit.inliers
            poses.append(fit.pose)
        calibrated = dataclasses.replace(c, deltas=DeltaFrames(np.array(poses), kin.fingertip_length))
    return calibrated, Residuals(residuals, pairs.labels, tuple(int(i) for i in np.flatnonzero(~inliers)))


def verification_residuals(kin: RobotKinematics, session: Session, measured: MeasuredPoints) -> Residuals:
    """|measured − where the rig puts the fingertip| for every measured point."""
    predicted = readings_to_world(kin, session.readings)  # (K, F, 3)
    pairs = pair(kin, session, measured, predicted)
    return Residuals(np.linalg.norm(pairs.world - pairs.local, axis=1), pairs.labels)
