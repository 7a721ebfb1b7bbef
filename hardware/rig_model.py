"""What a rig file says about one physical robot beyond its link: joint zeros, frames, geometry, history.

All values are SI (metres, radians) in the planner's world frame (the scenario's axes and
origin, metres instead of scenario units). Absent sections mean "nominal": an identity joint
map, the scenario's hand pose, the model's default delta frames.

Joint map. The drive frame is what the device reads and accepts (wire-protocol.md): for every
joint ``drive = sign · model + zero_offset``, model angles/heights being those of the robot
model (docs/robots.md). Calibration measures ``sign`` and ``zero_offset``; the host
converts, so a drive whose encoder zero moved needs no re-flashing.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

DDHAND_TOLERANCE_M = 1e-3  # the paper's start error on the DDHand (§V-D)
DELTA_TOLERANCE_M = 2e-2  # and on the delta array
TOLERANCE_M = {"ddhand": DDHAND_TOLERANCE_M, "delta_array": DELTA_TOLERANCE_M}


@dataclass(frozen=True)
class JointMap:
    """Per joint: ``drive = sign · model + zero_offset``; optional rig limits in model units."""

    sign: np.ndarray
    zero_offset: np.ndarray
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None

    @staticmethod
    def identity(joints: int) -> "JointMap":
        return JointMap(np.ones(joints), np.zeros(joints))

    @property
    def count(self) -> int:
        return len(self.sign)

    def to_drive(self, model: np.ndarray) -> np.ndarray:
        return self.sign * np.asarray(model, dtype=float) + self.zero_offset

    def to_model(self, drive: np.ndarray) -> np.ndarray:
        return (np.asarray(drive, dtype=float) - self.zero_offset) / self.sign

    def model_limits(self, lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The model's limits narrowed by the rig's own (model units)."""
        lo = lower if self.lower is None else np.maximum(lower, self.lower)
        hi = upper if self.upper is None else np.minimum(upper, self.upper)
        return lo, hi

    def drive_limits(self, lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Model-unit limits in the drive frame (a negative sign swaps the ends)."""
        a, b = self.to_drive(lower), self.to_drive(upper)
        return np.minimum(a, b), np.maximum(a, b)


@dataclass(frozen=True)
class FingertipGeometry:
    """DDHand rod geometry (docs/robots.md, Constants), metres: contact point → linkage end offsets, rod size."""

    end_offset_x: float = 0.01564
    end_offset_z: float = 0.02863
    tip_radius: float = 0.002
    rod_length: float = 0.020


@dataclass(frozen=True)
class HandFrame:
    """Where the DDHand's hand frame H sits in the world (metres) and its fingertip geometry."""

    pose: np.ndarray  # (7,) [x, y, z, qx, qy, qz, qw]
    fingertip: FingertipGeometry = field(default_factory=FingertipGeometry)


@dataclass(frozen=True)
class DeltaFrames:
    """Each delta robot's local frame in the world (plan robot order) and the fingertip length.

    A robot's local frame has its origin on the base plane at the robot axis, z up
    (linear_delta.py); the fingertip sphere centre is ``fingertip_length`` above the platform.
    """

    base_poses: np.ndarray  # (N, 7)
    fingertip_length: float = 0.0

    @property
    def count(self) -> int:
        return len(self.base_poses)


@dataclass(frozen=True)
class ProcedureRecord:
    """When and how one calibration step was done and how well it fits (fingertip residuals, m)."""

    date: str
    method: str
    points: int
    rms_m: float
    max_m: float
    tolerance_m: float
    residuals_m: tuple[float, ...] = ()
    outliers: tuple[int, ...] = ()  # indices of rejected points


PROCEDURES = ("joint_zeros", "frames", "verification")


@dataclass(frozen=True)
class RigCalibration:
    kind: str
    joints: JointMap | None = None
    hand: HandFrame | None = None
    deltas: DeltaFrames | None = None
    records: dict[str, ProcedureRecord] = field(default_factory=dict)
    source: str = ""  # the rig file it was read from, for messages ("" when built in code)

    @property
    def label(self) -> str:
        """How messages name the rig: its file, or "the rig"."""
        return self.source or "the rig"

    @property
    def tolerance_m(self) -> float:
        return TOLERANCE_M[self.kind]

    def joint_map(self, joints: int) -> JointMap:
        """The rig's joint map, or the identity when the rig has none."""
        return self.joints if self.joints is not None else JointMap.identity(joints)
