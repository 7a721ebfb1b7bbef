"""Contact manifolds for pairs involving a mesh (YCB objects, possibly non-convex).

Candidates are the object's vertices within the touch band of the environment part
(its exact signed distance and normal) plus the part's vertices within the band of
the object (point on the object surface, the object's inward normal). Candidates are
grouped by normal direction and each group is reduced to the convex hull of its
patch in the contact plane, so a mesh lying flat on a table reports the outline of
its footprint, not every tessellation vertex. The result is exact at the vertices
and only as fine as the tessellation between them (an edge crossing a face between
vertices is not seen).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from hidex.scene.bodies import Body, Placed
from hidex.scene.clipping import plane_basis

CLUSTER_COS = float(np.cos(np.radians(15.0)))  # normals closer than this share a contact patch


def _near(points: np.ndarray, body: Body, reach: float) -> np.ndarray:
    """Rows of local ``points`` inside ``body``'s bounding box grown by ``reach``."""
    return np.flatnonzero(np.all(np.abs(points - body.local_center) <= body.local_half + reach, axis=1))


def candidates(obj_at: Placed, env_at: Placed, band: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Object-frame (points, normals into the object, signed distances) within ``band``."""
    obj, env = obj_at.body, env_at.body
    rel = env_at.R.T @ obj_at.R
    t = env_at.R.T @ (obj_at.c - env_at.c)
    in_env = obj.vertices @ rel.T + t
    rows = _near(in_env, env, band)
    phi_e, grad_e = env.signed_distance(in_env[rows]) if len(rows) else (np.zeros(0), np.zeros((0, 3)))
    keep = phi_e <= band
    own_pts, own_nrm, own_d = obj.vertices[rows[keep]], grad_e[keep] @ rel, phi_e[keep]

    in_obj = (env.vertices - t) @ rel
    rows = _near(in_obj, obj, band)
    phi_o, grad_o = obj.signed_distance(in_obj[rows]) if len(rows) else (np.zeros(0), np.zeros((0, 3)))
    keep = phi_o <= band
    surface = in_obj[rows[keep]] - phi_o[keep, None] * grad_o[keep]
    return (
        np.vstack((own_pts, surface)),
        np.vstack((own_nrm, -grad_o[keep])),
        np.concatenate((own_d, phi_o[keep])),
    )


def reduce_patches(points: np.ndarray, normals: np.ndarray, distances: np.ndarray, tol: float) -> np.ndarray:
    """Indices of the convex-hull vertices of each normal cluster (deepest-first greedy clustering)."""
    order = np.argsort(distances, kind="stable")
    seeds: list[np.ndarray] = []
    members: list[list[int]] = []
    for i in order:
        for seed, group in zip(seeds, members):
            if normals[i] @ seed >= CLUSTER_COS:
                group.append(int(i))
                break
        else:
            seeds.append(normals[i])
            members.append([int(i)])
    keep: list[int] = []
    for group in members:
        keep.extend(_hull(points[group], normals[group], tol, group))
    return np.array(sorted(keep), dtype=int)


def _hull(points: np.ndarray, normals: np.ndarray, tol: float, index: list[int]) -> list[int]:
    """The members of one patch on its convex hull in the contact plane (both ends if collinear)."""
    if len(points) <= 2:
        return index
    mean = normals.sum(axis=0)
    e1, e2 = plane_basis(mean / np.linalg.norm(mean))
    flat = np.column_stack((points @ e1, points @ e2))
    try:
        hull = ConvexHull(flat)
        if hull.volume > tol * np.ptp(flat, axis=0).max():  # area above a sliver of width tol
            return [index[int(k)] for k in hull.vertices]
    except QhullError:
        pass
    spread = flat - flat.mean(axis=0)
    along = spread @ np.linalg.svd(spread, full_matrices=False)[2][0]
    return [index[int(np.argmin(along))], index[int(np.argmax(along))]]


def manifold(obj: Placed, env: Placed, touch: float, tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Object-frame (points, normals, distances): the hull vertices of each contact patch."""
    pts, nrm, dist = candidates(obj, env, touch)
    if len(pts) == 0:
        return pts, nrm, dist
    keep = reduce_patches(pts, nrm, dist, tol)
    return pts[keep], nrm[keep], dist[keep]


def separation(obj: Placed, env: Placed, reach: float) -> float:
    """Smallest vertex signed distance (negative = deepest vertex penetration); +inf beyond ``reach``."""
    _, _, dist = candidates(obj, env, reach)
    return float(dist.min()) if len(dist) else np.inf
