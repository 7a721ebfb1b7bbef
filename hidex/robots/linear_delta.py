"""Closed-form kinematics of one linear (prismatic) delta robot, in metres (docs/robots.md, Delta array).

Three vertical rails at α = 90°, −30°, 210° around the robot axis carry carriages at heights
h_k; a leg of length L joins each carriage to the platform. With base and platform triangle
sides s_b, s_p the legs act like three rails at radius ρ = (s_b − s_p)/√3 driving a point
platform. IK: h_k = z − √(L² − d_k²) with d_k the horizontal distance from rail k to the
platform centre. FK: the upper intersection of the three spheres of radius L centred on the
carriages. Hand-written, vectorised over samples: no library solves this closed form.

The robot-local frame has its origin on the base plane at the robot axis, z up. The planner
world reaches it through a per-robot ``DeltaRig`` (translation and fingertip length).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hidex.robots.assignment import first_code
from hidex.robots.base import FEASIBLE, Feasibility

OK = 0
LEG_TOO_SHORT = 1
CARRIAGE_LOW = 2
CARRIAGE_HIGH = 3
LIMIT_SLACK = 1e-12  # metres: a carriage computed exactly at its limit counts as inside despite rounding


@dataclass(frozen=True)
class LinearDeltaGeometry:
    """Geometry of the CMU linear delta [W iamlab-cmu DeltaRobotAgent.py, Prismatic_Delta.py]."""

    base_side: float = 0.043
    platform_side: float = 0.015
    leg: float = 0.045
    carriage_min: float = 0.005
    carriage_max: float = 0.0985
    rail_angles_deg: tuple[float, float, float] = (90.0, -30.0, 210.0)

    @property
    def rail_radius(self) -> float:
        return (self.base_side - self.platform_side) / math.sqrt(3.0)

    @property
    def rails(self) -> np.ndarray:
        """(3, 2) horizontal positions of the equivalent point-platform rails."""
        a = np.radians(self.rail_angles_deg)
        return self.rail_radius * np.stack((np.cos(a), np.sin(a)), axis=1)


def delta_ik(geometry: LinearDeltaGeometry, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Carriage heights (T, 3) for platform centres (T, 3), a code (T,) and the offending rail (T,).

    Codes: OK, LEG_TOO_SHORT (a rail farther than L), CARRIAGE_LOW / CARRIAGE_HIGH (outside the
    actuator stroke). Heights are finite even where the code is not OK.
    """
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    dxy = p[:, None, :2] - geometry.rails[None]
    d2 = np.einsum("tki,tki->tk", dxy, dxy)
    L2 = geometry.leg**2
    heights = p[:, 2:3] - np.sqrt(np.maximum(L2 - d2, 0.0))
    low, high = geometry.carriage_min - LIMIT_SLACK, geometry.carriage_max + LIMIT_SLACK
    failures = np.stack((d2 > L2, heights < low, heights > high))  # (3, T, 3)
    per_kind = failures.any(axis=2)
    code = first_code(list(per_kind), [LEG_TOO_SHORT, CARRIAGE_LOW, CARRIAGE_HIGH], OK)
    kind = np.clip(code - 1, 0, 2)
    rail = np.argmax(failures[kind, np.arange(len(p))], axis=1)
    return heights, code, rail


def delta_fk(geometry: LinearDeltaGeometry, heights: np.ndarray) -> np.ndarray:
    """Platform centres (T, 3) for carriage heights (T, 3); NaN rows where the legs cannot meet
    in the working mode, every leg rising from its carriage to the platform (the mode the IK
    produces; a platform below a carriage would need that leg to hang down).

    Subtracting the first sphere equation from the others leaves two linear equations that
    give (x, y) = e + f·z; substituting into the first gives a quadratic in z (upper root).
    """
    h = np.asarray(heights, dtype=float).reshape(-1, 3)
    c = geometry.rails
    M = np.stack((c[0] - c[1], c[0] - c[2]))  # (2, 2): (c1 − ck)·(x, y) + (h1 − hk)·z = (h1² − hk²)/2
    M_inv = np.linalg.inv(M)
    rhs = 0.5 * np.stack((h[:, 0] ** 2 - h[:, 1] ** 2, h[:, 0] ** 2 - h[:, 2] ** 2), axis=1)
    slope = -np.stack((h[:, 0] - h[:, 1], h[:, 0] - h[:, 2]), axis=1)
    e = rhs @ M_inv.T
    f = slope @ M_inv.T
    w = e - c[0]
    A = 1.0 + np.einsum("ti,ti->t", f, f)
    B = np.einsum("ti,ti->t", w, f) - h[:, 0]
    C = np.einsum("ti,ti->t", w, w) + h[:, 0] ** 2 - geometry.leg**2
    disc = B * B - A * C
    z = (-B + np.sqrt(np.where(disc >= 0.0, disc, np.nan))) / A
    z = np.where(z >= h.max(axis=1), z, np.nan)
    xy = e + f * z[:, None]
    return np.column_stack((xy, z))


@dataclass(frozen=True)
class DeltaRig:
    """Where one delta robot sits relative to the planner world, in metres.

    The robot-local origin is at ``location + base_offset`` (world, axis-aligned with the
    world) and the fingertip sphere centre is ``fingertip_length`` above the platform centre:
    platform = world_tip − (location + base_offset) − (0, 0, fingertip_length).
    """

    base_offset: tuple[float, float, float]
    fingertip_length: float = 0.0


def platform_heights_covering(
    geometry: LinearDeltaGeometry, radius: float, height: float, axis_xy: tuple[float, float] = (0.0, 0.0)
) -> tuple[float, float]:
    """Range of platform heights (metres) for the bottom of a workspace cylinder (axis at
    ``axis_xy`` in the robot-local frame) that keep every point of it IK-reachable; empty
    (lo > hi) when none does.

    For a horizontal position with rail distances d_k, the reachable platform heights are
    [h_min + max_k √(L² − d_k²), h_max + min_k √(L² − d_k²)]; over a disc of radius R whose
    centre is δ_k from rail k, d_k ranges over [max(0, δ_k − R), δ_k + R], which gives the
    bounds in closed form.
    """
    g = geometry
    L = g.leg
    delta = np.linalg.norm(g.rails - np.asarray(axis_xy, dtype=float), axis=1)
    if (delta + radius).max() > L:
        return math.inf, -math.inf
    lowest = g.carriage_min + float(np.sqrt(L * L - np.maximum(0.0, delta - radius) ** 2).max())
    highest_top = g.carriage_max + float(np.sqrt(L * L - (delta + radius) ** 2).min())
    return lowest, highest_top - height


def default_rig(geometry: LinearDeltaGeometry, radius: float, height: float) -> DeltaRig:
    """The on-axis rig with zero fingertip length whose cylinder bottom sits mid-way in the covering range.

    The real world↔robot transform and fingertip length are UNKNOWN (docs/robots.md, Still unknown); this
    default is only chosen so that the whole workspace cylinder is reachable with margin.
    """
    lo, hi = platform_heights_covering(geometry, radius, height)
    bottom = 0.5 * (lo + hi) if lo <= hi else lo
    return DeltaRig(base_offset=(0.0, 0.0, -bottom))


def rig_covers_cylinder(
    geometry: LinearDeltaGeometry, rig: DeltaRig, radius: float, height: float
) -> Feasibility:
    """Whether every point of the world workspace cylinder (metres) maps to a reachable platform."""
    offset = np.asarray(rig.base_offset, dtype=float)
    bottom = -offset[2] - rig.fingertip_length
    lo, hi = platform_heights_covering(geometry, radius, height, (-offset[0], -offset[1]))
    if lo <= bottom <= hi:
        return FEASIBLE
    if lo > hi:
        return Feasibility(False, f"no platform height reaches the whole {radius:.4f} m × {height:.4f} m cylinder")
    return Feasibility(
        False,
        f"the workspace cylinder bottom maps to platform height {bottom:.4f} m; full reach needs "
        f"[{lo:.4f}, {hi:.4f}] m",
    )
