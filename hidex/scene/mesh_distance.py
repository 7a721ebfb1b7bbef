"""Exact point-to-mesh signed distance for possibly open, non-convex triangle meshes.

Hand-written because the library calls are ~1 ms per batch (trimesh ``closest_point``
and ``contains``), which the robot collision queries cannot afford, and because several
YCB meshes have non-manifold edges and flipped faces, where ray parity and local
pseudo-normal signs are wrong for ~0.5 % of points.

- Closest points are exact: a vertex KD-tree gives an upper bound on the distance, and
  only triangles whose centroid lies within that bound plus their own radius are tested.
  The few largest triangles (3 %) have a centroid tree of their own, so that their radius
  does not widen every query of the others.
- "Is the surface within r?" mostly needs no triangle: a vertex within r says yes, and
  no vertex within r plus the longest edge says no (every surface point lies within
  its triangle's longest edge of a vertex).
- The sign comes from the generalised winding number (Jacobson et al. 2013), which is
  robust to those defects. It costs O(triangles) per point, so it is cached on lazy
  grids: a point farther from the surface than half a cell diagonal has the sign of its
  nearest grid corner (the ball around it holds no surface). Each point uses the
  coarsest of several grids that allows this, since coarse grids have far fewer corners
  to evaluate; only points closer than half the finest cell's diagonal are evaluated
  exactly.
"""

from __future__ import annotations

import math

import numpy as np
import trimesh
from scipy.spatial import cKDTree

SIGN_GRID_CELLS = (4, 8, 16, 32, 64, 128)  # the sign grids: cells along the longest side of the mesh's box
LARGE_TRIANGLES = 97.0  # percentile of triangle radius above which triangles get their own centroid tree


def closest_on_triangles(p: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Closest points on triangles (a, b, c) to points p, all (K, 3).

    Ericson, Real-Time Collision Detection §5.1.5, vectorised: the Voronoi regions are
    applied in reverse of the book's test order, so the book's earlier tests win.
    """
    ab, ac, ap = b - a, c - a, p - a
    d1 = np.einsum("ij,ij->i", ab, ap)
    d2 = np.einsum("ij,ij->i", ac, ap)
    bp = p - b
    d3 = np.einsum("ij,ij->i", ab, bp)
    d4 = np.einsum("ij,ij->i", ac, bp)
    cp = p - c
    d5 = np.einsum("ij,ij->i", ab, cp)
    d6 = np.einsum("ij,ij->i", ac, cp)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = va + vb + vc
        out = a + ab * (vb / denom)[:, None] + ac * (vc / denom)[:, None]  # face interior
        regions = (
            ((va <= 0) & (d4 >= d3) & (d5 >= d6), lambda: b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))[:, None]),
            ((vb <= 0) & (d2 >= 0) & (d6 <= 0), lambda: a + ac * (d2 / (d2 - d6))[:, None]),
            ((d6 >= 0) & (d5 <= d6), lambda: c),
            ((vc <= 0) & (d1 >= 0) & (d3 <= 0), lambda: a + ab * (d1 / (d1 - d3))[:, None]),
            ((d3 >= 0) & (d4 <= d3), lambda: b),
            ((d1 <= 0) & (d2 <= 0), lambda: a),
        )
        for mask, point in regions:
            if mask.any():
                out = np.where(mask[:, None], point(), out)
    return out


class MeshDistance:
    """Signed distance, closest points and outward normals for one mesh (its local frame)."""

    def __init__(self, mesh: trimesh.Trimesh):
        self.vertices = np.asarray(mesh.vertices, dtype=float)
        self.triangles = np.asarray(mesh.triangles, dtype=float)  # (F, 3, 3)
        self.face_normals = np.asarray(mesh.face_normals, dtype=float)
        centroids = self.triangles.mean(axis=1)
        self._triangle_radius = np.linalg.norm(self.triangles - centroids[:, None], axis=2).max(axis=1)
        self.max_triangle_radius = float(self._triangle_radius.max())
        self._longest_edge = float(np.linalg.norm(self.triangles - np.roll(self.triangles, 1, axis=1), axis=2).max())
        self._centroids = centroids
        self._vertex_tree = cKDTree(self.vertices)
        cut = float(np.percentile(self._triangle_radius, LARGE_TRIANGLES))
        groups = [np.flatnonzero(self._triangle_radius <= cut), np.flatnonzero(self._triangle_radius > cut)]
        # (tree over the group's centroids, its triangle ids, its largest radius)
        self._centroid_trees = [(cKDTree(centroids[ids]), ids, float(self._triangle_radius[ids].max()))
                                for ids in groups if len(ids)]
        self._corners = [np.ascontiguousarray(self.triangles[:, k].T) for k in range(3)]  # 3 × (3, F)
        self.lower, self.upper = self.vertices.min(axis=0), self.vertices.max(axis=0)
        extent = float((self.upper - self.lower).max())
        self._sign_grids = [SignGrid(self.lower, self.upper, extent / n) for n in SIGN_GRID_CELLS]

    def closest(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(closest points (N,3), unsigned distances (N,), triangle index (N,))."""
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        bound, _ = self._vertex_tree.query(points)
        tri, owner = self._candidates(points, bound + 1e-12)
        t = self.triangles[tri]
        cand = closest_on_triangles(points[owner], t[:, 0], t[:, 1], t[:, 2])
        d2 = np.nan_to_num(((cand - points[owner]) ** 2).sum(axis=1), nan=np.inf)  # degenerate triangles
        order = np.lexsort((d2, owner))  # per point, nearest candidate first
        first = order[np.searchsorted(owner[order], np.arange(len(points)))]
        return cand[first], np.sqrt(d2[first]), tri[first]

    def near_surface(self, points: np.ndarray, radius: float) -> np.ndarray:
        """(N,) whether the surface comes closer than ``radius`` to each point (exact, cheaper than ``closest``).

        Only points with no vertex within ``radius`` but one within ``radius`` plus the
        longest edge look at triangles.
        """
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        vertex, _ = self._vertex_tree.query(points, distance_upper_bound=radius + self._longest_edge)
        near = vertex < radius
        unsure = np.flatnonzero(~near & np.isfinite(vertex))
        if len(unsure):
            queried = points[unsure]
            tri, owner = self._candidates(queried, np.full(len(queried), radius))
            t = self.triangles[tri]
            cand = closest_on_triangles(queried[owner], t[:, 0], t[:, 1], t[:, 2])
            close = ((cand - queried[owner]) ** 2).sum(axis=1) < radius * radius
            near[unsure] = np.bincount(owner[close], minlength=len(queried)) > 0
        return near

    def _candidates(self, points: np.ndarray, reach: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(triangle, owning point) pairs that may come within ``reach`` of the point: the
        triangle's centroid lies within ``reach`` plus the triangle's radius."""
        tris, owners = [], []
        for tree, ids, radius in self._centroid_trees:
            lists = tree.query_ball_point(points, reach + radius)
            counts = np.fromiter((len(c) for c in lists), dtype=int, count=len(points))
            tris.append(ids[np.fromiter((i for c in lists for i in c), dtype=int, count=int(counts.sum()))])
            owners.append(np.repeat(np.arange(len(points)), counts))
        tri, owner = np.concatenate(tris), np.concatenate(owners)
        gap = reach[owner] + self._triangle_radius[tri]
        keep = ((points[owner] - self._centroids[tri]) ** 2).sum(axis=1) <= gap * gap
        return tri[keep], owner[keep]

    def winding_numbers(self, points: np.ndarray) -> np.ndarray:
        """Generalised winding number of each point: ≈1 inside, ≈0 outside (exact, O(F) each)."""
        (ax0, ay0, az0), (bx0, by0, bz0), (cx0, cy0, cz0) = self._corners
        out = np.empty(len(points))
        for i, (px, py, pz) in enumerate(np.asarray(points, dtype=float)):
            ax, ay, az = ax0 - px, ay0 - py, az0 - pz
            bx, by, bz = bx0 - px, by0 - py, bz0 - pz
            cx, cy, cz = cx0 - px, cy0 - py, cz0 - pz
            la = np.sqrt(ax * ax + ay * ay + az * az)
            lb = np.sqrt(bx * bx + by * by + bz * bz)
            lc = np.sqrt(cx * cx + cy * cy + cz * cz)
            det = ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx)
            den = la * lb * lc + (ax * bx + ay * by + az * bz) * lc + (bx * cx + by * cy + bz * cz) * la
            den += (cx * ax + cy * ay + cz * az) * lb
            out[i] = np.arctan2(det, den).sum() / (2.0 * math.pi)
        return out

    def inside(self, points: np.ndarray, distances: np.ndarray) -> np.ndarray:
        """Inside test, given each point's distance to the surface or a lower bound on it.

        Outside the vertices' bounding box every triangle lies on one side of the point, so
        its winding number is below 1/2.
        """
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        result = np.zeros(len(points), dtype=bool)
        todo = np.all((points > self.lower) & (points < self.upper), axis=1)
        for grid in self._sign_grids:
            use = np.flatnonzero(todo & (distances > grid.reach))
            if len(use):
                result[use] = grid.signs(points[use], self.winding_numbers)
                todo[use] = False
        if todo.any():
            result[todo] = self.winding_numbers(points[todo]) > 0.5
        return result

    def signed_distance(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(signed distance (N,), closest points (N,3), unit outward normal (N,3)).

        The normal points from the closest point to the query (flipped inside), or is
        the triangle normal where the query lies on the surface.
        """
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        closest, dist, tri = self.closest(points)
        inside = self.inside(points, dist)
        normal = self.face_normals[tri].copy()
        away = dist > 1e-12 * (1.0 + self.max_triangle_radius)
        sign = np.where(inside, -1.0, 1.0)
        normal[away] = (points[away] - closest[away]) / dist[away, None] * sign[away, None]
        return sign * dist, closest, normal


class SignGrid:
    """Inside signs at the corners of one grid over the mesh's box, evaluated when first asked."""

    def __init__(self, lower: np.ndarray, upper: np.ndarray, cell: float):
        self.lower, self.cell = lower, cell
        self.reach = 0.5 * math.sqrt(3.0) * cell  # a point is never farther from its nearest corner
        shape = np.ceil((upper - lower) / cell).astype(int) + 1
        self._inside = np.full(tuple(shape), -1, dtype=np.int8)  # -1 unknown, 0 out, 1 in

    def signs(self, points: np.ndarray, winding_numbers) -> np.ndarray:
        """Inside sign of each point's nearest corner (points within the box)."""
        idx = np.rint((points - self.lower) / self.cell).astype(int)
        known = self._inside[idx[:, 0], idx[:, 1], idx[:, 2]]
        todo = known < 0
        if todo.any():
            fresh = np.unique(idx[todo], axis=0)
            values = (winding_numbers(self.lower + fresh * self.cell) > 0.5).astype(np.int8)
            self._inside[fresh[:, 0], fresh[:, 1], fresh[:, 2]] = values
            known = self._inside[idx[:, 0], idx[:, 1], idx[:, 2]]
        return known == 1
