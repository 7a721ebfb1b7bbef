"""Projection of a desired twist onto a contact mode's velocity cone (docs/algorithm.md §4.5).

ξ = argmin ½‖ξ - ξ*‖² s.t. A ξ = 0, G ξ ≥ 0 — the Euclidean projection onto the cone
K = {ξ ∈ null(A) : G ξ ≥ 0}. By Moreau's decomposition the projection is
z + P Gᵀ λ* with z = P ξ* (P the projector onto null(A)) and λ* the non-negative least
squares solution of min ‖-P Gᵀ λ - z‖. This is exact (active-set NNLS) and takes a
few tens of microseconds, where the reference calls a dense QP solver and silently
returns zero when it fails on rank-deficient rows (§13.3). Unweighted [v; ω] units,
as in the reference.
"""

from __future__ import annotations

import numpy as np

from hidex.contact.covectors import RANK_TOL
from hidex.contact.modes import is_full
from hidex.mechanics.constraints import velocity_constraints
from hidex.mechanics.nnls import nnls
from hidex.scene.types import Contacts


def null_space_projector(A: np.ndarray) -> np.ndarray:
    """Orthogonal projector (6, 6) onto {ξ : A ξ = 0}; handles dependent and duplicate rows."""
    if len(A) == 0:
        return np.eye(6)
    _, s, vt = np.linalg.svd(A, full_matrices=True)
    r = int(np.sum(s > RANK_TOL * max(1.0, s[0])))
    basis = vt[r:]
    return basis.T @ basis


_CONES: dict[tuple[bytes, tuple[int, ...]], tuple[np.ndarray, np.ndarray, bool]] = {}
_CONES_MAX = 8192


def cs_velocity_constraints(contacts: Contacts, mode: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """``velocity_constraints`` for a cs-only mode: held contacts' normal rows = 0, separating ones ≥ 0.

    The same rows as the general routine, picked with one mask instead of a loop over contacts;
    the projection asks cs-only modes for 9 in 10 steps (``tests/test_integration_fast_paths.py``
    checks the two agree).
    """
    if len(contacts) == 0:
        return np.zeros((0, 6)), np.zeros((0, 6))
    normal = contacts.jacobian_normal_rows
    separating = np.asarray(mode[: len(contacts)]) == 1
    A, G = normal[~separating], normal[separating]
    return A[np.any(A != 0, axis=1)], G[np.any(G != 0, axis=1)]


def _mode_cone(contacts: Contacts, mode: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray, bool]:
    """(P, G P, whether G is empty) of a mode at a contact configuration; cached because the
    object-frame contacts of a sliding or pivoting object repeat from step to step."""
    key = (contacts.key, mode)
    hit = _CONES.get(key)
    if hit is None:
        full = is_full(mode, len(contacts))
        A, G = velocity_constraints(contacts, mode) if full else cs_velocity_constraints(contacts, mode)
        P = null_space_projector(A)
        hit = (P, G @ P, len(G) == 0)
        if len(_CONES) >= _CONES_MAX:
            _CONES.clear()
        _CONES[key] = hit
    return hit


def project_velocity(xi_target: np.ndarray, contacts: Contacts, mode: tuple[int, ...]) -> np.ndarray:
    """Project a desired body twist onto the motions a mode allows (cs-only or full mode)."""
    P, Gp, unconstrained = _mode_cone(contacts, mode if type(mode) is tuple else tuple(mode))
    z = P @ np.asarray(xi_target, dtype=float)
    if unconstrained or (Gp @ z >= 0.0).all():
        return z
    lam, _ = nnls(-Gp.T, z)
    return z + Gp.T @ lam
