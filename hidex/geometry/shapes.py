"""Rigid shapes for the object and the environment, with seeded surface sampling.

Every shape is centred on its own frame (the mesh on its file's origin); the
cylinder's axis is its local z. Surface samples come with **inward** unit
normals, the convention of the planner's candidate robot contacts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
import trimesh

# Tessellation used when a curved primitive has to be handled as a polytope or mesh.
CYLINDER_SEGMENTS = 32
ELLIPSOID_SUBDIVISIONS = 3


@dataclass(frozen=True)
class Box:
    """Axis-aligned box with full side lengths ``size``."""

    size: tuple[float, float, float]
    kind: str = field(default="box", init=False)

    @property
    def half_extents(self) -> np.ndarray:
        return 0.5 * np.asarray(self.size, dtype=float)

    def unit_scale(self) -> np.ndarray:
        """Factor applied to unit-shape contact files (reference convention)."""
        return np.asarray(self.size, dtype=float)

    def bounding_radius(self) -> float:
        return float(np.linalg.norm(self.half_extents))

    @cached_property
    def mesh(self) -> trimesh.Trimesh:
        return trimesh.creation.box(extents=self.size)

    def face_edge_distance(self, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """(k,) how far each surface point lies inside the edges of its face (the face whose
        normal its normal is closest to): the smaller margin along the face's two axes."""
        h = self.half_extents
        p = np.abs(np.asarray(points, dtype=float).reshape(-1, 3))
        face = np.argmax(np.abs(np.asarray(normals, dtype=float).reshape(-1, 3)), axis=1)
        margin = h - p
        margin[np.arange(len(p)), face] = np.inf
        return margin.min(axis=1)

    def sample_surface(self, count: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        h = self.half_extents
        areas = np.array([h[1] * h[2], h[1] * h[2], h[0] * h[2], h[0] * h[2], h[0] * h[1], h[0] * h[1]])
        faces = rng.choice(6, size=count, p=areas / areas.sum())
        points = rng.uniform(-h, h, size=(count, 3))
        axis = faces // 2
        sign = np.where(faces % 2 == 0, 1.0, -1.0)
        points[np.arange(count), axis] = sign * h[axis]
        normals = np.zeros((count, 3))
        normals[np.arange(count), axis] = -sign
        return points, normals


@dataclass(frozen=True)
class Cylinder:
    """Solid cylinder of ``radius`` and ``height`` along its local z axis."""

    radius: float
    height: float
    kind: str = field(default="cylinder", init=False)

    def unit_scale(self) -> np.ndarray:
        return np.array([self.radius, self.radius, self.height], dtype=float)

    def bounding_radius(self) -> float:
        return math.hypot(self.radius, 0.5 * self.height)

    @cached_property
    def mesh(self) -> trimesh.Trimesh:
        return trimesh.creation.cylinder(radius=self.radius, height=self.height, sections=CYLINDER_SEGMENTS)

    def sample_surface(self, count: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        r, h = self.radius, self.height
        side, cap = 2 * math.pi * r * h, math.pi * r * r
        where = rng.choice(3, size=count, p=np.array([side, cap, cap]) / (side + 2 * cap))
        theta = rng.uniform(0, 2 * math.pi, size=count)
        rad = np.where(where == 0, r, r * np.sqrt(rng.uniform(0, 1, size=count)))
        z = np.where(where == 0, rng.uniform(-h / 2, h / 2, size=count), np.where(where == 1, h / 2, -h / 2))
        points = np.column_stack((rad * np.cos(theta), rad * np.sin(theta), z))
        normals = np.zeros((count, 3))
        normals[where == 0, 0] = -np.cos(theta[where == 0])
        normals[where == 0, 1] = -np.sin(theta[where == 0])
        normals[where == 1, 2] = -1.0
        normals[where == 2, 2] = 1.0
        return points, normals


@dataclass(frozen=True)
class Ellipsoid:
    """Solid ellipsoid with ``semi_axes`` along its local axes."""

    semi_axes: tuple[float, float, float]
    kind: str = field(default="ellipsoid", init=False)

    def unit_scale(self) -> np.ndarray:
        return np.asarray(self.semi_axes, dtype=float)

    def bounding_radius(self) -> float:
        return float(max(self.semi_axes))

    @cached_property
    def mesh(self) -> trimesh.Trimesh:
        m = trimesh.creation.icosphere(subdivisions=ELLIPSOID_SUBDIVISIONS, radius=1.0)
        m.apply_scale(self.semi_axes)
        return m

    def sample_surface(self, count: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        # Directions uniform on the sphere, mapped onto the ellipsoid; normals from the gradient.
        d = rng.normal(size=(count, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        a = np.asarray(self.semi_axes, dtype=float)
        points = d * a
        grad = points / (a * a)
        normals = -grad / np.linalg.norm(grad, axis=1, keepdims=True)
        return points, normals


@dataclass(frozen=True)
class Mesh:
    """A triangle mesh from ``path`` (STL, OBJ, …), uniformly scaled by ``scale``."""

    path: Path
    scale: float = 1.0
    kind: str = field(default="mesh", init=False)

    def unit_scale(self) -> np.ndarray:
        return np.full(3, float(self.scale))

    def bounding_radius(self) -> float:
        return float(np.linalg.norm(self.mesh.vertices, axis=1).max())

    @cached_property
    def mesh(self) -> trimesh.Trimesh:
        loaded = trimesh.load(str(self.path), force="mesh", process=True)
        loaded.apply_scale(self.scale)
        return loaded

    def sample_surface(self, count: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        seed = int(rng.integers(0, 2**31 - 1))
        points, face_index = trimesh.sample.sample_surface_even(self.mesh, count, seed=seed)
        if len(points) < count:  # sample_surface_even may return fewer; top up uniformly
            extra, extra_faces = trimesh.sample.sample_surface(self.mesh, count - len(points), seed=seed)
            points = np.vstack((points, extra))
            face_index = np.concatenate((face_index, extra_faces))
        normals = -self.mesh.face_normals[face_index]
        return np.asarray(points), np.asarray(normals)


Shape = Box | Cylinder | Ellipsoid | Mesh


def face_edge_distance(shape: Shape, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """(k,) how far each surface point lies inside its face's edges: a box's exact margin;
    infinite on the other shapes (a cylinder's rims, a mesh's creases are not modelled)."""
    if isinstance(shape, Box):
        return shape.face_edge_distance(points, normals)
    return np.full(len(np.asarray(points).reshape(-1, 3)), np.inf)
