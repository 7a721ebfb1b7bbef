"""Contact modes of the object's environment contacts (docs/algorithm.md §4.2–§4.3).

- A **cs mode** is a tuple of k entries, 0 = contacting (maintained), 1 = separating.
- A **full mode** is a tuple of 3k entries: the cs mode, then per contact the signs
  (-1/0/+1) of its tangential velocity along the contact-frame x and y axes; a
  contacting contact with (0, 0) sticks, otherwise it slides. Separating contacts have
  (0, 0).
- A cs-only mode (k entries) used as an integration mode leaves sliding free.

Enumeration is exact (see ``covectors``) and cached per contact configuration, since the
planner asks again for the same contacts along a path.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from hidex.contact import covectors as cov
from hidex.contact.frames import contact_jacobians, normal_rows
from hidex.contact.types import Contacts

CsMode = tuple[int, ...]
FullMode = tuple[int, ...]
VELOCITY_SIGN_TOL = 1e-3  # the reference's threshold for reading a mode off a velocity
CACHE_DIGITS = 9  # contact configurations equal to this many decimals share a cached result


def _mode_order(mode: CsMode) -> tuple:
    """All-contacting first, then by number of separating contacts, then lexicographic."""
    return (sum(mode), mode)


def cs_modes_of_rows(N: np.ndarray) -> list[CsMode]:
    """Feasible cs modes of normal rows N (k, 6): sign patterns of the faces of {ξ : N ξ ≥ 0}."""
    k = len(N)
    if k == 0:
        return [()]
    everything = (1 << k) - 1
    found = cov.covectors(N, nonnegative=everything)
    modes = {tuple(1 if plus >> i & 1 else 0 for i in range(k)) for plus, _ in found}
    return sorted(modes, key=_mode_order)


@lru_cache(maxsize=8192)
def _cs_modes_cached(key: bytes, k: int) -> tuple[CsMode, ...]:
    N = np.frombuffer(key, dtype=float).reshape(k, 6)
    return tuple(cs_modes_of_rows(N))


def cs_modes(contacts: Contacts) -> list[CsMode]:
    """Every feasible contacting/separating mode of ``contacts``, deterministic order."""
    N = normal_rows(contacts.points, contacts.normals)
    return list(_cs_modes_cached(np.round(N, CACHE_DIGITS).tobytes(), len(N)))


def _null_space(A: np.ndarray, dim: int = 6) -> np.ndarray:
    """Orthonormal basis (dim, d) of {ξ : A ξ = 0}."""
    if len(A) == 0:
        return np.eye(dim)
    _, s, vt = np.linalg.svd(A, full_matrices=True)
    r = int(np.sum(s > cov.RANK_TOL * max(1.0, s[0])))
    return vt[r:].T


def sliding_modes_of(points: np.ndarray, normals: np.ndarray, cs: CsMode) -> list[FullMode]:
    """All full modes extending cs mode ``cs``: the sticking/sliding sign patterns of the
    contacting contacts' tangential velocities over {N_c ξ = 0, N_s ξ > 0} (Huang et al. 2020).
    """
    k = len(cs)
    J = contact_jacobians(points, normals)
    contacting = [i for i in range(k) if cs[i] == 0]
    separating = [i for i in range(k) if cs[i] == 1]
    Q = _null_space(J[contacting, 2, :] if contacting else np.zeros((0, 6)))
    if Q.shape[1] == 0:
        return [tuple(cs) + (0,) * (2 * k)] if not separating else []
    rows_sep = J[separating, 2, :] @ Q
    rows_tan = J[contacting][:, :2, :].reshape(-1, 6) @ Q
    G = np.vstack((rows_sep, rows_tan))
    ns = len(separating)
    sep_mask = (1 << ns) - 1
    out = []
    for c in cov.covectors(G, nonnegative=sep_mask):
        if c[0] & sep_mask != sep_mask:  # separating contacts must separate strictly
            continue
        s = cov.signs(c, len(G))[ns:]
        ss = [0] * (2 * k)
        for j, i in enumerate(contacting):
            ss[2 * i], ss[2 * i + 1] = s[2 * j], s[2 * j + 1]
        out.append(tuple(cs) + tuple(ss))
    return sorted(out, key=lambda m: (sum(1 for i in contacting if m[k + 2 * i] or m[k + 2 * i + 1]), m[k:]))


def full_modes(contacts: Contacts, enumerate_sliding: bool = False) -> list[FullMode]:
    """Full modes of ``contacts``.

    With ``enumerate_sliding`` every sticking/sliding pattern of every cs mode (the complete
    enumeration the reference has but never uses); otherwise the reference's two per cs mode
    (all-sticking and the cs-only mode, §7.4) — the all-sticking ones are returned here, the
    cs-only ones are the cs modes themselves.
    """
    modes = cs_modes(contacts)
    if not enumerate_sliding:
        return [all_sticking(m) for m in modes]
    out: list[FullMode] = []
    for m in modes:
        out.extend(sliding_modes_of(contacts.points, contacts.normals, m))
    return out


def all_sticking(cs: CsMode) -> FullMode:
    return tuple(cs) + (0,) * (2 * len(cs))


def is_full(mode: tuple[int, ...], k: int) -> bool:
    return len(mode) == 3 * k and k > 0


def has_sliding(mode: tuple[int, ...], k: int) -> bool:
    """Does a mode of k contacts have a sliding contact? (Only a full mode can: cs-only ones stick.)"""
    return len(mode) == 3 * k and any(mode[k:])


def mode_from_velocity(contacts: Contacts, xi: np.ndarray, tol: float = VELOCITY_SIGN_TOL) -> FullMode:
    """The full mode a body twist realises at ``contacts`` (reference threshold 1e-3)."""
    k = len(contacts)
    if k == 0:
        return ()
    v = contacts.jacobians @ xi  # (k, 3)
    cs = tuple(int(x > tol) for x in v[:, 2])
    ss = []
    for i in range(k):
        tx, ty = v[i, 0], v[i, 1]
        if cs[i] == 1 or np.hypot(tx, ty) < tol:
            ss += [0, 0]
        else:
            ss += [int(np.sign(tx)) if abs(tx) > tol else 0, int(np.sign(ty)) if abs(ty) > tol else 0]
    return cs + tuple(ss)


def with_cs(full: FullMode, cs: CsMode) -> FullMode:
    """``full`` with its cs part replaced; newly separating contacts get (0, 0) sliding signs."""
    k = len(cs)
    ss = list(full[k:])
    for i in range(k):
        if cs[i] == 1:
            ss[2 * i] = ss[2 * i + 1] = 0
    return tuple(cs) + tuple(ss)


def conservative_cs(a: CsMode, b: CsMode) -> CsMode:
    """Separating only where both modes separate (Level 2's conservative reading)."""
    return tuple(int(x == 1 and y == 1) for x, y in zip(a, b))


def conservative_mode_from_velocity(contacts: Contacts, reference: CsMode, xi: np.ndarray) -> FullMode:
    """``mode_from_velocity``, but contacts the reference mode holds stay contacting (sticking)."""
    full = list(mode_from_velocity(contacts, xi))
    k = len(contacts)
    for i in range(k):
        if full[i] == 1 and reference[i] == 0:
            full[i] = 0
    return tuple(full)
