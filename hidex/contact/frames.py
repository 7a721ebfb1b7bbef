"""Contact frames and contact Jacobians, vectorised over contacts (docs/algorithm.md §4.1).

A contact (p, n) in the object frame gets the frame R_c, the minimal rotation taking +z
onto n. Its Jacobian J_c maps a body twist ξ = [v; ω] to the velocity of the object
point p in contact coordinates: J_c ξ = R_cᵀ (v + ω × p). Row 3 (the normal row) is
positive when the object separates from the environment.
"""

from __future__ import annotations

import numpy as np

ALIGNED = 1e-6  # |e3 × n| below this: n is ±z and the frame is I or a half turn about y


_UP = np.eye(3)
_DOWN = np.diag([-1.0, 1.0, -1.0])  # the reference's frame for n = -z: a half turn about y
# [p]× as a scatter: entries (row, col) take sign · p[source].
_SKEW_ROWS, _SKEW_COLS = [0, 0, 1, 1, 2, 2], [1, 2, 0, 2, 0, 1]
_SKEW_SOURCE, _SKEW_SIGN = [2, 1, 2, 0, 1, 0], np.array([-1.0, 1.0, 1.0, -1.0, -1.0, 1.0])


def _skew(p: np.ndarray) -> np.ndarray:
    """[p]× (k, 3, 3) for points (k, 3)."""
    px = np.zeros((len(p), 3, 3))
    px[:, _SKEW_ROWS, _SKEW_COLS] = p[:, _SKEW_SOURCE] * _SKEW_SIGN
    return px


def contact_frames(normals: np.ndarray) -> np.ndarray:
    """Rotations (k, 3, 3) taking +z onto each normal: the minimal rotation (axis e3 × n).

    Closed form R = I + [a]× + [a]×²/(1 + n_z) with a = e3 × n, whose columns are the
    contact tangents t1, t2 and n. For n = ±z (|a| < 1e-6) the reference's choice:
    identity, or a half turn about y. Box contacts are mostly axis-aligned, so a set where
    every normal is ±z skips the closed form (its entries are overwritten anyway).
    """
    n = np.asarray(normals, dtype=float).reshape(-1, 3)
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    x, y, z = n[:, 0], n[:, 1], n[:, 2]
    s2 = x * x + y * y
    aligned = s2 < ALIGNED * ALIGNED
    R = np.empty((len(n), 3, 3))
    R[:, :, 2] = n
    R[:, 2, 0] = -x
    R[:, 2, 1] = -y
    if not aligned.all():
        # 1 + z, computed from x, y on the lower hemisphere to stay accurate near z = -1.
        one_plus_z = np.where(z >= 0.0, 1.0 + z, s2 / np.maximum(1.0 - z, 1e-300))
        inv = np.where(aligned, 0.0, 1.0 / np.where(aligned, 1.0, one_plus_z))
        off_diagonal = -x * y * inv
        R[:, 0, 0] = 1.0 - x * x * inv
        R[:, 1, 0] = off_diagonal
        R[:, 0, 1] = off_diagonal
        R[:, 1, 1] = 1.0 - y * y * inv
    if aligned.any():
        R[aligned] = np.where((z[aligned] > 0)[:, None, None], _UP, _DOWN)
    return R


def contact_jacobians(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Jacobians (k, 3, 6): rows are tangent x, tangent y, normal, in the contact frame."""
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    Rt = np.transpose(contact_frames(normals), (0, 2, 1))
    # ω × p = -[p]× ω, so J = [R_cᵀ, -R_cᵀ [p]×].
    px = _skew(p)
    J = np.empty((len(p), 3, 6))
    J[:, :, :3] = Rt
    J[:, :, 3:] = -Rt @ px
    return J


def jacobian_normal_rows(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """The normal rows (k, 6) of ``contact_jacobians``, without the tangent rows.

    A cs-only mode's velocity cone needs only these (9 in 10 projections while integrating).
    The same products as the full Jacobian's, through numpy's matmul as there: equal to them to
    rounding, and bit for bit where numpy picks the same matmul kernel for both shapes (not on
    every CPU); the tests compare them to rounding.
    """
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    n = np.asarray(normals, dtype=float).reshape(-1, 3)
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    aligned = n[:, 0] * n[:, 0] + n[:, 1] * n[:, 1] < ALIGNED * ALIGNED
    if aligned.any():  # the frame's third column is then exactly ±z
        n[aligned] = np.where((n[aligned, 2] > 0)[:, None], _UP[2], -_UP[2])
    px = _skew(p)
    out = np.empty((len(p), 6))
    out[:, :3] = n
    out[:, 3:] = (-n[:, None, :] @ px)[:, 0]
    return out


def normal_rows(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """The normal rows N (k, 6): N_i ξ = n_i · (v + ω × p_i), the separating velocity.

    Equal to the third row of the contact Jacobian, computed directly: [n; p × n].
    """
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    n = np.asarray(normals, dtype=float).reshape(-1, 3)
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    return np.hstack((n, np.cross(p, n)))
