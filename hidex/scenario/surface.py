"""Candidate robot-contact points: reading, scaling, filtering and seeded subsampling.

Shared by both loaders so a reference task folder and our format give the same points
for the same inputs (docs/tasks.md, Reference task folders).
"""

from __future__ import annotations

import csv
import io

import numpy as np
import trimesh

from hidex.geometry.shapes import Mesh, Shape
from hidex.scenario.fields import MAX_MAGNITUDE
from hidex.scenario.model import SurfacePoints

DISABLED_DOT = 0.9  # a point is dropped when n · d > 0.9 (about 25.8°), as in the reference
SAMPLE_ROUNDS = 20  # sampling retries when disabled directions reject many samples
ON_SURFACE = 1e-6  # a file point this far from the mesh (× its bounding radius) is moved onto it


class PointsError(ValueError):
    """A bad row in a points table; the loader adds the file and field."""


def parse_points_csv(text: str, *, skip_malformed: bool) -> np.ndarray:
    """Rows ``x, y, z, nx, ny, nz`` as an (N, 6) array.

    Blank lines and lines starting with ``#`` are ignored. A row without exactly 6 values
    is an error, or silently skipped with ``skip_malformed`` (the reference's behaviour
    for its own files).
    """
    rows = []
    for number, row in enumerate(csv.reader(io.StringIO(text)), start=1):
        if not row or all(not cell.strip() for cell in row) or row[0].lstrip().startswith("#"):
            continue
        if len(row) != 6:
            if skip_malformed:
                continue
            raise PointsError(f"row {number}: expected 6 values x,y,z,nx,ny,nz, got {len(row)}")
        try:
            values = [float(cell) for cell in row]
        except ValueError:
            raise PointsError(f"row {number}: not a number in {','.join(row)!r}") from None
        rows.append(values)
    table = np.array(rows, dtype=float).reshape(-1, 6)
    check_points_table(table)
    return table


def check_points_table(table: np.ndarray) -> None:
    """Finite values and non-zero normals, with the offending row (1-based) named."""
    bad = ~np.isfinite(table).all(axis=1)
    if bad.any():
        row = table[int(np.argmax(bad))]
        what = "a NaN (not a number)" if np.isnan(row).any() else "an infinite number"
        raise PointsError(f"row {int(np.argmax(bad)) + 1}: values must be finite, got {what}")
    huge = (np.abs(table) > MAX_MAGNITUDE).any(axis=1)
    if huge.any():
        raise PointsError(f"row {int(np.argmax(huge)) + 1}: values must lie within ±{MAX_MAGNITUDE:g}")
    zero = np.linalg.norm(table[:, 3:], axis=1) < 1e-12
    if zero.any():
        raise PointsError(f"row {int(np.argmax(zero)) + 1}: the normal is zero")
    if len(table) == 0:
        raise PointsError("no points")


def disabled_mask(normals: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """True for points whose inward normal lies within ~25° of any disabled direction."""
    if len(directions) == 0:
        return np.zeros(len(normals), dtype=bool)
    return (normals @ np.asarray(directions).T > DISABLED_DOT).any(axis=1)


def subsample_indices(count: int, max_count: int, seed: int) -> np.ndarray:
    """A seeded random subset of ``max_count`` of ``count`` indices, in their original order.

    The reference erases random entries one by one with C ``rand()`` and never the last
    one; this is a uniform subset drawn by numpy, reproducible from ``seed``.
    """
    if count <= max_count:
        return np.arange(count)
    rng = np.random.default_rng(seed)
    return np.sort(rng.choice(count, size=max_count, replace=False))


def from_table(
    table: np.ndarray,
    *,
    scale: np.ndarray,
    flip_normals: bool,
    disabled: np.ndarray,
    max_count: int | None,
    seed: int,
) -> SurfacePoints:
    """Points from a table: scale positions, orient and normalise normals, filter, subsample."""
    points = table[:, :3] * scale
    normals = table[:, 3:] * (-1.0 if flip_normals else 1.0)
    normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    keep = ~disabled_mask(normals, disabled)
    points, normals = points[keep], normals[keep]
    if max_count is not None:
        index = subsample_indices(len(points), max_count, seed)
        points, normals = points[index], normals[index]
    return SurfacePoints(points, normals)


def onto_mesh(surface: SurfacePoints, shape: Shape) -> SurfacePoints:
    """The points of a mesh's file moved onto the mesh where they lie off it (normals kept).

    A fingertip touches the mesh, so a candidate inside it collides with the object: the
    reference's cylinder file sits 0.01–0.05 inside its faceted mesh at 86 % of its points
    (the other YCB files lie on theirs), which left only the end faces reachable.
    """
    if not isinstance(shape, Mesh) or len(surface) == 0:
        return surface
    closest, distance, _ = trimesh.proximity.closest_point(shape.mesh, surface.points)
    off = distance > ON_SURFACE * shape.bounding_radius()
    if not off.any():
        return surface
    return SurfacePoints(np.where(off[:, None], closest, surface.points), surface.normals)


def sample_shape(shape: Shape, count: int, *, disabled: np.ndarray, seed: int) -> SurfacePoints | None:
    """``count`` seeded samples of the shape's surface outside the disabled directions.

    None when the disabled directions leave too little surface to reach ``count``.
    """
    rng = np.random.default_rng(seed)
    kept_points, kept_normals, total = [], [], 0
    for _ in range(SAMPLE_ROUNDS):
        points, normals = shape.sample_surface(count, rng)
        keep = ~disabled_mask(normals, disabled)
        kept_points.append(points[keep])
        kept_normals.append(normals[keep])
        total += int(keep.sum())
        if total >= count:
            return SurfacePoints(np.vstack(kept_points)[:count], np.vstack(kept_normals)[:count])
    return None


def append(surface: SurfacePoints, points: np.ndarray, normals: np.ndarray) -> SurfacePoints:
    """Extra candidates (the initial contacts) after the others."""
    if len(points) == 0:
        return surface
    return SurfacePoints(np.vstack((surface.points, points)), np.vstack((surface.normals, normals)))
