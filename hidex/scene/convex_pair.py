"""Contact manifolds between convex primitives with curved surfaces (cylinders, ellipsoids).

The contact normal is the best of a candidate set of axes, scored by the support-
function gap ``sep(u) = -h_obj(-u) - h_env(u)`` (exact for every axis, a lower bound on
the distance): both bodies' face normals, the crosses of their straight edges, and
python-fcl's GJK/EPA direction for contacts no finite axis set covers (a rim on an
edge, an ellipsoid on a corner). Face axes win ties, so a cylinder standing on a
table gets the exact +z normal and depth rather than fcl's ~1e-5-accurate ones.
Each body then gives its support feature along the normal within the touch band
(face/cap polygon, edge/side segment or point), and the lower-dimensional feature
is clipped against the other one in the contact plane.
"""

from __future__ import annotations

import numpy as np

from hidex.scene.bodies import POINT, POLYGON, SEGMENT, Placed
from hidex.scene.clipping import clip, closest_between_segments, half_planes, plane_basis, simplify
from hidex.scene.fcl_bridge import signed_distance

PARALLEL = 1e-6  # sine of the angle below which two directions count as parallel
PROJECTION_STEPS = 50  # alternating projections polishing GJK's separated witness points


def candidate_axes(obj: Placed, env: Placed, extra: np.ndarray | None) -> np.ndarray:
    """Unit axes, each followed by its negation, in order of preference."""
    faces = [env.body.face_axes(env.R), obj.body.face_axes(obj.R)]
    edges_e, edges_o = env.body.edge_directions(env.R), obj.body.edge_directions(obj.R)
    crosses = np.cross(edges_e[:, None, :], edges_o[None, :, :]).reshape(-1, 3)
    length = np.linalg.norm(crosses, axis=1)
    crosses = crosses[length > PARALLEL] / length[length > PARALLEL, None]
    axes = np.vstack(faces + [crosses] + ([extra[None]] if extra is not None else []))
    both = np.empty((2 * len(axes), 3))
    both[0::2], both[1::2] = axes, -axes
    return both


def best_axis(obj: Placed, env: Placed, extra: np.ndarray | None, tol: float) -> tuple[np.ndarray, float]:
    """(unit normal from the environment into the object, signed separation along it)."""
    axes = candidate_axes(obj, env, extra)
    sep = -obj.body.support(obj.R, obj.c, -axes) - env.body.support(env.R, env.c, axes)
    k = int(np.flatnonzero(sep >= sep.max() - tol)[0])  # the most preferred near-best axis
    return axes[k], float(sep[k])


def _project(placed: Placed, x: np.ndarray) -> np.ndarray:
    """The closest surface point of ``placed`` to the world point ``x``."""
    local = placed.local(x[None])
    phi, grad = placed.body.signed_distance(local)
    return placed.c + placed.R @ (local[0] - phi[0] * grad[0])


def closest_pair(obj: Placed, env: Placed, tol: float) -> tuple[np.ndarray | None, float, np.ndarray]:
    """(unit normal from environment into object or None, signed distance, object witness point).

    GJK/EPA (python-fcl) gives the pair; when separated, its witness points (off by
    ~1e-3 rad in direction) are polished by alternating projections between the two
    convex bodies, which converge to the exact closest pair.
    """
    d, p_obj, p_env = signed_distance(obj.fcl.place(obj.R, obj.c), env.fcl)
    if d > 0.0:
        for _ in range(PROJECTION_STEPS):
            moved = _project(obj, p_env)
            p_env = _project(env, moved)
            done = np.linalg.norm(moved - p_obj) <= tol * 1e-6
            p_obj = moved
            if done:
                break
        d = float(np.linalg.norm(p_obj - p_env))
    gap = (p_obj - p_env) * (1.0 if d >= 0.0 else -1.0)
    length = float(np.linalg.norm(gap))
    return (gap / length if length > 1e-12 else None), d, p_obj


def manifold(obj: Placed, env: Placed, touch: float, tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Object-frame (points, normals, distances) of one convex pair; empty beyond ``touch``."""
    direction, pair_dist, witness = closest_pair(obj, env, tol)
    u, sep = best_axis(obj, env, direction, tol)
    if sep > touch:
        return _empty()
    allowance = touch - sep
    env_pts, env_dim = env.body.feature(env.R, env.c, u, allowance)
    obj_pts, obj_dim = obj.body.feature(obj.R, obj.c, -u, allowance)
    if env_dim >= obj_dim:
        w, ref, ref_dim, inc = u, env_pts, env_dim, obj_pts
        offset = float(env.body.support(env.R, env.c, u[None])[0])
    else:
        w, ref, ref_dim, inc = -u, obj_pts, obj_dim, env_pts
        offset = float(obj.body.support(obj.R, obj.c, -u[None])[0])
    world = _clip_features(w, offset, ref, ref_dim, inc, tol)
    heights = world @ w - offset
    keep = heights <= touch
    world, heights = world[keep], heights[keep]
    if env_dim < obj_dim:
        world = world - heights[:, None] * w  # the environment points, projected onto the object's face
    if len(world) == 0:
        if pair_dist > touch or direction is None:
            return _empty()
        world, heights, u = witness[None], np.array([pair_dist]), direction
    points = (world - obj.c) @ obj.R
    return points, np.tile(u @ obj.R, (len(points), 1)), heights


def _clip_features(w: np.ndarray, offset: float, ref: np.ndarray, ref_dim: int, inc: np.ndarray, tol: float) -> np.ndarray:
    """World points of the incident feature inside the reference feature's extent."""
    if ref_dim == SEGMENT and len(inc) == 2:
        a, b = ref[1] - ref[0], inc[1] - inc[0]
        if np.linalg.norm(np.cross(a, b)) > PARALLEL * np.linalg.norm(a) * np.linalg.norm(b):
            return np.array([closest_between_segments(inc[0], inc[1], ref[0], ref[1])[0]])
    if ref_dim == POINT:
        return inc
    e1, e2 = plane_basis(w)
    subject = [(float(p @ e1), float(p @ e2), float(p @ w - offset)) for p in inc]
    flat = [(float(p @ e1), float(p @ e2)) for p in ref]
    if ref_dim == POLYGON:
        planes = half_planes(flat)
    else:  # a segment: keep what lies between the planes through its two ends
        du, dv = flat[1][0] - flat[0][0], flat[1][1] - flat[0][1]
        length = float(np.hypot(du, dv))
        du, dv = du / length, dv / length
        planes = [(du, dv, du * flat[1][0] + dv * flat[1][1]), (-du, -dv, -(du * flat[0][0] + dv * flat[0][1]))]
    kept = simplify(clip(subject, planes, tol), tol) if len(subject) > 2 else clip(subject, planes, tol)
    if not kept:
        return np.zeros((0, 3))
    k = np.array(kept)
    return k[:, :1] * e1 + k[:, 1:2] * e2 + (k[:, 2:3] + offset) * w


def separation(obj: Placed, env: Placed, tol: float) -> float:
    """Signed separation of a convex pair (negative = penetration depth)."""
    return best_axis(obj, env, closest_pair(obj, env, tol)[0], tol)[1]


def _empty() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0)
