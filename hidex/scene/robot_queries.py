"""Collision queries for robot bodies (fingertip spheres, finger rods), vectorised over bodies.

"Collide" means penetrating deeper than the scene tolerance, so a fingertip resting
exactly on a surface does not collide. Spheres use the exact signed distance of their
centres. Rods are finite cylinders, shrunk by the tolerance; against boxes a
separating-axis test over 7 axes (box faces, rod axis, rod axis × box edges) settles
every rod it can prove separated, and only the rest go to python-fcl
(GJK), which also handles curved targets. A rod lying wholly inside a mesh crosses
no triangle, so for meshes the rod centre's inside test is added.
"""

from __future__ import annotations

import math

import numpy as np

from hidex.geometry.rotation import rotation_to_align_z
from hidex.scene.bodies import BoxBody, MeshBody, Placed
from hidex.scene.fcl_bridge import FclBody, collide
from hidex.scene.sdf import box_distance


def near_box(target: Placed, points: np.ndarray, reach: float) -> np.ndarray:
    """Rows of world ``points`` inside the target's world bounding box grown by ``reach``."""
    return np.flatnonzero(np.all((points >= target.lo - reach) & (points <= target.hi + reach), axis=1))


def point_distances(target: Placed, points: np.ndarray, reach: float = np.inf) -> np.ndarray:
    """Signed distances of world points to the target; +inf where beyond its box grown by ``reach``."""
    out = np.full(len(points), np.inf)
    rows = near_box(target, points, reach) if np.isfinite(reach) else np.flatnonzero(np.isfinite(points).all(axis=1))
    if len(rows):
        out[rows] = target.body.signed_distance(target.local(points[rows]))[0]
    return out


def spheres_hit(target: Placed, centres: np.ndarray, limit: float) -> np.ndarray:
    """(N,) whether each centre's signed distance to the target is below ``limit``.

    For meshes the sign is only needed where the surface is farther than ``limit``, so
    the exact distance is never computed.
    """
    if not isinstance(target.body, MeshBody):
        return point_distances(target, centres, limit) < limit
    out = np.zeros(len(centres), dtype=bool)
    rows = near_box(target, centres, limit)
    if len(rows):
        local = target.local(centres[rows])
        near = target.body.distance.near_surface(local, limit)
        far = ~near
        near[far] = target.body.distance.inside(local[far], np.full(int(far.sum()), limit))
        out[rows] = near
    return out


class BoxStack:
    """The environment's boxes stacked, for point distances to all of them in one numpy pass."""

    def __init__(self, placed: list[Placed], rows: list[int]):
        self.rotations = np.array([placed[i].R for i in rows]).reshape(-1, 3, 3)
        self.centres = np.array([placed[i].c for i in rows]).reshape(-1, 3)
        self.halves = np.array([placed[i].body.half for i in rows]).reshape(-1, 3)

    def distances(self, points: np.ndarray) -> np.ndarray:
        """(N,) smallest signed distance of each point over the boxes (+inf without boxes)."""
        if len(self.centres) == 0:
            return np.full(len(points), np.inf)
        local = np.einsum("mnj,mjk->mnk", points[None] - self.centres[:, None], self.rotations)
        phi = box_distance(local.reshape(-1, 3), np.repeat(self.halves, len(points), axis=0))
        return phi.reshape(len(self.centres), len(points)).min(axis=0)


def _separated_from_box(target: Placed, centres: np.ndarray, axes: np.ndarray, radius: float, half_length: float) -> np.ndarray:
    """(N,) True where one of 7 axes (box faces, rod axis, rod axis × box edges) proves the rod clear.

    Plain floats per rod after one numpy change of frame: a rod is ~7 axes of scalar
    work, far below the ~40 numpy calls a vectorised version costs at these sizes.
    """
    h0, h1, h2 = target.body.half.tolist()
    out = np.zeros(len(centres), dtype=bool)
    for n, ((d0, d1, d2), (a0, a1, a2)) in enumerate(zip(target.local(centres).tolist(), (axes @ target.R).tolist())):
        out[n] = (
            abs(d0) - h0 - half_length * abs(a0) - radius * math.sqrt(max(0.0, 1.0 - a0 * a0)) >= 0.0
            or abs(d1) - h1 - half_length * abs(a1) - radius * math.sqrt(max(0.0, 1.0 - a1 * a1)) >= 0.0
            or abs(d2) - h2 - half_length * abs(a2) - radius * math.sqrt(max(0.0, 1.0 - a2 * a2)) >= 0.0
            or abs(d0 * a0 + d1 * a1 + d2 * a2) - h0 * abs(a0) - h1 * abs(a1) - h2 * abs(a2) - half_length >= 0.0
            or any(
                abs(du * uu + dv * vv) - hu * abs(uu) - hv * abs(vv) - radius * length >= 0.0
                for du, dv, uu, vv, hu, hv, length in (  # u = axis × e_k, unnormalised: |u| = length
                    (d1, d2, a2, -a1, h1, h2, math.hypot(a1, a2)),
                    (d2, d0, a0, -a2, h2, h0, math.hypot(a2, a0)),
                    (d0, d1, a1, -a0, h0, h1, math.hypot(a0, a1)),
                )
                if length > 1e-9
            )
        )
    return out


def rods_collide(
    target: Placed, centres: np.ndarray, axes: np.ndarray, radius: float, half_length: float, rod_geometry
) -> np.ndarray:
    """(N,) whether each rod (already shrunk by the tolerance) overlaps the target."""
    out = np.zeros(len(centres), dtype=bool)
    rows = near_box(target, centres, float(np.hypot(radius, half_length)))
    if len(rows) and isinstance(target.body, BoxBody):
        rows = rows[~_separated_from_box(target, centres[rows], axes[rows], radius, half_length)]
    for i in rows:
        rod = FclBody(rod_geometry, rotation_to_align_z(axes[i]), centres[i])
        out[i] = collide(rod, target.fcl)
    if isinstance(target.body, MeshBody):  # no triangle crosses these rods: inside or out as a whole
        rest = rows[~out[rows]]
        if len(rest):
            clear = np.full(len(rest), min(radius, half_length))  # the surface is at least this far
            out[rest] = target.body.distance.inside(target.local(centres[rest]), clear)
    return out
