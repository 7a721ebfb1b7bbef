"""Scenes built from loaded scenarios: the tasks start in contact where they should.

The shipped pick_card, bookshelf and peg_out_hole are the reference planner's tasks of those names
(their environments and start poses are the same); the reference folders themselves are checked
too when ``HIDEX_REFERENCE_DATA`` names them.
"""

from __future__ import annotations

import numpy as np
import pytest

from hidex.geometry import Box, Mesh, transform_points
from hidex.scenario import load
from hidex.scene import Scene, default_touch_distance


START_CONTACTS = [("peg_out_hole", 4), ("pick_card", 4), ("bookshelf", 4)]


def assert_starts_on_its_support(scenario, count: int) -> None:
    scene = Scene.from_scenario(scenario)
    c = scene.contacts(scenario.start)
    assert len(c) == count
    assert np.all(c.distances < 0) and np.all(c.distances > -1e-3)
    assert scene.max_penetration(scenario.start) == pytest.approx(-c.distances.min())


@pytest.mark.parametrize("name, count", START_CONTACTS)
def test_shipped_tasks_start_on_their_support(name, count):
    assert_starts_on_its_support(load(name), count)


@pytest.mark.parametrize("task, count", START_CONTACTS)
def test_reference_tasks_start_on_their_support(reference_data, task, count):
    assert_starts_on_its_support(load(reference_data / task), count)


def assert_floor_corners(scenario) -> None:
    scene = Scene.from_scenario(scenario)
    c = scene.contacts(scenario.start)
    world = transform_points(scenario.start, c.points)
    np.testing.assert_allclose(world[:, 2], 1e-4 + c.distances, atol=1e-12)  # floor top at z = 1e-4
    assert set(c.parts) == {4}  # block_5, the floor


def test_peg_out_of_hole_start_contacts_are_the_floor_corners():
    assert_floor_corners(load("peg_out_hole"))


def test_reference_peg_out_of_hole_start_contacts_are_the_floor_corners(reference_data):
    assert_floor_corners(load(reference_data / "peg_out_hole"))


def test_default_touch_distance_shrinks_for_thin_objects(ycb_assets):
    assert default_touch_distance(Box((1, 1, 1))) == 0.01
    assert default_touch_distance(Box((2, 2, 0.5))) == pytest.approx(0.005)
    banana = Mesh(ycb_assets / "banana.stl", 0.75)
    assert default_touch_distance(banana) == pytest.approx(0.01 * np.ptp(banana.mesh.vertices[:, 2]))
