"""Box–box contact manifolds against analytic answers, and python-fcl as a depth oracle."""

from __future__ import annotations

import math

import fcl
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hidex.errors import HidexError
from hidex.geometry import Box, inverse_transform_points, quat_to_rot, transform_points
from hidex.scenario.model import EnvironmentPart
from hidex.scene import Scene
from hidex.scene.sdf import box_sdf

IDENTITY = [0.0, 0.0, 0.0, 1.0]


def part(name: str, size, centre, quat=IDENTITY) -> EnvironmentPart:
    return EnvironmentPart(name, Box(tuple(size)), np.array(list(centre) + list(quat), dtype=float))


def yaw(angle: float) -> list[float]:
    return [0.0, 0.0, math.sin(angle / 2), math.cos(angle / 2)]


def roll(angle: float) -> list[float]:
    return [math.sin(angle / 2), 0.0, 0.0, math.cos(angle / 2)]


TABLE = part("table", (10, 10, 1), (0, 0, -0.5))


@pytest.fixture(scope="module")
def cube_on_table() -> Scene:
    return Scene([TABLE], Box((1, 1, 1)))


def test_cube_on_table_gives_the_four_bottom_corners(cube_on_table):
    c = cube_on_table.contacts([0, 0, 0.4999] + IDENTITY)
    corners = [[sx, sy, -0.5] for sx in (-0.5, 0.5) for sy in (-0.5, 0.5)]
    np.testing.assert_allclose(c.points, corners, atol=1e-12)
    np.testing.assert_allclose(c.normals, np.tile([0, 0, 1.0], (4, 1)), atol=1e-12)
    np.testing.assert_allclose(c.distances, -1e-4, atol=1e-12)
    assert list(c.parts) == [0, 0, 0, 0]


def test_cube_yawed_45_on_a_same_size_block_gives_the_octagon():
    scene = Scene([part("block", (1, 1, 1), (0, 0, -0.5))], Box((1, 1, 1)))
    pose = np.array([0, 0, 0.4999] + yaw(math.pi / 4))
    c = scene.contacts(pose)
    assert len(c) == 8
    world = transform_points(pose, c.points)
    np.testing.assert_allclose(world[:, 2], -1e-4, atol=1e-12)
    # The octagon of two unit squares at 45°: vertices at (±0.5, ±(√2−1)/2) and swapped.
    inner = (math.sqrt(2) - 1) / 2
    expected = {(sx * 0.5, sy * inner) for sx in (-1, 1) for sy in (-1, 1)}
    expected |= {(sy * inner, sx * 0.5) for sx in (-1, 1) for sy in (-1, 1)}
    got = {(round(x, 9), round(y, 9)) for x, y in world[:, :2]}
    assert got == {(round(x, 9), round(y, 9)) for x, y in expected}


def test_cube_tilted_onto_an_edge_gives_two_points(cube_on_table):
    tilt = math.radians(5)
    z = 0.5 * math.cos(tilt) + 0.5 * math.sin(tilt) - 1e-4
    c = cube_on_table.contacts([0, 0, z] + roll(tilt))
    assert len(c) == 2
    np.testing.assert_allclose(c.points, [[-0.5, -0.5, -0.5], [0.5, -0.5, -0.5]], atol=1e-9)
    np.testing.assert_allclose(c.distances, -1e-4, atol=1e-9)


def test_cube_overhanging_the_table_edge_gives_the_clipped_rectangle(cube_on_table):
    c = cube_on_table.contacts([4.8, 0, 0.4999] + IDENTITY)  # the table ends at x = 5
    np.testing.assert_allclose(c.points, [[-0.5, -0.5, -0.5], [-0.5, 0.5, -0.5], [0.2, -0.5, -0.5], [0.2, 0.5, -0.5]], atol=1e-12)


def test_slightly_separated_cube_reports_positive_distances_then_nothing(cube_on_table):
    near = cube_on_table.contacts([0, 0, 0.505] + IDENTITY)
    assert len(near) == 4
    np.testing.assert_allclose(near.distances, 0.005, atol=1e-12)
    assert len(cube_on_table.contacts([0, 0, 0.5 + 1.01 * cube_on_table.touch_distance] + IDENTITY)) == 0


def test_crossed_edges_give_one_point():
    # Two boxes resting edge to edge with their edges crossed at 90°.
    lower = part("ridge", (1, 1, 1), (0, 0, 0), roll(math.pi / 4))  # edge along x on top at z = √2/2
    scene = Scene([lower], Box((1, 1, 1)))
    top = math.sqrt(2) / 2
    pitch = [0.0, math.sin(math.pi / 8), 0.0, math.cos(math.pi / 8)]  # object edge along y at its bottom
    pose = np.array([0, 0, 2 * top - 1e-4] + pitch)
    c = scene.contacts(pose)
    assert len(c) == 1
    np.testing.assert_allclose(transform_points(pose, c.points)[0], [0, 0, top - 1e-4], atol=1e-9)
    np.testing.assert_allclose(quat_to_rot(np.array(pitch)) @ c.normals[0], [0, 0, 1], atol=1e-9)
    np.testing.assert_allclose(c.distances, -1e-4, atol=1e-9)


def test_box_among_several_parts_reports_each_part_in_order():
    # A peg in a hole: the floor and two walls touching its faces.
    parts = [
        part("floor", (6, 6, 1), (0, 0, -0.5)),
        part("left", (1, 2, 4), (-1.5 + 1e-4, 0, 2)),
        part("right", (1, 2, 4), (1.5 - 1e-4, 0, 2)),
    ]
    scene = Scene(parts, Box((2, 2, 4)))
    c = scene.contacts([0, 0, 2 - 1e-4] + IDENTITY)
    assert list(c.parts) == [0] * 4 + [1] * 4 + [2] * 4
    np.testing.assert_allclose(c.normals[c.parts == 1], np.tile([1, 0, 0], (4, 1)), atol=1e-12)
    np.testing.assert_allclose(c.normals[c.parts == 2], np.tile([-1, 0, 0], (4, 1)), atol=1e-12)
    np.testing.assert_allclose(c.distances, -1e-4, atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(
    angle=st.floats(-math.pi, math.pi),
    x=st.floats(-3.0, 3.0),
    y=st.floats(-3.0, 3.0),
    depth=st.floats(-0.009, 0.009),
)
def test_random_yaw_and_translation_gives_four_symmetric_contacts(cube_on_table, angle, x, y, depth):
    pose = np.array([x, y, 0.5 - depth] + yaw(angle))
    c = cube_on_table.contacts(pose)
    assert len(c) == 4
    world = transform_points(pose, c.points)
    np.testing.assert_allclose(world[:, 2], -depth, atol=1e-9)
    np.testing.assert_allclose(world[:, :2].mean(axis=0), [x, y], atol=1e-9)
    np.testing.assert_allclose(c.distances, -depth, atol=1e-9)
    again = cube_on_table.contacts(pose)
    np.testing.assert_array_equal(again.points, c.points)


def _random_pose(rng: np.random.Generator, spread: float) -> np.ndarray:
    q = rng.normal(size=4)
    return np.concatenate((rng.uniform(-spread, spread, size=3), q / np.linalg.norm(q)))


def test_depth_agrees_with_fcl_signed_distance_on_random_box_pairs():
    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(400):
        a_size, b_size = rng.uniform(0.3, 2.0, size=3), rng.uniform(0.3, 2.0, size=3)
        b_pose = _random_pose(rng, 0.0)
        a_pose = _random_pose(rng, 1.2)
        scene = Scene([EnvironmentPart("b", Box(tuple(b_size)), b_pose)], Box(tuple(a_size)))
        depth = scene.max_penetration(a_pose)
        request = fcl.DistanceRequest(enable_signed_distance=True)
        oa = fcl.CollisionObject(fcl.Box(*a_size), fcl.Transform(quat_to_rot(a_pose[3:]), a_pose[:3]))
        ob = fcl.CollisionObject(fcl.Box(*b_size), fcl.Transform(quat_to_rot(b_pose[3:]), b_pose[:3]))
        d = fcl.distance(oa, ob, request, fcl.DistanceResult())
        if d < -1e-6:
            assert depth == pytest.approx(-d, rel=2e-3, abs=1e-6)
            checked += 1
        elif d > 1e-6:
            assert depth == 0.0
    assert checked > 50


def test_contacts_lie_on_the_object_surface_within_the_band():
    rng = np.random.default_rng(3)
    block = part("block", (1.5, 1.0, 0.8), (0, 0, 0), [0.1, 0.2, 0.3, 0.927])
    scene = Scene([block], Box((1.0, 0.7, 0.5)))
    block_pose = np.concatenate((block.pose[:3], block.pose[3:] / np.linalg.norm(block.pose[3:])))
    seen = 0
    for _ in range(300):
        pose = _random_pose(rng, 1.0)
        c = scene.contacts(pose)
        if len(c):
            seen += 1
            assert np.all(c.distances <= scene.touch_distance + 1e-12)
            on_face = np.isclose(np.abs(c.points), [0.5, 0.35, 0.25], atol=1e-9).any(axis=1)
            assert on_face.all()
            np.testing.assert_allclose(np.linalg.norm(c.normals, axis=1), 1.0, atol=1e-12)
            # Stepping back by the distance along the normal lands on the environment surface.
            points, normals = c.in_world(pose)
            partner = inverse_transform_points(block_pose, points - c.distances[:, None] * normals)
            phi, _ = box_sdf(partner, np.array([0.75, 0.5, 0.4]))
            np.testing.assert_allclose(phi, 0.0, atol=1e-9)
    assert seen > 20


def test_touch_distance_must_stay_below_the_projection_tolerance():
    with pytest.raises(HidexError, match="touch_distance"):
        Scene([TABLE], Box((1, 1, 1)), touch_distance=0.02)


def test_bad_pose_is_a_clear_error(cube_on_table):
    with pytest.raises(HidexError, match="not a valid"):
        cube_on_table.contacts([0, 0, 0, 0, 0, 0, 0])


def test_max_penetration_and_in_collision(cube_on_table):
    assert cube_on_table.max_penetration([0, 0, 0.45] + IDENTITY) == pytest.approx(0.05)
    assert cube_on_table.max_penetration([0, 0, 0.6] + IDENTITY) == 0.0
    assert cube_on_table.in_collision([0, 0, 0.4999] + IDENTITY)
    assert not cube_on_table.in_collision([0, 0, 0.4999] + IDENTITY, margin=1e-3)


def test_flat_box_on_a_knife_edge_uses_the_object_face():
    # A block turned 45° about x presents an edge along x at z = √2/2; the object's bottom face
    # is the reference, and the contact is that edge clipped to the object's extent.
    ridge = part("ridge", (3, 1, 1), (0, 0, 0), roll(math.pi / 4))
    scene = Scene([ridge], Box((2, 2, 0.5)))
    top = math.sqrt(2) / 2
    pose = np.array([0.2, 0.1, top + 0.25 - 1e-4] + IDENTITY)
    c = scene.contacts(pose)
    np.testing.assert_allclose(c.points, [[-1.0, -0.1, -0.25], [1.0, -0.1, -0.25]], atol=1e-9)
    np.testing.assert_allclose(c.normals, [[0, 0, 1]] * 2, atol=1e-12)
    np.testing.assert_allclose(c.distances, -1e-4, atol=1e-9)


def test_corner_to_corner_within_the_band_gives_the_closest_points():
    block = part("block", (1, 1, 1), (0, 0, 0))
    scene = Scene([block], Box((1, 1, 1)))
    gap = 0.004  # along the diagonal: no face or edge axis separates the corners by that much
    offset = 1.0 + gap / math.sqrt(3)
    pose = np.array([offset, offset, offset] + IDENTITY)
    c = scene.contacts(pose)
    assert len(c) == 1
    np.testing.assert_allclose(c.points[0], [-0.5, -0.5, -0.5], atol=1e-9)
    np.testing.assert_allclose(c.normals[0], np.ones(3) / math.sqrt(3), atol=1e-9)
    assert c.distances[0] == pytest.approx(gap, abs=1e-9)
