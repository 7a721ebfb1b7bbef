"""Model pieces both loaders build the same way once their own keys are read."""

from __future__ import annotations

import numpy as np

from hidex.files import MAX_MESH_BYTES, UnreadableFile
from hidex.geometry.shapes import Mesh, Shape
from hidex.scenario import surface
from hidex.scenario.fields import MAX_LENGTH, MIN_LENGTH, MIN_NORM, Field
from hidex.scenario.model import InitialContact, SurfacePoints

MAX_SURFACE_POINTS = 10_000  # candidate contact points an object may have (the shipped scenarios use 100)
MAX_MESH_TRIANGLES = 200_000  # the YCB meshes have 128–6,554
MIN_THICKNESS = 1e-6  # a mesh's thinnest extent, relative to its largest: less is flat


def checked_count(where: Field, points: SurfacePoints, what: str) -> SurfacePoints:
    """``points`` unless there are more than ``MAX_SURFACE_POINTS`` of them."""
    if len(points) > MAX_SURFACE_POINTS:
        raise where.error(f"{len(points):,} surface points {what}; at most {MAX_SURFACE_POINTS:,} are allowed "
                          "(keep a random subset with a maximum count)")
    return points


def inertia_matrix(where: Field, matrix: np.ndarray) -> np.ndarray:
    """A 6x6 inertia, refused unless symmetric positive definite (both loaders)."""
    if not np.allclose(matrix, matrix.T):
        i, j = np.unravel_index(int(np.argmax(np.abs(matrix - matrix.T))), matrix.shape)
        raise where.error(f"must be symmetric positive definite; it is not symmetric (row {i + 1}, column "
                          f"{j + 1} is {matrix[i, j]:g} but row {j + 1}, column {i + 1} is {matrix[j, i]:g})")
    smallest = float(np.linalg.eigvalsh(matrix).min())
    if smallest <= 0:
        kind = "is zero" if not np.any(matrix) else f"has an eigenvalue {smallest:.3g} ≤ 0 (indefinite or singular)"
        raise where.error(f"must be symmetric positive definite; it {kind}")
    return matrix


def mesh_shape(file: Field, scale: float) -> Mesh:
    """A mesh from the file named by ``file``, loaded now so a bad file fails at load time."""
    path = file.file_path()
    try:
        file.ctx.read(path, MAX_MESH_BYTES)
    except UnreadableFile as exc:
        raise file.error(f"mesh {path}: {exc}") from None
    shape = Mesh(path, scale)
    try:
        with np.errstate(all="ignore"):
            mesh = shape.mesh
    except Exception as exc:  # trimesh raises many kinds for unreadable files
        raise file.error(f"cannot read mesh {path.name}: {' '.join(str(exc).split())[:200]}") from None
    faces = len(getattr(mesh, "faces", ()))
    if faces == 0:
        raise file.error(f"mesh {path.name} has no triangles")
    if faces > MAX_MESH_TRIANGLES:
        raise file.error(f"mesh {path.name} has {faces:,} triangles; at most {MAX_MESH_TRIANGLES:,} are allowed")
    vertices = np.asarray(mesh.vertices, dtype=float)
    if not np.isfinite(vertices).all():
        raise file.error(f"mesh {path.name} has vertices that are not finite numbers (NaN or infinite)"
                         + (f" at scale {scale:g}" if scale != 1 else ""))
    extents = vertices.max(axis=0) - vertices.min(axis=0)
    if faces < 4 or not extents.min() > MIN_THICKNESS * extents.max():
        raise file.error(f"mesh {path.name} is flat or degenerate ({faces} triangles spanning "
                         f"{' x '.join(f'{e:.3g}' for e in extents)}): an object needs a solid")
    check_size_of(file, extents, "the mesh")
    return shape


def check_size_of(where: Field, extents: np.ndarray, what: str) -> None:
    """Object and part dimensions (scenario units) within ``MIN_LENGTH`` … ``MAX_LENGTH``."""
    small, large = float(np.min(extents)), float(np.max(extents))
    if small < MIN_LENGTH or large > MAX_LENGTH:
        raise where.error(f"{what} spans {' x '.join(f'{e:.3g}' for e in extents)}; each dimension must lie "
                          f"within {MIN_LENGTH:g} … {MAX_LENGTH:g} (the scenario's units)")


def points_table(file: Field, *, skip_malformed: bool = False) -> np.ndarray:
    """The (N, 6) rows of a points CSV named by ``file``."""
    path = file.file_path()
    try:
        text = file.ctx.read(path).decode("utf-8-sig")
        return surface.parse_points_csv(text, skip_malformed=skip_malformed)
    except UnreadableFile as exc:
        raise file.error(f"{path}: {exc}") from None
    except UnicodeDecodeError:
        raise file.error(f"{path.name} is not a text file") from None
    except surface.PointsError as exc:
        raise file.error(f"{path.name}: {exc}") from None


def inline_points(rows: Field) -> np.ndarray:
    """The (N, 6) rows written inline as lists."""
    table = np.array([row.vector(6) for row in rows.items()]).reshape(-1, 6)
    try:
        surface.check_points_table(table)
    except surface.PointsError as exc:
        raise rows.error(str(exc)) from None
    return table


def directions(listed: Field | None) -> np.ndarray:
    """(K, 3) unit directions from a list of 3-vectors (none when absent)."""
    return np.zeros((0, 3)) if listed is None else np.array([d.direction() for d in listed.items()]).reshape(-1, 3)


def filtered_points(
    where: Field,
    table: np.ndarray,
    *,
    shape: Shape,
    unit_shape: bool,
    flip_normals: bool,
    disabled: np.ndarray,
    max_count: int | None,
    seed: int,
) -> SurfacePoints:
    """Surface points from a table; an error at ``where`` if the filter leaves none."""
    scale = shape.unit_scale() if unit_shape else np.ones(3)
    points = surface.from_table(
        table, scale=scale, flip_normals=flip_normals, disabled=disabled, max_count=max_count, seed=seed
    )
    if len(points) == 0:
        raise where.error("no surface points are left after removing the disabled normal directions")
    return surface.onto_mesh(checked_count(where, points, "are left"), shape)


def sampled_points(where: Field, shape: Shape, count: int, disabled: np.ndarray, seed: int) -> SurfacePoints:
    points = surface.sample_shape(shape, count, disabled=disabled, seed=seed)
    if points is None:
        raise where.error(f"the disabled normal directions leave too little surface to sample {count} points")
    return points


def initial_contact(point: np.ndarray, normal: np.ndarray, where: Field) -> InitialContact:
    norm = float(np.linalg.norm(normal))
    if norm < MIN_NORM:
        raise where.error("the contact normal is zero")
    return InitialContact(np.asarray(point, dtype=float), np.asarray(normal, dtype=float) / norm)


def with_initial_contacts(points: SurfacePoints, contacts: tuple[InitialContact | None, ...] | None) -> SurfacePoints:
    """Initial contacts become candidates too, so the search can start on them (after the others)."""
    placed = [c for c in contacts or () if c is not None]
    if not placed:
        return points
    return surface.append(points, np.array([c.point for c in placed]), np.array([c.normal for c in placed]))
