"""Contact manifolds with curved primitives: cylinders and ellipsoids, as object or environment."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hidex.geometry import Box, Cylinder, Ellipsoid, rotate_vectors, transform_points
from hidex.scenario.model import EnvironmentPart
from hidex.scene import Scene
from hidex.scene.bodies import CYLINDER_RIM_POINTS

IDENTITY = [0.0, 0.0, 0.0, 1.0]
TABLE = EnvironmentPart("table", Box((10, 10, 1)), np.array([0, 0, -0.5] + IDENTITY))
ROLL_90 = [math.sin(math.pi / 4), 0.0, 0.0, math.cos(math.pi / 4)]


def test_standing_cylinder_reports_evenly_spaced_rim_points():
    scene = Scene([TABLE], Cylinder(0.5, 2.0))
    pose = np.array([1.0, 2.0, 1.0 - 1e-4] + IDENTITY)
    c = scene.contacts(pose)
    assert len(c) == CYLINDER_RIM_POINTS
    np.testing.assert_allclose(np.hypot(c.points[:, 0], c.points[:, 1]), 0.5, atol=1e-12)
    np.testing.assert_allclose(c.points[:, 2], -1.0, atol=1e-12)
    angles = np.sort(np.mod(np.arctan2(c.points[:, 1], c.points[:, 0]), 2 * math.pi))
    np.testing.assert_allclose(np.diff(angles), 2 * math.pi / CYLINDER_RIM_POINTS, atol=1e-9)
    np.testing.assert_allclose(c.normals, np.tile([0, 0, 1.0], (len(c), 1)), atol=1e-12)
    np.testing.assert_allclose(c.distances, -1e-4, atol=1e-12)


def test_lying_cylinder_reports_the_two_ends_of_its_line_of_contact():
    scene = Scene([TABLE], Cylinder(0.5, 2.0))
    pose = np.array([0, 0, 0.5 - 1e-4] + ROLL_90)
    c = scene.contacts(pose)
    assert len(c) == 2
    world = transform_points(pose, c.points)
    np.testing.assert_allclose(world, [[0, 1, -1e-4], [0, -1, -1e-4]][:: 1 if world[0, 1] > 0 else -1], atol=1e-12)
    np.testing.assert_allclose(rotate_vectors(pose, c.normals), [[0, 0, 1]] * 2, atol=1e-12)


def test_lying_cylinder_across_the_table_edge_is_clipped_at_the_edge():
    scene = Scene([TABLE], Cylinder(0.5, 2.0))
    pose = np.array([0, 4.5, 0.5 - 1e-4] + ROLL_90)  # axis along world y, the table ends at y = 5
    world = transform_points(pose, scene.contacts(pose).points)
    np.testing.assert_allclose(sorted(world[:, 1]), [3.5, 5.0], atol=1e-12)


def test_tilted_cylinder_rests_on_one_rim_point():
    scene = Scene([TABLE], Cylinder(0.5, 2.0))
    tilt = math.radians(10)
    z = 1.0 * math.cos(tilt) + 0.5 * math.sin(tilt) - 1e-4
    pose = np.array([0, 0, z, math.sin(tilt / 2), 0, 0, math.cos(tilt / 2)])
    c = scene.contacts(pose)
    assert len(c) == 1
    np.testing.assert_allclose(c.points[0], [0, -0.5, -1.0], atol=1e-9)
    np.testing.assert_allclose(c.distances, -1e-4, atol=1e-9)


def test_ellipsoid_on_a_table_gives_one_point_with_the_surface_normal():
    semi = (1.0, 0.5, 0.3)
    scene = Scene([TABLE], Ellipsoid(semi))
    c = scene.contacts([0, 0, 0.3 - 1e-4] + IDENTITY)
    assert len(c) == 1
    np.testing.assert_allclose(c.points[0], [0, 0, -0.3], atol=1e-12)
    np.testing.assert_allclose(c.normals[0], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(c.distances, -1e-4, atol=1e-12)


def test_rotated_ellipsoid_contact_point_has_the_true_surface_normal():
    semi = np.array([1.0, 0.5, 0.3])
    scene = Scene([TABLE], Ellipsoid(tuple(semi)))
    q = np.array([0.2, -0.3, 0.1, 0.9])
    q /= np.linalg.norm(q)
    pose = np.concatenate(([0.0, 0.0, 0.0], q))
    R = rotate_vectors(pose, np.eye(3)).T
    pose[2] = np.linalg.norm((R.T @ [0, 0, 1]) * semi) - 2e-3  # support height minus 2e-3
    c = scene.contacts(pose)
    assert len(c) == 1
    p = c.points[0]
    assert (p / semi) @ (p / semi) == pytest.approx(1.0, abs=1e-12)  # on the surface
    inward = -(p / semi**2) / np.linalg.norm(p / semi**2)
    np.testing.assert_allclose(c.normals[0], inward, atol=1e-9)
    np.testing.assert_allclose(rotate_vectors(pose, c.normals)[0], [0, 0, 1], atol=1e-9)
    assert c.distances[0] == pytest.approx(-2e-3, abs=1e-9)


def test_ellipsoid_on_a_table_corner_uses_the_closest_points():
    scene = Scene([TABLE], Ellipsoid((0.4, 0.4, 0.4)))
    corner = np.array([5.0, 5.0, 0.0])
    direction = np.array([1.0, 1.0, 1.0]) / math.sqrt(3)
    pose = np.concatenate((corner + direction * (0.4 + 0.004), IDENTITY))
    c = scene.contacts(pose)
    assert len(c) == 1
    np.testing.assert_allclose(rotate_vectors(pose, c.normals)[0], direction, atol=1e-4)
    assert c.distances[0] == pytest.approx(0.004, abs=1e-5)


def test_box_on_a_lying_environment_cylinder_touches_along_a_line():
    pipe = EnvironmentPart("pipe", Cylinder(0.5, 4.0), np.array([0, 0, 0] + ROLL_90))  # axis along world y
    scene = Scene([pipe], Box((1, 1, 1)))
    pose = np.array([0, 0, 1.0 - 1e-4] + IDENTITY)
    c = scene.contacts(pose)
    assert len(c) == 2
    np.testing.assert_allclose(c.points, [[0, -0.5, -0.5], [0, 0.5, -0.5]], atol=1e-12)
    np.testing.assert_allclose(c.normals, [[0, 0, 1]] * 2, atol=1e-12)
    np.testing.assert_allclose(c.distances, -1e-4, atol=1e-12)


def test_curved_penetration_depths():
    scene = Scene([TABLE], Ellipsoid((1.0, 0.5, 0.3)))
    assert scene.max_penetration([0, 0, 0.25] + IDENTITY) == pytest.approx(0.05, abs=1e-12)
    assert scene.max_penetration([0, 0, 0.31] + IDENTITY) == 0.0
    standing = Scene([TABLE], Cylinder(0.5, 2.0))
    assert standing.max_penetration([0, 0, 0.97] + IDENTITY) == pytest.approx(0.03, abs=1e-12)


def test_box_resting_on_an_environment_dome_touches_at_one_point():
    dome = EnvironmentPart("dome", Ellipsoid((2.0, 1.0, 0.5)), np.array([0, 0, 0] + IDENTITY))
    scene = Scene([dome], Box((1, 1, 1)))
    c = scene.contacts([0.0, 0.0, 1.0 - 1e-4] + IDENTITY)
    assert len(c) == 1
    np.testing.assert_allclose(c.points[0], [0, 0, -0.5], atol=1e-12)
    np.testing.assert_allclose(c.normals[0], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(c.distances, -1e-4, atol=1e-12)
