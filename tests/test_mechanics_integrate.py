"""Projected forward integration on analytic half-space worlds (box corners against planes)."""

from __future__ import annotations

import numpy as np
import pytest

from hidex.geometry.pose import PoseMetric, transform_points
from hidex.geometry.rotation import quat_to_rot
from hidex.mechanics.integrate import IntegrationSettings, Integrator, track
from hidex.scene.types import Contacts

CORNERS = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])


def halfspace_world(planes: list[tuple[np.ndarray, float]], touch: float = 0.01):
    """Contacts of a unit cube's corners with half-spaces {y : n·y ≤ offset} (n points into the free side)."""

    def contacts(pose: np.ndarray) -> Contacts:
        world = transform_points(pose, CORNERS)
        R = quat_to_rot(pose[3:])
        pts, nrm, dist, part = [], [], [], []
        for j, (n, offset) in enumerate(planes):
            d = world @ n - offset  # signed distance of each corner above the plane
            for i in np.flatnonzero(d <= touch):
                pts.append(CORNERS[i])
                nrm.append(R.T @ n)
                dist.append(d[i])
                part.append(j)
        if not pts:
            return Contacts.empty()
        return Contacts(np.array(pts), np.array(nrm), np.array(dist), np.array(part))

    return contacts


TABLE = (np.array([0.0, 0.0, 1.0]), 0.0)
WALL = (np.array([-1.0, 0.0, 0.0]), -1.0)  # free side x ≤ 1


def integrator(world, **settings) -> Integrator:
    return Integrator(world, PoseMetric(1.0, 1.0, 1.0), settings=IntegrationSettings(**settings))


@pytest.mark.parametrize("growth, steps", [(1.0, (12, 14)), (4.0, (4, 8))])
def test_box_slides_on_the_table_to_the_target(growth, steps):
    """The reference's fixed step takes ≈ 0.5 / 0.04 steps (docs/algorithm.md §5); the adaptive step fewer."""
    world = halfspace_world([TABLE])
    start = np.array([0, 0, 0.5, 0, 0, 0, 1.0])
    target = np.array([0.5, 0, 0.5, 0, 0, 0, 1.0])
    c0 = world(start)
    assert len(c0) == 4
    result = integrator(world, max_growth=growth).run(start, target, c0, (0, 0, 0, 0))
    path = np.array(result.path)
    assert steps[0] <= len(path) - 1 <= steps[1]
    assert np.all(np.abs(path[:, 2] - 0.5) < 1e-3)
    assert np.linalg.norm(path[-1][:3] - target[:3]) < 1e-4
    assert len(result.contacts) == 4


def test_box_pushed_into_a_wall_stops_there_and_snaps_to_the_new_contact():
    world = halfspace_world([TABLE, WALL])
    start = np.array([0, 0, 0.5, 0, 0, 0, 1.0])
    target = np.array([2.0, 0, 0.5, 0, 0, 0, 1.0])
    result = integrator(world).run(start, target, world(start), (0, 0, 0, 0))
    end = result.path[-1]
    assert abs(end[0] - 0.5) < 0.02  # the cube's +x face at the wall
    assert set(result.contacts.parts.tolist()) == {0, 1}
    assert np.all(np.abs(result.contacts.distances) <= 0.02)


def test_lifting_mode_separates_all_contacts():
    world = halfspace_world([TABLE])
    start = np.array([0, 0, 0.5, 0, 0, 0, 1.0])
    target = np.array([0, 0, 1.5, 0, 0, 0, 1.0])
    result = integrator(world).run(start, target, world(start), (1, 1, 1, 1))
    assert np.linalg.norm(result.path[-1][:3] - target[:3]) < 1e-4
    assert len(result.contacts) == 0


def test_sticking_mode_cannot_move_the_box():
    world = halfspace_world([TABLE])
    start = np.array([0, 0, 0.5, 0, 0, 0, 1.0])
    target = np.array([0.5, 0, 0.5, 0, 0, 0, 1.0])
    result = integrator(world).run(start, target, world(start), (0,) * 12)
    assert len(result.path) == 1


def test_pivot_about_an_edge_keeps_the_edge_on_the_table():
    world = halfspace_world([TABLE])
    start = np.array([0, 0, 0.5, 0, 0, 0, 1.0])
    # +90° about y around the edge at x = +0.5: the centre goes to (1, 0, 0.5)
    target = np.array([1.0, 0, 0.5, 0, 0.7071068, 0, 0.7071068])
    c0 = world(start)
    keep_edge = tuple(0 if p[0] > 0 else 1 for p in c0.points)
    result = integrator(world).run(start, target, c0, keep_edge)
    path = np.array(result.path)
    assert len(path) > 5
    # the pivot edge stays on the table all along
    for pose in path:
        edge = transform_points(pose, np.array([[0.5, -0.5, -0.5], [0.5, 0.5, -0.5]]))
        assert np.all(np.abs(edge[:, 2]) < 0.021)


class RefuseAfter:
    """A path guard that lets the robot hold the object for a fixed number of checks."""

    def __init__(self, n: int):
        self.left = n

    def start(self, pose, cs, xi, contacts) -> bool:
        return True

    def check(self, pose, cs, xi, contacts, full) -> bool:
        self.left -= 1
        return self.left >= 0


def test_the_robot_guard_stops_the_motion():
    world = halfspace_world([TABLE])
    start = np.array([0, 0, 0.5, 0, 0, 0, 1.0])
    target = np.array([0.5, 0, 0.5, 0, 0, 0, 1.0])
    result = integrator(world).run(start, target, world(start), (0, 0, 0, 0), RefuseAfter(3))
    assert len(result.path) == 4


def test_track_matches_by_part_and_position():
    a = Contacts(np.array([[0, 0, 0.0], [1, 0, 0]]), np.array([[0, 0, 1.0]] * 2), np.zeros(2), np.array([0, 0]))
    b = Contacts(np.array([[1.01, 0, 0.0], [0, 0, 0]]), np.array([[0, 0, 1.0]] * 2), np.zeros(2), np.array([0, 0]))
    assert track(a, b, 0.1, 0.85) == [1, 0]
    other_part = Contacts(b.points, b.normals, b.distances, np.array([0, 1]))
    assert track(a, other_part, 0.1, 0.85) is None
