"""The robot model a calibrated rig executes with: ``calibrated_robot(scenario, calibration)``.

What changes against ``make_robot(scenario)``:

* DDHand: the hand frame is the rig's measured ``hand.pose`` (not the scenario's nominal one)
  and the rod geometry is the rig's; planner-side checks (relocation paths) use them too.
* Delta array: each robot's local frame is the rig's measured base pose. Its translation
  becomes the model's ``DeltaRig`` (so the workspace-coverage check runs on it); a rotation,
  which ``DeltaRig`` cannot hold, is applied around the base origin by this wrapper.
* Both: joints are in the **drive frame** (``drive = sign · model + zero_offset``), so the
  trajectory, its limits, the pre-flight checks and the tracking watchdog all speak the
  device's language; the rig's own joint limits narrow the model's.

Everything else (planner-side methods) is the underlying model's.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy.spatial.transform import Rotation

from hidex.calibration.rig_model import JointMap, RigCalibration
from hidex.errors import HidexError, ScenarioError
from hidex.robots import DDHandModel, DeltaArrayModel, DeltaRig, make_robot
from hidex.robots.base import IKResult, RobotModel
from hidex.robots.ddhand_kinematics import DDHandGeometry
from hidex.scenario.model import DDHand, DeltaArray, Scenario


class CalibratedRobot:
    """A robot model seen through a rig: drive-frame joints, optionally rotated delta bases."""

    def __init__(self, model: RobotModel, joint_map: JointMap, base_poses: np.ndarray | None = None):
        self.model = model
        self.joint_map = joint_map
        self._rotations = None
        if base_poses is not None and not np.allclose(base_poses[:, 3:], [0.0, 0.0, 0.0, 1.0], atol=1e-12):
            self._rotations = Rotation.from_quat(base_poses[:, 3:]).as_matrix()  # (N, 3, 3)
            self._origins = base_poses[:, :3]

    def __getattr__(self, name: str):
        return getattr(self.model, name)

    def joint_limits(self) -> tuple[np.ndarray, np.ndarray]:
        return self.joint_map.drive_limits(*self._model_limits())

    def _model_limits(self) -> tuple[np.ndarray, np.ndarray]:
        return self.joint_map.model_limits(*self.model.joint_limits())

    def inverse_kinematics(self, fingertips: np.ndarray) -> IKResult:
        tips = np.asarray(fingertips, dtype=float)
        if self._rotations is not None:  # into the unrotated frame the model assumes
            tips = np.einsum("fji,tfj->tfi", self._rotations, tips - self._origins) + self._origins
        ik = self.model.inverse_kinematics(tips)
        lo, hi = self._model_limits()
        outside = (ik.joints < lo - 1e-12) | (ik.joints > hi + 1e-12)
        reasons = list(ik.reasons)
        ok = ik.ok.copy()
        for t in np.flatnonzero(ok & outside.any(axis=1)):
            j = int(np.argmax(outside[t]))
            reasons[t] = (f"{self.model.joint_names[j]}: {ik.joints[t, j]:.4g} outside the rig's limits "
                          f"[{lo[j]:.4g}, {hi[j]:.4g}]")
            ok[t] = False
        return IKResult(self.joint_map.to_drive(ik.joints), ok, tuple(reasons))

    def forward_kinematics(self, joints: np.ndarray) -> np.ndarray:
        tips = self.model.forward_kinematics(self.joint_map.to_model(joints))
        if self._rotations is not None:
            tips = np.einsum("fij,tfj->tfi", self._rotations, tips - self._origins) + self._origins
        return tips


def calibrated_robot(scenario: Scenario, calibration: RigCalibration | None) -> RobotModel:
    """The execution model of ``scenario``'s robot on a rig with ``calibration`` (None: nominal)."""
    if calibration is None:
        return make_robot(scenario)
    spec = scenario.robot
    if spec.kind != calibration.kind:
        raise HidexError(f"the rig is calibrated for a {calibration.kind}, scenario {scenario.name} uses a {spec.kind}")
    try:
        if isinstance(spec, DDHand):
            return _ddhand(scenario, spec, calibration)
        assert isinstance(spec, DeltaArray)
        return _delta(scenario, spec, calibration)
    except HidexError as error:
        if isinstance(error, ScenarioError):
            raise
        raise HidexError(f"rig calibration vs scenario {scenario.name}: {error}") from None


def _ddhand(scenario: Scenario, spec: DDHand, c: RigCalibration) -> CalibratedRobot:
    geometry = DDHandGeometry()
    if c.hand is not None:
        pose = c.hand.pose.copy()
        pose[:3] *= spec.scale  # metres → scenario units
        spec = dataclasses.replace(spec, hand_pose=pose)
        geometry = dataclasses.replace(geometry, **dataclasses.asdict(c.hand.fingertip))
    model = DDHandModel(spec, surface=scenario.object.surface, geometry=geometry)
    return CalibratedRobot(model, c.joint_map(len(model.joint_names)))


def _delta(scenario: Scenario, spec: DeltaArray, c: RigCalibration) -> CalibratedRobot:
    m = scenario.metres_per_unit
    n = spec.finger_count
    rigs, poses = None, None
    if c.deltas is not None:
        if c.deltas.count != n:
            raise HidexError(f"the rig has {c.deltas.count} delta base poses, the scenario {n} robots")
        poses = c.deltas.base_poses
        locations = np.asarray(spec.locations, dtype=float) * m
        rigs = tuple(DeltaRig(tuple(float(v) for v in poses[i, :3] - locations[i]), c.deltas.fingertip_length)
                     for i in range(n))
    if c.joints is not None and c.joints.count != 3 * n:
        raise HidexError(f"the rig's joints list {c.joints.count} actuators, the scenario's {n} robots have {3 * n}")
    model = DeltaArrayModel(spec, metres_per_unit=m, rigs=rigs, surface=scenario.object.surface)
    return CalibratedRobot(model, c.joint_map(3 * n), poses)
