"""The scene: one object among fixed environment parts, and every geometric query on it.

``contacts(pose)`` is the planner's innermost query (one per integration step), so the
scene precomputes everything per part (placement, world bounding box, stacked box
data) and per query does one numpy bounding-box rejection, then dispatches each
surviving pair to the routine that is exact for it:

- object box vs environment box → ``box_box`` (vectorised separating axes + clipping);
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
from hidex.geometry.rotation import quat_to_rot
from hidex.geometry.shapes import Box, Shape
from hidex.scenario.model import EnvironmentPart, Scenario
from hidex.scene import box_box, convex_pair, vertex_pair
from hidex.scene.bodies import BoxBody, Placed, make_body
from hidex.scene.clipping import distinct_rows
from hidex.scene.robot_queries import box_point_distances, point_distances, rods_collide
from hidex.scene.types import Contacts

RELATIVE_TOLERANCE = 1e-6  # merge / collision tolerance, times the object's bounding radius
MAX_TOUCH_DISTANCE = 0.02  # the planner's projection tolerance (algorithm.md §3); the band must stay below
TOUCH_FRACTION = 0.01  # default band: 1 % of the object's thinnest extent, at most 0.01


def default_touch_distance(shape: Shape) -> float:
    """The touch band for an object: 0.01, or 1 % of its thinnest extent for small objects.

    The planner's thresholds are absolute (algorithm.md §3) and the shipped objects are
    0.5–20 units across, where 0.01 matches the reference's contact margin. A small
    object would see a fixed 0.01 band reach across a sizeable part of itself, so the
    band shrinks with the object's thinnest bounding-box side.
    """
    body = make_body(shape)
    return min(0.01, TOUCH_FRACTION * float(2.0 * body.local_half.min()))


def _pose_rotation(pose) -> tuple[np.ndarray, np.ndarray]:
    x = np.asarray(pose, dtype=float)
    q = x[3:7]
    n = math.sqrt(float(q @ q))
    if not (n > 0.0 and math.isfinite(n)) or not np.all(np.isfinite(x[:3])):
        raise HidexError(f"pose {list(x)} is not a valid [x, y, z, qx, qy, qz, qw] pose")
    return quat_to_rot(q / n), x[:3].copy()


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
        self.tolerance = RELATIVE_TOLERANCE * self.scale
        self._placed = []
        for part in self.parts:
            try:
                R, c = _pose_rotation(part.pose)
            except HidexError as error:
                raise HidexError(f"environment part {part.name!r}: {error}") from None
            self._placed.append(Placed(make_body(part.shape), R, c))
        self._lo = np.array([p.lo for p in self._placed]).reshape(-1, 3)
        self._hi = np.array([p.hi for p in self._placed]).reshape(-1, 3)
        boxes = [i for i, p in enumerate(self._placed) if isinstance(p.body, BoxBody)]
        self._env_boxes = self._stack(boxes)
        self._box_pairs = self._env_boxes if isinstance(object_shape, Box) and boxes else None
        self._other = np.array(
            [i for i in range(len(self.parts)) if self._box_pairs is None or i not in boxes], dtype=int
        )
        self._other_env = [i for i in range(len(self.parts)) if i not in boxes]
        self._rod_geometry: dict[tuple[float, float], fcl.Cylinder] = {}

    @classmethod
    def from_scenario(cls, s: Scenario) -> "Scene":
        return cls(s.environment, s.object.shape, default_touch_distance(s.object.shape))

    def _stack(self, rows: list[int]) -> box_box.BoxParts:
        placed = [self._placed[i] for i in rows]
        return box_box.BoxParts(
            index=np.array(rows, dtype=int),
            rotations=np.array([p.R for p in placed]).reshape(-1, 3, 3),
            centres=np.array([p.c for p in placed]).reshape(-1, 3),
            halves=np.array([p.body.half for p in placed]).reshape(-1, 3),
        )

    # ------------------------------------------------------------------ object ↔ environment

    def _object_at(self, pose) -> Placed:
        R, c = _pose_rotation(pose)
        return Placed(self.object_body, R, c)

    def _near_parts(self, obj: Placed, reach: float) -> np.ndarray:
        """(M,) bool: parts whose bounding box comes within ``reach`` of the object's."""
        return np.all((obj.lo - reach <= self._hi) & (obj.hi + reach >= self._lo), axis=1)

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
        obj = self._object_at(pose)
        touch = self.touch_distance
        near = self._near_parts(obj, touch)
        found: list[tuple[int, tuple[np.ndarray, np.ndarray, np.ndarray]]] = []
        if self._box_pairs is not None:
            rows = np.flatnonzero(near[self._box_pairs.index])
            if len(rows):
                half = self.object_body.half
                sep = box_box.separation(obj.R, obj.c, half, self._box_pairs, rows, self.tolerance)
                for k in np.flatnonzero(sep.value <= touch):
                    index = int(self._box_pairs.index[rows[k]])
                    result = box_box.manifold(
                        half, self._box_pairs.halves[rows[k]], sep.rel[k], sep.t[k],
                        int(sep.kind[k]), int(sep.axis[k]), touch, self.tolerance,
                    )
                    if len(result[2]) == 0:  # separated corner to corner: no face or edge axis sees it
                        result = self._closest_point_contact(obj, index)
                    found.append((index, result))
        for index in self._other[near[self._other]]:
            found.append((int(index), self._pair(obj, int(index))))
        return self._assemble(sorted(found, key=lambda item: item[0]))

    def _closest_point_contact(self, obj: Placed, index: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        normal, d, witness = convex_pair.closest_pair(obj, self._placed[index], self.tolerance)
        if d > self.touch_distance or normal is None:
            return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0)
        return ((witness - obj.c) @ obj.R)[None], (normal @ obj.R)[None], np.array([d])

    def _assemble(self, found) -> Contacts:
        chunks = []
        for index, (points, normals, distances) in found:
            if len(distances) == 0:
                continue
            keep = distinct_rows(points, self.tolerance)
            points, normals, distances = points[keep], normals[keep], distances[keep]
            key = np.round(points / self.tolerance)
            order = np.lexsort((key[:, 2], key[:, 1], key[:, 0]))
            chunks.append((points[order], normals[order], distances[order], np.full(len(order), index)))
        if not chunks:
            return Contacts.empty()
        points, normals, distances, parts = (np.concatenate(c) for c in zip(*chunks))
        return Contacts(points, normals, distances, parts.astype(int))

    def max_penetration(self, pose) -> float:
        """The deepest penetration of the object into any part (0 when nothing penetrates)."""
        obj = self._object_at(pose)
        near = self._near_parts(obj, 0.0)
        deepest = 0.0
        if self._box_pairs is not None:
            rows = np.flatnonzero(near[self._box_pairs.index])
            if len(rows):
                sep = box_box.separation(obj.R, obj.c, self.object_body.half, self._box_pairs, rows, self.tolerance)
                deepest = max(deepest, float(-sep.deepest.min()))
        for index in self._other[near[self._other]]:
            env = self._placed[int(index)]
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
        return self._env_distances(centres, np.inf) - radius, point_distances(self._object_at(object_pose), centres) - radius

    def _env_distances(self, centres: np.ndarray, reach: float) -> np.ndarray:
        out = np.full(len(centres), np.inf)
        finite = np.flatnonzero(np.isfinite(centres).all(axis=1))
        boxes = self._env_boxes
        if len(boxes.index) and len(finite):
            out[finite] = box_point_distances(boxes.rotations, boxes.centres, boxes.halves, centres[finite])
        for index in self._other_env:
            out = np.minimum(out, point_distances(self._placed[index], centres, reach))
        return out

    def spheres_collide(self, object_pose, centres, radius: float, check_object: bool = True) -> np.ndarray:
        """(N,) whether each sphere penetrates the environment (or the object) deeper than the tolerance."""
        centres = np.asarray(centres, dtype=float).reshape(-1, 3)
        limit = radius - self.tolerance
        hit = self._env_distances(centres, radius) < limit
        if check_object:
            hit |= point_distances(self._object_at(object_pose), centres, radius) < limit
        return hit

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
        if key not in self._rod_geometry:
            self._rod_geometry[key] = fcl.Cylinder(*key)
        targets = list(self._placed) + ([self._object_at(object_pose)] if check_object else [])
        hit = np.zeros(len(centres), dtype=bool)
        for target in targets:
            rows = np.flatnonzero(~hit)
            if len(rows):
                hit[rows] = rods_collide(target, centres[rows], axes[rows], r, half, self._rod_geometry[key])
        return hit
