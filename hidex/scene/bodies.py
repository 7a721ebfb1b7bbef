"""Per-shape geometry the contact routines need, precomputed once per shape.

A *body* wraps one ``hidex.geometry`` shape in its own frame and answers, for a
placement (rotation ``R``, position ``c``): support values along world directions,
the support *feature* (vertex, edge or face) in a direction, signed distances of
local points with outward gradients, and the sample vertices the mesh contact path
uses. Convex primitives answer analytically; meshes through ``MeshDistance``.
"""

from __future__ import annotations

import math
from functools import cached_property

import fcl
import numpy as np

from hidex.geometry.shapes import Box, Cylinder, Ellipsoid, Mesh, Shape
from hidex.scene.fcl_bridge import FclBody
from hidex.scene.mesh_distance import MeshDistance
from hidex.scene.sdf import box_sdf, cylinder_sdf, ellipsoid_sdf

CYLINDER_RIM_POINTS = 8  # a standing cylinder's cap is reported as this many evenly spaced rim points

POINT, SEGMENT, POLYGON = 0, 1, 2  # feature dimensions

# The 8 box corners as signs, and each face (axis, sign) as 4 corners in counter-clockwise
# order seen from outside, so every face polygon comes out consistently oriented.
CORNER_SIGNS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)


def face_corner_signs(axis: int, sign: float) -> np.ndarray:
    """(4, 3) corner signs of the box face with outward normal ``sign · e_axis``, CCW from outside."""
    u, v = (axis + 1) % 3, (axis + 2) % 3
    out = np.zeros((4, 3))
    out[:, axis] = sign
    out[:, u] = [-1, 1, 1, -1]
    out[:, v] = [-1, -1, 1, 1] if sign > 0 else [1, 1, -1, -1]
    return out


FACE_CORNER_SIGNS = {(a, s): face_corner_signs(a, s) for a in range(3) for s in (-1.0, 1.0)}


class BoxBody:
    convex = True

    def __init__(self, shape: Box):
        self.shape = shape
        self.half = shape.half_extents
        self.local_center = np.zeros(3)
        self.local_half = self.half.copy()
        self.radius = float(np.linalg.norm(self.half))
        self.vertices = CORNER_SIGNS * self.half

    def face_axes(self, R: np.ndarray) -> np.ndarray:
        return R.T

    edge_directions = face_axes

    def support(self, R: np.ndarray, c: np.ndarray, dirs: np.ndarray) -> np.ndarray:
        return dirs @ c + np.abs(dirs @ R) @ self.half

    def feature(self, R: np.ndarray, c: np.ndarray, d: np.ndarray, allowance: float) -> tuple[np.ndarray, int]:
        """Corners within ``allowance`` of the extreme along d: vertex, edge, or the face (≥3)."""
        local = R.T @ d
        extent = np.abs(local) * self.half
        order = np.argsort(extent)  # flipping the least-extended axis costs the least height
        drop = 2.0 * extent[order]
        signs = np.where(local < 0.0, -1.0, 1.0)
        if drop[0] > allowance:
            return (c + R @ (signs * self.half))[None], POINT
        if drop[1] > allowance:
            pair = np.array([signs, signs])
            pair[1, order[0]] *= -1.0
            return c + (pair * self.half) @ R.T, SEGMENT
        axis = int(order[2])
        return c + (FACE_CORNER_SIGNS[(axis, float(signs[axis]))] * self.half) @ R.T, POLYGON

    def signed_distance(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return box_sdf(x, self.half)

    @cached_property
    def fcl_geometry(self):
        return fcl.Box(*self.shape.size)


class CylinderBody:
    convex = True

    def __init__(self, shape: Cylinder):
        self.shape = shape
        self.r = float(shape.radius)
        self.hh = 0.5 * float(shape.height)
        self.local_center = np.zeros(3)
        self.local_half = np.array([self.r, self.r, self.hh])
        self.radius = math.hypot(self.r, self.hh)
        angles = 2.0 * math.pi * np.arange(CYLINDER_RIM_POINTS) / CYLINDER_RIM_POINTS
        self.rim = np.column_stack((self.r * np.cos(angles), self.r * np.sin(angles), np.zeros_like(angles)))
        self.vertices = np.asarray(shape.mesh.vertices, dtype=float)

    def face_axes(self, R: np.ndarray) -> np.ndarray:
        return R[:, 2:3].T

    edge_directions = face_axes

    def support(self, R: np.ndarray, c: np.ndarray, dirs: np.ndarray) -> np.ndarray:
        along = dirs @ R[:, 2]
        return dirs @ c + self.hh * np.abs(along) + self.r * np.sqrt(np.maximum(0.0, 1.0 - along * along))

    def feature(self, R: np.ndarray, c: np.ndarray, d: np.ndarray, allowance: float) -> tuple[np.ndarray, int]:
        """The near cap (rim polygon), the side line (segment) or one rim point, by the band."""
        axis = R[:, 2]
        along = float(d @ axis)
        side = 1.0 if along >= 0.0 else -1.0
        radial = d - along * axis
        radial_len = math.sqrt(float(radial @ radial))
        cap_centre = c + side * self.hh * axis
        if 2.0 * self.r * radial_len <= allowance:  # the whole near rim is inside the band
            rim = self.rim if side > 0 else self.rim[::-1]  # counter-clockwise seen from outside
            return cap_centre + rim @ R.T, POLYGON
        rim_point = self.r * radial / radial_len
        if 2.0 * self.hh * abs(along) <= allowance:
            return np.array([cap_centre + rim_point, cap_centre - 2.0 * side * self.hh * axis + rim_point]), SEGMENT
        return (cap_centre + rim_point)[None], POINT

    def signed_distance(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return cylinder_sdf(x, self.r, self.hh)

    @cached_property
    def fcl_geometry(self):
        return fcl.Cylinder(self.r, 2.0 * self.hh)


class EllipsoidBody:
    convex = True

    def __init__(self, shape: Ellipsoid):
        self.shape = shape
        self.semi = np.asarray(shape.semi_axes, dtype=float)
        self.local_center = np.zeros(3)
        self.local_half = self.semi.copy()
        self.radius = float(self.semi.max())
        self.vertices = np.asarray(shape.mesh.vertices, dtype=float)

    def face_axes(self, R: np.ndarray) -> np.ndarray:
        return np.zeros((0, 3))

    edge_directions = face_axes

    def support(self, R: np.ndarray, c: np.ndarray, dirs: np.ndarray) -> np.ndarray:
        return dirs @ c + np.linalg.norm((dirs @ R) * self.semi, axis=1)

    def feature(self, R: np.ndarray, c: np.ndarray, d: np.ndarray, allowance: float) -> tuple[np.ndarray, int]:
        """The support point: the only point of a strictly convex surface with normal d."""
        scaled = (R.T @ d) * self.semi
        return (c + R @ (scaled * self.semi / np.linalg.norm(scaled)))[None], POINT

    def signed_distance(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return ellipsoid_sdf(x, self.semi)

    @cached_property
    def fcl_geometry(self):
        return fcl.Ellipsoid(*self.semi)


class MeshBody:
    convex = False

    def __init__(self, shape: Mesh):
        self.shape = shape
        mesh = shape.mesh
        self.vertices = np.asarray(mesh.vertices, dtype=float)
        lo, hi = self.vertices.min(axis=0), self.vertices.max(axis=0)
        self.local_center = 0.5 * (lo + hi)
        self.local_half = 0.5 * (hi - lo)
        self.radius = float(np.linalg.norm(self.vertices, axis=1).max())
        self.distance = MeshDistance(mesh)

    def signed_distance(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        phi, _, normal = self.distance.signed_distance(x)
        return phi, normal

    @cached_property
    def fcl_geometry(self):
        model = fcl.BVHModel()
        model.beginModel(len(self.vertices), len(self.shape.mesh.faces))
        model.addSubModel(self.vertices, np.asarray(self.shape.mesh.faces, dtype=np.int32))
        model.endModel()
        return model


Body = BoxBody | CylinderBody | EllipsoidBody | MeshBody


def make_body(shape: Shape) -> Body:
    if isinstance(shape, Box):
        return BoxBody(shape)
    if isinstance(shape, Cylinder):
        return CylinderBody(shape)
    if isinstance(shape, Ellipsoid):
        return EllipsoidBody(shape)
    if isinstance(shape, Mesh):
        return MeshBody(shape)
    raise TypeError(f"unsupported shape {shape!r}")


class Placed:
    """A body at a world placement, with its world bounding box and (lazily) its fcl object."""

    __slots__ = ("body", "R", "c", "lo", "hi", "_fcl")

    def __init__(self, body: Body, R: np.ndarray, c: np.ndarray):
        self.body, self.R, self.c = body, R, c
        centre = c + R @ body.local_center
        half = np.abs(R) @ body.local_half
        self.lo, self.hi = centre - half, centre + half
        self._fcl = None

    def local(self, points: np.ndarray) -> np.ndarray:
        """World points (N, 3) in the body's frame."""
        return (points - self.c) @ self.R

    @property
    def fcl(self) -> FclBody:
        if self._fcl is None:
            self._fcl = FclBody(self.body.fcl_geometry, self.R, self.c)
        return self._fcl
