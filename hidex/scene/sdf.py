"""Exact signed distances of points to primitives, in the primitive's own frame, vectorised.

Each function takes local points (N, 3) and returns ``(phi, grad)``: the signed
distance (negative inside) and the unit outward gradient. These are the hot path of
the robot collision queries and of mesh contacts against primitive parts; no library
gives them vectorised and exact (python-fcl answers one pair per call, and its
ellipsoid distances carry GJK tolerance ~1e-5), so they are written here.
"""

from __future__ import annotations

import numpy as np

ELLIPSOID_NEWTON_ITERATIONS = 80  # quadratic convergence; the cap only binds next to a degenerate axis


def box_distance(x: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Signed distance only (robot queries need no gradient): half the work of ``box_sdf``."""
    q = np.abs(x) - half
    outside = np.maximum(q, 0.0)
    return np.sqrt(np.einsum("ij,ij->i", outside, outside)) + np.minimum(q.max(axis=1), 0.0)


def box_sdf(x: np.ndarray, half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Box of half extents ``half`` centred on the origin."""
    q = np.abs(x) - half
    sign = np.where(x < 0.0, -1.0, 1.0)
    outside = np.maximum(q, 0.0)
    out_len = np.sqrt(np.einsum("ij,ij->i", outside, outside))
    deepest = np.argmax(q, axis=1)
    rows = np.arange(len(x))
    phi = out_len + np.minimum(q[rows, deepest], 0.0)
    grad = np.zeros_like(x)
    grad[rows, deepest] = sign[rows, deepest]
    is_out = out_len > 0.0
    grad[is_out] = sign[is_out] * outside[is_out] / out_len[is_out, None]
    return phi, grad


def cylinder_sdf(x: np.ndarray, radius: float, half_height: float) -> tuple[np.ndarray, np.ndarray]:
    """Solid cylinder along local z."""
    rho = np.hypot(x[:, 0], x[:, 1])
    radial = np.zeros_like(x)
    safe = rho > 0.0
    radial[safe, :2] = x[safe, :2] / rho[safe, None]
    radial[~safe, 0] = 1.0
    axial = np.zeros_like(x)
    axial[:, 2] = np.where(x[:, 2] < 0.0, -1.0, 1.0)
    dr = rho - radius
    dz = np.abs(x[:, 2]) - half_height
    out_r, out_z = np.maximum(dr, 0.0), np.maximum(dz, 0.0)
    out_len = np.hypot(out_r, out_z)
    phi = out_len + np.minimum(np.maximum(dr, dz), 0.0)
    grad = np.where((dr > dz)[:, None], radial, axial)
    is_out = out_len > 0.0
    grad[is_out] = (out_r[is_out, None] * radial[is_out] + out_z[is_out, None] * axial[is_out]) / out_len[
        is_out, None
    ]
    return phi, grad


def ellipsoid_closest(x: np.ndarray, semi_axes: np.ndarray) -> np.ndarray:
    """Closest surface points of an ellipsoid to points ``x`` (N, 3), inside or outside.

    Solves the Lagrange condition ``Σ (s_i y_i / (s_i² + t))² = 1`` for t by Newton's
    method started at the lower bound ``-s_min² + s_min |y_min|``: the function is convex
    and decreasing there, so the iterates rise monotonically to the root. Points on the
    median plane of the shortest axis deep inside (the degenerate case, where the root
    sits at the pole) take the closed-form solution.
    """
    s = np.asarray(semi_axes, dtype=float)
    y = np.abs(x)
    s2 = s * s
    k = int(np.argmin(s))
    group = np.isclose(s, s[k], rtol=1e-12, atol=0.0)  # axes sharing the shortest length
    y_group = np.sqrt((y[:, group] ** 2).sum(axis=1))
    t = -s2[k] + s[k] * y_group
    with np.errstate(divide="ignore", invalid="ignore"):
        for _ in range(ELLIPSOID_NEWTON_ITERATIONS):
            ratio = np.where(y > 0.0, s * y / (s2 + t[:, None]), 0.0)
            f = (ratio * ratio).sum(axis=1) - 1.0
            df = -2.0 * np.where(y > 0.0, ratio * ratio / (s2 + t[:, None]), 0.0).sum(axis=1)
            step = np.where(np.isfinite(f) & (df < 0.0), -f / df, 0.0)
            t = t + np.maximum(step, 0.0)
            if np.all(np.abs(step) <= 1e-14 * (np.abs(t) + s2[k])):
                break
        closest = s2 * y / (s2 + t[:, None])
    degenerate = y_group <= 1e-12 * s[k]
    if np.any(degenerate):
        # Root at the pole t = -s_min²: the off-group coordinates follow the formula at the
        # pole, the shortest axis takes what is left of the unit constraint.
        yd = y[degenerate]
        rest = ~group
        rest_x = np.zeros_like(yd)
        rest_x[:, rest] = s2[rest] * yd[:, rest] / (s2[rest] - s2[k])
        used = ((rest_x[:, rest] / s[rest]) ** 2).sum(axis=1)
        pole = used <= 1.0
        fixed = closest[degenerate]
        fixed[pole] = rest_x[pole]
        fixed[pole, k] = s[k] * np.sqrt(1.0 - used[pole])
        closest[degenerate] = fixed
    return np.copysign(closest, x)


def ellipsoid_sdf(x: np.ndarray, semi_axes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ellipsoid with ``semi_axes`` along the local axes."""
    s = np.asarray(semi_axes, dtype=float)
    closest = ellipsoid_closest(x, s)
    offset = x - closest
    dist = np.sqrt(np.einsum("ij,ij->i", offset, offset))
    inside = ((x / s) ** 2).sum(axis=1) < 1.0
    phi = np.where(inside, -dist, dist)
    surface_normal = closest / (s * s)
    surface_normal /= np.linalg.norm(surface_normal, axis=1, keepdims=True)
    return phi, surface_normal
