"""Sign vectors (covectors) of a central hyperplane arrangement, exactly, for small arrangements.

Contact modes are sign vectors: a cs mode is the sign pattern of the normal velocities
N ξ over the cone N ξ ≥ 0, a sliding mode adds the signs of the tangential velocities.
Both are covectors of the oriented matroid of the rows of a matrix G. We enumerate them
the way oriented-matroid theory builds them, without LPs and without a convex-hull
library (the reference uses qhull through the "modus" library and crashes on degenerate
input, B23):

1. cocircuits: reduce G to its row space (removing the lineality space), then every set
   of r-1 independent rows fixes a line through the origin; the signs of G along both
   directions of that line are a cocircuit;
2. every covector is a composition X∘Y (X where X is nonzero, else Y) of cocircuits
   conformal to it, so the closure of the cocircuits under composition is the full set.

Restricting to covectors that are non-negative on chosen rows (the separating normals)
only needs the cocircuits that are non-negative there. Written by hand because no
maintained Python library enumerates covectors; arrangements here have ≤ ~20 rows in
≤ 6 dimensions, so the subset enumeration is a few hundred small determinants.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np

RANK_TOL = 1e-9  # relative singular-value cut for the rank of the (row-normalised) arrangement
SIGN_TOL = 1e-7  # |g · u| below this (unit g, unit u) counts as zero

Covector = tuple[int, int]  # (bitmask of + entries, bitmask of - entries)


def _reduce_to_row_space(G: np.ndarray) -> np.ndarray:
    """Rows of G written in an orthonormal basis of their span (m, r)."""
    if G.size == 0:
        return np.zeros((len(G), 0))
    _, s, vt = np.linalg.svd(G, full_matrices=False)
    r = int(np.sum(s > RANK_TOL * max(1.0, s[0])))
    return G @ vt[:r].T


def _sign_masks(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per column of ``values`` (m, c), the + and - bitmasks over the m rows."""
    weights = 1 << np.arange(values.shape[0], dtype=np.int64)
    plus = (values > SIGN_TOL).T.astype(np.int64) @ weights
    minus = (values < -SIGN_TOL).T.astype(np.int64) @ weights
    return plus, minus


def cocircuits(G: np.ndarray) -> list[Covector]:
    """All cocircuits of the row arrangement of G (m, d), both orientations, sorted."""
    G = np.asarray(G, dtype=float)
    m = len(G)
    if m == 0:
        return []
    norms = np.linalg.norm(G, axis=1)
    G = np.where(norms[:, None] > 0, G / np.where(norms > 0, norms, 1.0)[:, None], 0.0)
    A = _reduce_to_row_space(G)
    r = A.shape[1]
    if r == 0:
        return []
    if r == 1:
        directions = np.array([[1.0]])
    else:
        subsets = np.array(list(combinations(range(m), r - 1)))
        sub = A[subsets]  # (S, r-1, r)
        # Null direction of each (r-1)×r block: the generalised cross product of its rows,
        # u_j = (-1)^j det(block without column j). Zero when the rows are dependent.
        cols = np.array([[c for c in range(r) if c != j] for j in range(r)])
        minors = sub[:, :, cols]  # (S, r-1, r, r-1)
        minors = np.transpose(minors, (0, 2, 1, 3))  # (S, r, r-1, r-1)
        u = np.linalg.det(minors) * np.where(np.arange(r) % 2 == 0, 1.0, -1.0)
        unorm = np.linalg.norm(u, axis=1)
        keep = unorm > 1e-9
        directions = u[keep] / unorm[keep, None]
    values = A @ directions.T  # (m, D)
    plus, minus = _sign_masks(values)
    found = set(zip(plus.tolist(), minus.tolist())) | set(zip(minus.tolist(), plus.tolist()))
    found.discard((0, 0))
    return sorted(found)


def compose(x: Covector, y: Covector) -> Covector:
    """x∘y: x's signs where x is nonzero, y's elsewhere."""
    support = x[0] | x[1]
    return x[0] | (y[0] & ~support), x[1] | (y[1] & ~support)


def covectors(G: np.ndarray, nonnegative: int = 0) -> set[Covector]:
    """Every covector of the rows of G whose entries in bitmask ``nonnegative`` are ≥ 0.

    Always contains the zero covector (ξ in the lineality space).
    """
    gens = [c for c in cocircuits(G) if c[1] & nonnegative == 0]
    found: set[Covector] = {(0, 0)}
    frontier = [(0, 0)]
    while frontier:
        nxt = []
        for x in frontier:
            for y in gens:
                z = compose(x, y)
                if z not in found:
                    found.add(z)
                    nxt.append(z)
        frontier = nxt
    return found


def signs(cov: Covector, m: int) -> tuple[int, ...]:
    """The covector as a tuple of -1/0/+1 over m rows."""
    plus, minus = cov
    return tuple(1 if plus >> i & 1 else (-1 if minus >> i & 1 else 0) for i in range(m))
