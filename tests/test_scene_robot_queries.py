"""Robot-body collision queries: fingertip spheres and finger rods, vectorised over bodies."""

from __future__ import annotations

import math

import fcl
import numpy as np
import pytest

from hidex.geometry import Box, Cylinder, Ellipsoid, Mesh
from hidex.geometry.rotation import quat_to_rot, rotation_to_align_z
from hidex.scenario.model import EnvironmentPart
from hidex.scene import Scene

IDENTITY = [0.0, 0.0, 0.0, 1.0]
TABLE = EnvironmentPart("table", Box((10, 10, 1)), np.array([0, 0, -0.5] + IDENTITY))
FAR = np.array([20.0, 0, 0] + IDENTITY)  # object pose out of the way


@pytest.fixture(scope="module")
def cube_scene() -> Scene:
    return Scene([TABLE], Box((1, 1, 1)))


def test_spheres_just_above_and_below_the_table(cube_scene):
    r = 0.1
    centres = np.array([[0, 0, r + 1e-4], [0, 0, r], [0, 0, r - 1e-4], [0, 0, -0.5], [5.0 + r, 0, -0.5], [0, 0, -1.0 - r]])
    hit = cube_scene.spheres_collide(FAR, centres, r, check_object=False)
    np.testing.assert_array_equal(hit, [False, False, True, True, False, False])


def test_sphere_touching_the_object_exactly_does_not_collide(cube_scene):
    pose = np.array([0, 0, 1.0] + IDENTITY)  # cube from z = 0.5 to 1.5
    r = 0.2
    centres = np.array([[0.5 + r, 0, 1.0], [0.5 + r - 1e-3, 0, 1.0], [0, 0, 1.0], [0, 0, 1.5 + r]])
    np.testing.assert_array_equal(cube_scene.spheres_collide(pose, centres, r), [False, True, True, False])
    np.testing.assert_array_equal(cube_scene.spheres_collide(pose, centres, r, check_object=False), [False] * 4)


def test_sphere_distances_are_signed_surface_gaps(cube_scene):
    pose = np.array([0, 0, 1.0] + IDENTITY)
    env, obj = cube_scene.sphere_distances(pose, np.array([[0.9, 0, 1.0], [0, 0, 0.05]]), 0.1)
    np.testing.assert_allclose(env, [0.9, -0.05], atol=1e-12)
    np.testing.assert_allclose(obj, [0.3, 0.45 - 0.1], atol=1e-12)


def test_inactive_fingers_encoded_as_nan_never_collide(cube_scene):
    centres = np.array([[np.nan] * 3, [0, 0, 0]])
    np.testing.assert_array_equal(cube_scene.spheres_collide(FAR, centres, 0.1), [False, True])
    axes = np.array([[1.0, 0, 0]] * 2)
    np.testing.assert_array_equal(cube_scene.cylinders_collide(FAR, centres, axes, 0.1, 1.0), [False, True])


def test_rod_across_the_table_edge():
    scene = Scene([TABLE], Box((1, 1, 1)))
    r, length = 0.02, 1.0
    x_axis = [1.0, 0, 0]
    centres = np.array(
        [
            [5.0, 0, r],  # lying on the table, across its edge: touching only
            [5.0, 0, r - 1e-3],  # pressed 1 mm into the table at the edge
            [5.0 + 0.5 + 1e-3, 0, r - 0.1],  # beside the table's side, clear of it
            [5.0 + 0.5 - 1e-3, 0, -0.3],  # its end just inside the side face
        ]
    )
    hit = scene.cylinders_collide(FAR, centres, np.array([x_axis] * 4), r, length, check_object=False)
    np.testing.assert_array_equal(hit, [False, True, False, True])


def test_tilted_rod_over_the_table_corner_is_decided_exactly():
    scene = Scene([TABLE], Box((1, 1, 1)))
    r, length = 0.05, 0.4
    axis = np.array([1.0, 1.0, 1.0]) / math.sqrt(3)
    # The rod's lower end cap rim sits just above / below the table corner (5, 5, 0).
    lowest = np.array([0.0, 0.0, -0.5 * length * axis[2] - r * math.sqrt(1 - axis[2] ** 2)])
    centres = np.array([[5, 5, 0] - lowest + [0, 0, 1e-3], [4.9, 4.9, 0] - lowest - [0, 0, 1e-3]])
    hit = scene.cylinders_collide(FAR, centres, np.array([axis, axis]), r, length, check_object=False)
    np.testing.assert_array_equal(hit, [False, True])


def test_rods_against_the_object():
    scene = Scene([TABLE], Box((1, 1, 1)))
    pose = np.array([0, 0, 1.0] + IDENTITY)
    r, length = 0.02, 0.5
    centres = np.array([[0.5 + r, 0, 1.0], [0.5 + r - 1e-3, 0, 1.0]])
    axes = np.array([[0, 1.0, 0]] * 2)  # vertical-face contact along y
    np.testing.assert_array_equal(scene.cylinders_collide(pose, centres, axes, r, length), [False, True])


@pytest.mark.parametrize(
    "shape, inside, outside",
    [
        (Cylinder(0.5, 2.0), [0.4, 0, 0.9], [0.0, 0.62, 0.0]),
        (Ellipsoid((1.0, 0.5, 0.3)), [0.0, 0.0, 0.25], [0.0, 0.62, 0.0]),
    ],
)
def test_spheres_and_rods_against_curved_objects(shape, inside, outside):
    scene = Scene([TABLE], shape)
    pose = np.array([0, 0, 3.0] + IDENTITY)
    centres = np.array([inside, outside]) + [0, 0, 3.0]
    np.testing.assert_array_equal(scene.spheres_collide(pose, centres, 0.1), [True, False])
    axes = np.array([[1.0, 0, 0]] * 2)
    np.testing.assert_array_equal(scene.cylinders_collide(pose, centres, axes, 0.1, 0.2), [True, False])


def test_queries_against_a_mesh_object(ycb_assets):
    mesh = Mesh(ycb_assets / "tuna_fish_can.stl", 0.75)
    scene = Scene([TABLE], mesh)
    pose = np.array([0, 0, 2.0] + IDENTITY)
    centre = mesh.mesh.vertices.mean(axis=0) + [0, 0, 2.0]
    top = mesh.mesh.vertices[np.argmax(mesh.mesh.vertices[:, 2])] + [0, 0, 2.0]  # nothing is higher
    centres = np.array([centre, top + [0, 0, 0.05 + 1e-3], top + [0, 0, 0.05 - 1e-2]])
    np.testing.assert_array_equal(scene.spheres_collide(pose, centres, 0.05), [True, False, True])
    # A small rod wholly inside the can crosses no triangle; it still collides.
    r = 0.01
    rods = np.array([centre, top + [0, 0, r + 1e-3], top + [0, 0, r - 1e-3]])
    axes = np.array([[1.0, 0, 0]] * 3)
    np.testing.assert_array_equal(scene.cylinders_collide(pose, rods, axes, r, 0.05), [True, False, True])


def test_random_rods_agree_with_fcl_away_from_the_boundary():
    rng = np.random.default_rng(11)
    q = np.array([0.2, -0.1, 0.4, 0.89])
    q /= np.linalg.norm(q)
    block = EnvironmentPart("block", Box((1.0, 0.6, 0.4)), np.concatenate(([0.1, 0.2, 0.3], q)))
    scene = Scene([block], Box((1, 1, 1)))
    box = fcl.CollisionObject(fcl.Box(1.0, 0.6, 0.4), fcl.Transform(quat_to_rot(q), [0.1, 0.2, 0.3]))
    centres = rng.uniform(-1.0, 1.2, size=(400, 3))
    axes = rng.normal(size=(400, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    r, length, margin = 0.1, 0.8, 1e-3
    ours = scene.cylinders_collide(FAR, centres, axes, r, length, check_object=False)

    def fcl_hits(grow: float) -> np.ndarray:
        rod = fcl.Cylinder(r + grow, length + 2 * grow)
        return np.array([
            fcl.collide(fcl.CollisionObject(rod, fcl.Transform(rotation_to_align_z(a), c)), box, fcl.CollisionRequest(), fcl.CollisionResult()) > 0
            for c, a in zip(centres, axes)
        ])

    assert np.all(ours[fcl_hits(-margin)])  # clearly overlapping: we collide
    assert not np.any(ours[~fcl_hits(margin)])  # clearly apart: we do not
    assert 20 < ours.sum() < 380
