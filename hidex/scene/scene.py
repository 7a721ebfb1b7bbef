"""The scene: one object among fixed environment parts, and every geometric query on it.

``contacts(pose)`` is the planner's innermost query (one per integration step), so the
scene precomputes everything per part (placement, world bounding box, box data as
float tuples) and per query does one bounding-box rejection, then dispatches each
surviving pair to the routine that is exact for it:

- object box vs environment box → ``box_box`` (separating axes + face clipping);
- other convex primitive pairs → ``convex_pair`` (support-function axes + features);
- any pair with a mesh → ``vertex_pair`` (vertices in the touch band, hull per patch).

Tolerances scale with the object's bounding radius ``scale``: near-duplicate contacts
closer than ``1e-6·scale`` are merged, and robot bodies penetrating less than
``1e-6·scale`` do not collide. Both sit far above the round-off of the clipping
(~1e-15·scale) and far below any distance the planner resolves (its contact
thresholds start at 1e-4).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import fcl
import numpy as np

from hidex.errors import HidexError
from hidex.geometry.shapes import Box, Shape
from hidex.scenario.model import EnvironmentPart, Scenario
from hidex.scene import box_box, convex_pair, vertex_pair
from hidex.scene.bodies import BoxBody, Placed, make_body
from hidex.scene.clipping import distinct_rows
from hidex.scene.robot_queries import BoxStack, point_distances, rods_collide, spheres_hit
from hidex.scene.types import Contacts
from hidex.tolerances import PROJECTION

RELATIVE_TOLERANCE = 1e-6  # merge / collision tolerance, times the object's bounding radius
MAX_TOUCH_DISTANCE = PROJECTION  # the planner's projection tolerance (docs/algorithm.md §3); the band must stay below
TOUCH_FRACTION = 0.01  # default band: 1 % of the object's thinnest extent, at most 0.01


def default_touch_distance(shape: Shape) -> float:
    """The touch band for an object: 0.01, or 1 % of its thinnest extent for small objects.

    The planner's thresholds are absolute (docs/algorithm.md §3: projection succeeds within
    0.02) and the shipped objects are 0.5–20 units across, where 0.01 is the top of the
    suggested 0.005–0.01·L band. A small object would see a fixed 0.01 band reach
    across a sizeable part of itself, so the band shrinks with its thinnest side.
    """
    body = make_body(shape)
    return min(0.01, TOUCH_FRACTION * float(2.0 * body.local_half.min()))


def _parse_pose(pose) -> tuple[box_box.Mat, box_box.Vec]:
    """(rotation as row tuples, position) of a pose, in plain floats for the hot path."""
    try:
        x, y, z, qx, qy, qz, qw = pose.tolist() if isinstance(pose, np.ndarray) else (float(v) for v in pose)
    except (TypeError, ValueError):
        raise HidexError(f"pose {pose!r} is not a valid [x, y, z, qx, qy, qz, qw] pose") from None
    n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if not (n > 0.0 and math.isfinite(n) and math.isfinite(x + y + z)):
        raise HidexError(f"pose {list(pose)} is not a valid [x, y, z, qx, qy, qz, qw] pose")
    qx, qy, qz, qw = qx / n, qy / n, qz / n, qw / n
    xx, yy, zz, xy, xz, yz = qx * qx, qy * qy, qz * qz, qx * qy, qx * qz, qy * qz
    wx, wy, wz = qw * qx, qw * qy, qw * qz
    R = (
        (1.0 - 2.0 * (yy + zz), 2.0 * (xy - wz), 2.0 * (xz + wy)),
        (2.0 * (xy + wz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - wx)),
        (2.0 * (xz - wy), 2.0 * (yz + wx), 1.0 - 2.0 * (xx + yy)),
    )
    return R, (x, y, z)


OBJECT_HIT_CACHE = 200_000  # memoised object-frame robot-body answers before the cache starts over


class Scene:
    """The object's shape, the fixed environment, and the contact and collision queries."""

    def __init__(self, parts: Sequence[EnvironmentPart], object_shape: Shape, touch_distance: float = 0.01):
        if not 0.0 < touch_distance < MAX_TOUCH_DISTANCE:
            raise HidexError(f"touch_distance must be in (0, {MAX_TOUCH_DISTANCE}), got {touch_distance}")
        self.parts = tuple(parts)
        self.touch_distance = float(touch_distance)
        self.object_shape = object_shape
        self.object_body = make_body(object_shape)
        self.scale = float(self.object_body.radius)
        self.object_radius = self.scale  # bounding radius about the object's origin (SceneQueries)
        self.tolerance = RELATIVE_TOLERANCE * self.scale
        self._half = tuple(float(v) for v in self.object_body.half) if isinstance(object_shape, Box) else None
        self._object_box = (tuple(self.object_body.local_center.tolist()), tuple(self.object_body.local_half.tolist()))
        self._placed = []
        for part in self.parts:
            try:
                R, c = _parse_pose(part.pose)
            except HidexError as error:
                raise HidexError(f"environment part {part.name!r}: {error}") from None
            self._placed.append(Placed(make_body(part.shape), np.array(R), np.array(c)))
        self._bounds = [(tuple(p.lo.tolist()), tuple(p.hi.tolist())) for p in self._placed]
        boxes = [i for i, p in enumerate(self._placed) if isinstance(p.body, BoxBody)]
        self._env_boxes = BoxStack(self._placed, boxes)
        self._box_pairs = [self._box_part(i) for i in boxes] if isinstance(object_shape, Box) else []
        paired = {p.index for p in self._box_pairs}
        self._other = [i for i in range(len(self.parts)) if i not in paired]
        self._other_env = [i for i in range(len(self.parts)) if i not in boxes]
        self._rod_geometry: dict[tuple[float, float], tuple[fcl.Cylinder, float]] = {}
        # Whether a robot body hits the object depends only on where it is in the object's frame,
        # and a fingertip on surface point i is always at the same place there: cache the answers
        # (they cost ~40 ms for a mesh object's inside test, µs for a lookup).
        self._object_hits: dict[tuple, bool] = {}

    @classmethod
    def from_scenario(cls, s: Scenario) -> "Scene":
        return cls(s.environment, s.object.shape, default_touch_distance(s.object.shape))

    def _box_part(self, index: int) -> box_box.BoxPart:
        placed = self._placed[index]
        R = tuple(tuple(float(v) for v in row) for row in placed.R)
        return box_box.BoxPart(
            index, R, tuple(float(v) for v in placed.c), tuple(float(v) for v in placed.body.half),
            aligned=bool(np.array_equal(placed.R, np.eye(3))),
        )

    # ------------------------------------------------------------------ object ↔ environment

    def _object_at(self, pose) -> Placed:
        R, c = _parse_pose(pose)
        return Placed(self.object_body, np.array(R), np.array(c))

    def _near_parts(self, R: box_box.Mat, c: box_box.Vec, reach: float) -> list[bool]:
        """Per part: does its bounding box come within ``reach`` of the object's?

        Plain floats: for the ≤ 20 parts of a scene this beats a numpy pass (~3 vs ~10 µs).
        """
        (l0, l1, l2), (h0, h1, h2) = self._object_box
        lo, hi = [], []
        for k in range(3):
            Rk = R[k]
            centre = c[k] + Rk[0] * l0 + Rk[1] * l1 + Rk[2] * l2
            half = abs(Rk[0]) * h0 + abs(Rk[1]) * h1 + abs(Rk[2]) * h2 + reach
            lo.append(centre - half)
            hi.append(centre + half)
        return [
            lo[0] <= p_hi[0] and lo[1] <= p_hi[1] and lo[2] <= p_hi[2]
            and hi[0] >= p_lo[0] and hi[1] >= p_lo[1] and hi[2] >= p_lo[2]
            for p_lo, p_hi in self._bounds
        ]

    def _pair(self, obj: Placed, index: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        env = self._placed[index]
        if obj.body.convex and env.body.convex:
            return convex_pair.manifold(obj, env, self.touch_distance, self.tolerance)
        return vertex_pair.manifold(obj, env, self.touch_distance, self.tolerance)

    def contacts(self, pose) -> Contacts:
        """The full contact manifold at object ``pose``: every point within the touch band.

        Object-frame points on the object surface, unit normals from the environment into
        the object, signed distances (positive separated, negative penetrating), part
        indices. Ordered by part, then by object-frame position; near-duplicates merged.
        """
        R, c = _parse_pose(pose)
        touch, tol = self.touch_distance, self.tolerance
        near = self._near_parts(R, c, touch)
        found: list[tuple[int, list, list, list]] = []  # (part, points, normals, distances)
        obj = None
        for part in self._box_pairs:
            if not near[part.index]:
                continue
            axis = box_box.separating_axis(R, c, self._half, part, touch, tol)
            if axis is None:
                continue
            kept, normal = box_box.manifold(self._half, part.half, axis, touch, tol)
            if kept:
                found.append((part.index, [p for p, _ in kept], [normal] * len(kept), [d for _, d in kept]))
                continue
            obj = obj or self._object_at(pose)  # separated corner to corner: no face or edge axis sees it
            found.append((part.index, *(v.tolist() for v in self._closest_point_contact(obj, part.index))))
        for index in (i for i in self._other if near[i]):
            obj = obj or self._object_at(pose)
            points, normals, distances = self._pair(obj, index)
            keep = distinct_rows(points, tol)
            found.append((index, points[keep].tolist(), normals[keep].tolist(), distances[keep].tolist()))
        return self._assemble(found)

    def _closest_point_contact(self, obj: Placed, index: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        normal, d, witness = convex_pair.closest_pair(obj, self._placed[index], self.tolerance)
        if d > self.touch_distance or normal is None:
            return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0)
        return ((witness - obj.c) @ obj.R)[None], (normal @ obj.R)[None], np.array([d])

    def _assemble(self, found: list[tuple[int, list, list, list]]) -> Contacts:
        """Contacts ordered by part, then by object-frame position on a grid of the merge tolerance."""
        q = 1.0 / self.tolerance
        rows = []
        for index, points, normals, distances in sorted(found, key=lambda item: item[0]):
            entries = [(round(p[0] * q), round(p[1] * q), round(p[2] * q), k) for k, p in enumerate(points)]
            for *_, k in sorted(entries):
                rows.append((points[k], normals[k], distances[k], index))
        if not rows:
            return Contacts.empty()
        points, normals, distances, parts = zip(*rows)
        return Contacts(np.array(points), np.array(normals), np.array(distances), np.array(parts, dtype=int))

    def max_penetration(self, pose) -> float:
        """The deepest penetration of the object into any part (0 when nothing penetrates)."""
        R, c = _parse_pose(pose)
        near = self._near_parts(R, c, 0.0)
        deepest = 0.0
        for part in self._box_pairs:
            if near[part.index]:
                axis = box_box.separating_axis(R, c, self._half, part, 0.0, self.tolerance)
                if axis is not None:
                    deepest = max(deepest, -axis.deepest)
        obj = None
        for index in (i for i in self._other if near[i]):
            obj = obj or self._object_at(pose)
            env = self._placed[index]
            if obj.body.convex and env.body.convex:
                sep = convex_pair.separation(obj, env, self.tolerance)
            else:
                sep = vertex_pair.separation(obj, env, 0.0)
            deepest = max(deepest, -sep)
        return deepest

    def in_collision(self, pose, margin: float = 0.0) -> bool:
        """Whether the object penetrates some part deeper than ``margin``."""
        return self.max_penetration(pose) > margin

    # ------------------------------------------------------------------ robot bodies

    def sphere_distances(self, object_pose, centres, radius: float) -> tuple[np.ndarray, np.ndarray]:
        """Signed distances (N,) of sphere surfaces to the environment and to the object."""
        centres = np.asarray(centres, dtype=float).reshape(-1, 3)
        env = self._box_distances(centres)
        for index in self._other_env:
            env = np.minimum(env, point_distances(self._placed[index], centres))
        return env - radius, point_distances(self._object_at(object_pose), centres) - radius

    def _box_distances(self, centres: np.ndarray) -> np.ndarray:
        """Smallest signed distance of each centre to the environment boxes (+inf for NaN rows)."""
        out = np.full(len(centres), np.inf)
        finite = np.flatnonzero(np.isfinite(centres).all(axis=1))
        if len(finite):
            out[finite] = self._env_boxes.distances(centres[finite])
        return out

    def spheres_collide(self, object_pose, centres, radius: float, check_object: bool = True) -> np.ndarray:
        """(N,) whether each sphere penetrates the environment (or the object) deeper than the tolerance."""
        centres = np.asarray(centres, dtype=float).reshape(-1, 3)
        limit = radius - self.tolerance
        hit = self._box_distances(centres) < limit
        for index in self._other_env:
            hit |= spheres_hit(self._placed[index], centres, limit)
        if check_object:
            obj = self._object_at(object_pose)
            hit |= self._cached_object_hits(obj, obj.local(centres), ("sphere", limit),
                                            lambda rows: spheres_hit(obj, centres[rows], limit))
        return hit

    def _cached_object_hits(self, obj: Placed, local: np.ndarray, kind: tuple, compute) -> np.ndarray:
        """Object collisions of bodies at object-frame ``local`` positions, memoised per position."""
        finite = np.isfinite(local).all(axis=1)
        rounded = np.round(np.where(finite[:, None], local, 0.0), 9).tolist()
        keys = [kind + tuple(row) if ok else None for row, ok in zip(rounded, finite.tolist())]
        out = np.zeros(len(keys), dtype=bool)  # free fingers (NaN rows) never collide
        missing = []
        for i, key in enumerate(keys):
            if key is None:
                continue
            known = self._object_hits.get(key)
            if known is None:
                missing.append(i)
            else:
                out[i] = known
        if missing:
            rows = np.asarray(missing)
            fresh = np.asarray(compute(rows), dtype=bool)
            out[rows] = fresh
            if len(self._object_hits) > OBJECT_HIT_CACHE:
                self._object_hits.clear()
            self._object_hits.update(zip((keys[i] for i in missing), fresh.tolist()))
        return out

    def cylinders_collide(
        self, object_pose, centres, axes, radius: float, length: float, check_object: bool = True
    ) -> np.ndarray:
        """(N,) whether each finite rod (centre, unit axis) penetrates deeper than the tolerance."""
        centres = np.asarray(centres, dtype=float).reshape(-1, 3)
        axes = np.asarray(axes, dtype=float).reshape(-1, 3)
        axes = axes / np.linalg.norm(axes, axis=1, keepdims=True)
        r = max(radius - self.tolerance, 0.0)
        half = max(0.5 * length - self.tolerance, 0.0)
        key = (r, 2.0 * half)
        geometry = self._rod_geometry.get(key)
        if geometry is None:
            # the rod and how far from its centre it reaches (rods_collide's bounding-box test)
            geometry = self._rod_geometry[key] = (fcl.Cylinder(*key), float(np.hypot(r, half)))
        rod, reach = geometry
        hit = np.zeros(len(centres), dtype=bool)
        # Only parts whose bounding box comes within the rods' reach can be hit (the test
        # rods_collide starts with, here in plain floats over the few rods of a query).
        points = centres.tolist()
        for target, (lo, hi) in zip(self._placed, self._bounds):
            near = [all(lo[a] - reach <= p[a] <= hi[a] + reach for a in range(3)) for p in points]
            if not any(near):
                continue
            rows = np.flatnonzero(~hit & np.array(near))
            if len(rows):
                hit[rows] = rods_collide(target, centres[rows], axes[rows], r, half, rod)
        rows = np.flatnonzero(~hit & np.isfinite(centres).all(axis=1))
        if check_object and len(rows):
            obj = self._object_at(object_pose)
            local = np.hstack((obj.local(centres[rows]), axes[rows] @ obj.R))
            hit[rows] = self._cached_object_hits(
                obj, local, ("rod", r, half), lambda sub: rods_collide(obj, centres[rows][sub], axes[rows][sub], r, half, rod)
            )
        return hit
