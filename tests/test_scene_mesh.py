"""Mesh contacts (YCB objects) and the exact point-to-mesh signed distance behind them."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy.spatial import ConvexHull

from conftest import YCB_ASSETS
from hidex.geometry import Box, Mesh, rotate_vectors, transform_points
from hidex.scenario.model import EnvironmentPart
from hidex.scene import Scene
from hidex.scene.mesh_distance import MeshDistance, closest_on_triangles

IDENTITY = [0.0, 0.0, 0.0, 1.0]
TABLE = EnvironmentPart("table", Box((10, 10, 1)), np.array([0, 0, -0.5] + IDENTITY))


@pytest.fixture(scope="module")
def banana(ycb_assets) -> Mesh:
    return Mesh(ycb_assets / "banana.stl", 0.75)


def resting_pose(shape: Mesh, sink: float = 1e-4) -> np.ndarray:
    return np.array([0.3, -0.2, -shape.mesh.vertices[:, 2].min() - sink] + IDENTITY)


def test_banana_resting_on_a_table_touches_the_table_plane(banana):
    scene = Scene([TABLE], banana)
    pose = resting_pose(banana)
    c = scene.contacts(pose)
    assert len(c) >= 3
    world = transform_points(pose, c.points)
    assert np.all(world[:, 2] <= scene.touch_distance + 1e-12)
    np.testing.assert_allclose(world[:, 2], c.distances, atol=1e-12)  # the table top is z = 0
    np.testing.assert_allclose(rotate_vectors(pose, c.normals), np.tile([0, 0, 1.0], (len(c), 1)), atol=1e-12)
    assert c.distances.min() == pytest.approx(-1e-4, abs=1e-12)
    # Reduced to the hull of the footprint: exactly the hull vertices of the vertices in the band.
    band = banana.mesh.vertices[transform_points(pose, banana.mesh.vertices)[:, 2] <= scene.touch_distance]
    hull = band[ConvexHull(band[:, :2]).vertices]
    assert sorted(map(tuple, np.round(hull, 12))) == sorted(map(tuple, np.round(c.points, 12)))
    assert len(c) < len(band)


def test_mesh_contacts_are_deterministic_and_ordered(banana):
    scene = Scene([TABLE], banana)
    pose = resting_pose(banana)
    first, second = scene.contacts(pose), scene.contacts(pose)
    np.testing.assert_array_equal(first.points, second.points)
    keys = [tuple(np.round(p / scene.tolerance)) for p in first.points]
    assert keys == sorted(keys)


def test_box_on_a_mesh_table_uses_the_mesh_distance(tmp_path):
    # A 100-unit cube as an STL (12 triangles), scaled to a unit cube: an environment mesh.
    trimesh.creation.box(extents=(100.0, 100.0, 100.0)).export(tmp_path / "cube_100.stl")
    table = EnvironmentPart("mesh-table", Mesh(tmp_path / "cube_100.stl", 0.01), np.array([0, 0, -0.5] + IDENTITY))
    scene = Scene([table], Box((0.4, 0.4, 0.4)))
    pose = np.array([0.1, 0.1, 0.2 - 1e-4] + IDENTITY)
    c = scene.contacts(pose)
    assert len(c) == 4
    np.testing.assert_allclose(np.abs(c.points), 0.2, atol=1e-12)
    np.testing.assert_allclose(c.normals, np.tile([0, 0, 1.0], (4, 1)), atol=1e-12)
    np.testing.assert_allclose(c.distances, -1e-4, atol=1e-12)
    assert scene.max_penetration(np.array([0.1, 0.1, 0.15] + IDENTITY)) == pytest.approx(0.05, abs=1e-12)


@pytest.mark.parametrize("name", ["banana.stl", "mug.stl", "clamp.stl"])
def test_mesh_signed_distance_matches_brute_force(name):
    mesh = trimesh.load(str(YCB_ASSETS / name), force="mesh")
    md = MeshDistance(mesh)
    rng = np.random.default_rng(0)
    near = mesh.vertices[rng.integers(0, len(mesh.vertices), 60)] + rng.normal(scale=0.05 * mesh.scale, size=(60, 3))
    points = np.vstack((near, rng.uniform(mesh.bounds[0], mesh.bounds[1], size=(60, 3))))
    phi, closest, normal = md.signed_distance(points)
    # Brute force: closest point over every triangle, inside from the exact winding number.
    tri = md.triangles
    brute = np.array(
        [np.linalg.norm(closest_on_triangles(np.tile(p, (len(tri), 1)), tri[:, 0], tri[:, 1], tri[:, 2]) - p, axis=1).min() for p in points]
    )
    np.testing.assert_allclose(np.abs(phi), brute, atol=1e-12)
    np.testing.assert_array_equal(phi < 0, md.winding_numbers(points) > 0.5)
    np.testing.assert_allclose(np.linalg.norm(normal, axis=1), 1.0, atol=1e-9)
    np.testing.assert_allclose(closest + phi[:, None] * normal, points, atol=1e-9)


@pytest.mark.parametrize("name", ["banana.stl", "mug.stl", "c_lego_duplo.stl"])
def test_near_surface_matches_brute_force(name):
    """The vertex shortcuts (a vertex within r: near; none within r + longest edge: far) and the
    per-triangle candidate filter decide exactly what testing every triangle decides."""
    mesh = trimesh.load(str(YCB_ASSETS / name), force="mesh")
    md = MeshDistance(mesh)
    rng = np.random.default_rng(1)
    scale = float(mesh.scale)
    near = mesh.vertices[rng.integers(0, len(mesh.vertices), 200)] + rng.normal(scale=0.05 * scale, size=(200, 3))
    points = np.vstack((near, rng.uniform(mesh.bounds[0] - 0.1 * scale, mesh.bounds[1] + 0.1 * scale, size=(200, 3))))
    tri = md.triangles
    brute = np.array(
        [np.linalg.norm(closest_on_triangles(np.tile(p, (len(tri), 1)), tri[:, 0], tri[:, 1], tri[:, 2]) - p, axis=1).min() for p in points]
    )
    for radius in (0.01 * scale, 0.04 * scale, 0.1 * scale):
        decided = md.near_surface(points, radius)
        np.testing.assert_array_equal(decided, brute < radius)
        assert 0 < decided.sum() < len(points)


@pytest.mark.parametrize("name", ["mug.stl", "hammer.stl"])
def test_inside_from_the_sign_grids_matches_the_winding_number(name):
    """Points given a lower bound on their distance take the sign of a corner of the coarsest
    grid that bound allows; it must be the exact winding number's sign."""
    mesh = trimesh.load(str(YCB_ASSETS / name), force="mesh")
    md = MeshDistance(mesh)
    points = np.random.default_rng(2).uniform(mesh.bounds[0], mesh.bounds[1], size=(300, 3))
    _, distance, _ = md.closest(points)
    exact = md.winding_numbers(points) > 0.5
    assert 0 < exact.sum() < len(points)
    for fraction in (1.0, 0.5, 0.1):
        np.testing.assert_array_equal(md.inside(points, fraction * distance), exact)
