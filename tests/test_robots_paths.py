"""Waypoint paths: the sampled polylines the relocation planners check for collisions."""

from __future__ import annotations

import numpy as np
import pytest

from hidex.robots.paths import polyline, polylines


def sampled(corners: list[np.ndarray], max_step: float) -> np.ndarray:
    """The plain loop: each segment in ceil(length / step) equal steps, zero-length segments dropped."""
    out = [np.asarray(corners[0], dtype=float)]
    for a, b in zip(corners[:-1], corners[1:]):
        length = float(np.linalg.norm(b - a))
        if length > 0:
            n = max(1, int(np.ceil(length / max_step)))
            out += [a + (b - a) * k / n for k in range(1, n + 1)]
    return np.array(out)


@pytest.mark.parametrize("seed", range(5))
def test_polylines_sample_every_route_as_the_plain_loop_does(seed):
    rng = np.random.default_rng(seed)
    routes = []
    for size in rng.integers(1, 6, size=8):
        corners = list(rng.normal(size=(size, 3)))
        if size > 2:
            corners[1] = corners[0].copy()  # a repeated corner
        routes.append(corners)
    routes = [[]] + routes[:4] + [[]] + routes[4:]  # empty routes anywhere sample to nothing
    for route, path in zip(routes, polylines(routes, 0.3)):
        if not route:
            assert path.shape == (0, 3)
            continue
        np.testing.assert_allclose(path, sampled(route, 0.3), atol=1e-12)
    np.testing.assert_allclose(polyline(routes[1], 0.3), sampled(routes[1], 0.3), atol=1e-12)


def test_no_two_samples_are_further_apart_than_the_step():
    corners = [np.zeros(3), np.array([1.0, 0, 0]), np.array([1.0, 2.0, 0])]
    path = polyline(corners, 0.25)
    assert np.linalg.norm(np.diff(path, axis=0), axis=1).max() <= 0.25 + 1e-12
    np.testing.assert_allclose(path[[0, -1]], [corners[0], corners[-1]])
