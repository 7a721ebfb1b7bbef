"""Analytic signed distances of the primitives, against dense surface samples."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from hidex.geometry import Box, Cylinder, Ellipsoid
from hidex.scene.sdf import box_distance, box_sdf, cylinder_sdf, ellipsoid_closest, ellipsoid_sdf

SAMPLES = 200_000


def _check_against_samples(phi, grad, points, surface, inside, resolution):
    nearest, _ = cKDTree(surface).query(points)
    assert np.all(np.abs(phi) <= nearest + 1e-12)  # never farther than a real surface point
    assert np.all(np.abs(phi) >= nearest - resolution)  # and not closer than the sampling allows
    np.testing.assert_array_equal(phi < 0, inside)
    np.testing.assert_allclose(np.linalg.norm(grad, axis=1), 1.0, atol=1e-9)


@pytest.fixture(scope="module")
def points() -> np.ndarray:
    return np.random.default_rng(4).uniform(-1.6, 1.6, size=(400, 3))


def test_box_signed_distance(points):
    half = np.array([1.0, 0.6, 0.4])
    phi, grad = box_sdf(points, half)
    surface, _ = Box(tuple(2 * half)).sample_surface(SAMPLES, np.random.default_rng(0))
    _check_against_samples(phi, grad, points, surface, np.all(np.abs(points) < half, axis=1), 0.02)
    np.testing.assert_allclose(box_distance(points, half), phi, atol=1e-15)


def test_cylinder_signed_distance(points):
    phi, grad = cylinder_sdf(points, 0.8, 0.5)
    surface, _ = Cylinder(0.8, 1.0).sample_surface(SAMPLES, np.random.default_rng(0))
    inside = (np.hypot(points[:, 0], points[:, 1]) < 0.8) & (np.abs(points[:, 2]) < 0.5)
    _check_against_samples(phi, grad, points, surface, inside, 0.02)


def test_ellipsoid_signed_distance(points):
    semi = np.array([1.2, 0.7, 0.4])
    phi, grad = ellipsoid_sdf(points, semi)
    surface, _ = Ellipsoid(tuple(semi)).sample_surface(SAMPLES, np.random.default_rng(0))
    _check_against_samples(phi, grad, points, surface, ((points / semi) ** 2).sum(axis=1) < 1, 0.02)
    closest = ellipsoid_closest(points, semi)
    np.testing.assert_allclose(((closest / semi) ** 2).sum(axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(closest + np.abs(phi)[:, None] * np.where(phi[:, None] < 0, -grad, grad), points, atol=1e-9)


def test_ellipsoid_closest_point_in_the_degenerate_middle():
    semi = np.array([1.0, 0.5, 0.3])
    closest = ellipsoid_closest(np.array([[0.0, 0.0, 0.0], [0.2, 0.1, 0.0], [0.0, 0.0, 0.2]]), semi)
    np.testing.assert_allclose(np.abs(closest[0]), [0, 0, 0.3], atol=1e-12)
    # Off-centre on the shortest axis's middle plane: the pole formula.
    x = 1.0 * 0.2 / (1.0 - 0.09)
    y = 0.25 * 0.1 / (0.25 - 0.09)
    np.testing.assert_allclose(closest[1], [x, y, 0.3 * np.sqrt(1 - x * x - (y / 0.5) ** 2)], atol=1e-12)
    np.testing.assert_allclose(closest[2], [0, 0, 0.3], atol=1e-12)
