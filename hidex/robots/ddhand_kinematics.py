"""DDHand finger kinematics in the hand frame, in metres (docs/robots.md: DDHand, Constants).

Frames. The hand frame H has x from finger 1 (−x) to finger 2 (+x), z up; the fingers reach
toward −z and move in the x–z plane. Each finger has its own base frame at (∓l0/2, 0) in H;
finger 2's is mirrored about its vertical (x_base = l0/2 − x_H), so both fingers use the same
2-link formulas and the same joint limits. A fingertip's *contact point* (X, Z) in H maps to
the finger's *linkage end point* E = (X ∓ dx, Z + dz) — finger 1 −, finger 2 + — and E to the
base-frame target q = (E_x + l0/2, E_z) for finger 1, (l0/2 − E_x, E_z) for finger 2.

Joint vector: [θ1_f1, θ2_f1, θ1_f2, θ2_f2], absolute link angles in radians, each finger in
its own (finger 2: mirrored) base frame. The physical angle of a finger-2 link in H is π − θ.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hidex.robots.assignment import first_code
from hidex.robots.two_link import two_link_fk, two_link_ik

OK = 0
TOO_FAR = 1
TOO_NEAR = 2
LINK_CLEARANCE = 3
DISTAL_CLEARANCE = 4
FORBIDDEN_CORNER = 5
FINGERS_CROSS = 6
CONTACTS_TOO_CLOSE = 7


@dataclass(frozen=True)
class DDHandGeometry:
    """The reference's DDHand constants in metres and radians [C DartDDHandScalable.h, handik.h]."""

    base_spacing: float = 0.074  # l0, between the two finger bases
    proximal: float = 0.050  # a = l1
    distal: float = 0.030  # b = l2
    end_offset_x: float = 0.01564  # dx, contact point → linkage end point, toward the finger's outside
    end_offset_z: float = 0.02863  # dz, the end point lies above the contact
    tip_radius: float = 0.002  # rod radius
    rod_length: float = 0.020
    link_clearance: float = 0.0085  # |a·sin(θ1 − θ2)| ≥ (8 + 9)/2 mm
    distal_lever: float = 0.015  # 15 mm·sin(θ2 + 60°) ≥ (8 + 8)/2 mm
    distal_clearance: float = 0.008
    distal_phase: float = math.radians(60.0)
    corner_theta1: float = math.radians(-140.0)  # forbidden: θ1 < −140° and θ2 > −70°
    corner_theta2: float = math.radians(-70.0)
    separation_factor: float = 2.5  # two contacts at least 2.5·r_tip apart
    # Contact point (hand frame X, Z, m) of finger 1 with no point to reach; finger 2 is mirrored. The
    # reference parks the linkage end points at (∓0.040, −0.050) [C getHandFrameConfig], which puts the
    # rods 7.9 cm below the hand — inside occluded_grasp's block. This park is near the highest contact
    # height each finger reaches on its own side with ≥ 5 mm to every limit (docs/robots.md: Park).
    park_contact: tuple[float, float] = (-0.025, -0.055)

    @property
    def half_spacing(self) -> float:
        return 0.5 * self.base_spacing

    @property
    def end_offsets_x(self) -> np.ndarray:
        """Per finger, E_x − X: finger 1 −dx, finger 2 +dx."""
        return np.array([-self.end_offset_x, self.end_offset_x])

    @property
    def min_separation(self) -> float:
        return self.separation_factor * self.tip_radius

    def park_contact_points(self) -> np.ndarray:
        """Hand-frame contact points (X, Z) (2, 2) of the parked fingers."""
        x, z = self.park_contact
        return np.array([[x, z], [-x, z]])

    @property
    def park_end_points(self) -> np.ndarray:
        """Linkage end points (X ∓ dx, Z + dz) (2, 2) of the parked fingers."""
        return self.park_contact_points() + np.stack((self.end_offsets_x, np.full(2, self.end_offset_z)), axis=1)

    def joint_box(self) -> tuple[np.ndarray, np.ndarray]:
        """Per-joint lower and upper angles implied by the limits (necessary, not sufficient).

        θ2 from the distal clearance; θ1 ≥ −140° from the forbidden corner (θ2 > −70° always
        holds once the distal clearance does); θ1 ≤ θ2_max − φ_min from the link clearance.
        """
        s = math.asin(self.distal_clearance / self.distal_lever)
        theta2 = (s - self.distal_phase, math.pi - s - self.distal_phase)
        phi_min = math.asin(self.link_clearance / self.proximal)
        theta1 = (self.corner_theta1, theta2[1] - phi_min)
        lower = np.array([theta1[0], theta2[0]] * 2)
        upper = np.array([theta1[1], theta2[1]] * 2)
        return lower, upper


def base_targets(geometry: DDHandGeometry, end_x: np.ndarray, end_z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Base-frame targets q (…, 2) of the two fingers from their linkage end points E (…, 2)."""
    c = geometry.half_spacing
    return np.array([1.0, -1.0]) * end_x + c, end_z


def finger_joints(
    geometry: DDHandGeometry, qx: np.ndarray, qz: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """θ1, θ2 and a per-finger limit code (OK or the first violated limit) for base-frame targets."""
    g = geometry
    theta1, theta2, reachable = two_link_ik(qx, qz, g.proximal, g.distal)
    rho2 = qx * qx + qz * qz
    code = first_code(
        [
            ~reachable & (rho2 >= (g.proximal + g.distal) ** 2),
            ~reachable,
            np.abs(g.proximal * np.sin(theta1 - theta2)) < g.link_clearance,
            g.distal_lever * np.sin(theta2 + g.distal_phase) < g.distal_clearance,
            (theta1 < g.corner_theta1) & (theta2 > g.corner_theta2),
        ],
        [TOO_FAR, TOO_NEAR, LINK_CLEARANCE, DISTAL_CLEARANCE, FORBIDDEN_CORNER],
        OK,
    )
    return theta1, theta2, code


def end_points_from_joints(geometry: DDHandGeometry, joints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Linkage end points E_x, E_z (T, 2) in the hand frame for joint vectors (T, 4)."""
    theta = np.asarray(joints, dtype=float).reshape(-1, 2, 2)
    qx, qz = two_link_fk(theta[..., 0], theta[..., 1], geometry.proximal, geometry.distal)
    return np.array([1.0, -1.0]) * (qx - geometry.half_spacing), qz


def finger_failure(geometry: DDHandGeometry, code: int, finger: int, qx: float, qz: float, t1: float, t2: float) -> str:
    """One-line reason for a per-finger limit code; ``finger`` is 0-based."""
    g = geometry
    name = f"finger {finger + 1}"
    rho_mm = 1000.0 * math.hypot(qx, qz)
    if code == TOO_FAR:
        return f"{name}: target {rho_mm:.1f} mm from its base, not inside the reach l1 + l2 = {1000 * (g.proximal + g.distal):.0f} mm"
    if code == TOO_NEAR:
        return f"{name}: target {rho_mm:.1f} mm from its base, not outside l1 − l2 = {1000 * (g.proximal - g.distal):.0f} mm"
    if code == LINK_CLEARANCE:
        return f"{name}: link clearance limit, elbow angle {math.degrees(t2 - t1):.1f}° leaves the links nearly collinear"
    if code == DISTAL_CLEARANCE:
        lo, hi = g.joint_box()
        return f"{name}: distal clearance limit, θ2 = {math.degrees(t2):.1f}° outside [{math.degrees(lo[1]):.1f}°, {math.degrees(hi[1]):.1f}°]"
    if code == FORBIDDEN_CORNER:
        return f"{name}: forbidden-corner limit, θ1 = {math.degrees(t1):.1f}° below {math.degrees(g.corner_theta1):.0f}°"
    raise ValueError(f"no per-finger reason for code {code}")


@dataclass(frozen=True)
class DDHandMotorZero:
    """Kinematic angles ↔ motor ("calibration zero") angles, per joint: m = sign·θ + offset.

    Defaults are the reference's conversion [C ddhand/handik.h]: m1 = −θ1 − 140°,
    m2 = θ2 + 6.05°, so motor zero is θ1 = −140°, θ2 = −6.05°. The reference gives it for one
    finger only; finger 2 (mirrored frame) reuses it here. Treat it as per-rig calibration
    data: the calibration procedure writes the signs and offsets it measures.
    """

    signs: np.ndarray = field(default_factory=lambda: np.array([-1.0, 1.0, -1.0, 1.0]))
    offsets: np.ndarray = field(
        default_factory=lambda: np.radians([-140.0, 6.05, -140.0, 6.05])
    )

    def to_motor(self, joints: np.ndarray) -> np.ndarray:
        return self.signs * np.asarray(joints, dtype=float) + self.offsets

    def from_motor(self, motor: np.ndarray) -> np.ndarray:
        return (np.asarray(motor, dtype=float) - self.offsets) / self.signs
