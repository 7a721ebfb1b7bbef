"""planner.edge_clearance: candidate contacts keep a fingertip radius inside their face's edges."""

import numpy as np
import pytest

from hidex.geometry.shapes import Box, Cylinder, face_edge_distance
from hidex.robots import make_robot
from hidex.scenario import load
from hidex.scene.scene import Scene
from hidex.search.task import Task


def test_box_margin_is_the_nearer_edge_of_the_face():
    plate = Box((3.4, 3.4, 1.0))
    points = np.array([[1.7, 0.0, 0.49], [-0.93, 0.0, 0.5], [0.0, -1.7, -0.2]])
    normals = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    np.testing.assert_allclose(face_edge_distance(plate, points, normals), [0.01, 0.77, 0.3])


def test_shapes_without_modelled_edges_keep_every_point():
    can = Cylinder(radius=1.0, height=2.0)
    assert np.isinf(face_edge_distance(can, np.zeros((3, 3)), np.tile([0.0, 0.0, 1.0], (3, 1)))).all()


def task_of(name: str, clearance: float) -> Task:
    scenario = load(name, overrides={"planner.edge_clearance": clearance})
    return Task(scenario, Scene.from_scenario(scenario), make_robot(scenario), np.random.default_rng(0))


@pytest.mark.parametrize("name", ["flip_pinch", "passage_2"])
def test_candidates_keep_a_fingertip_radius_inside_the_faces(name):
    every, kept = task_of(name, 0.0), task_of(name, 1.0)
    shape = kept.scenario.object.shape
    assert 0 < kept.n_points < every.n_points
    margins = face_edge_distance(shape, kept.surface_points, kept.surface_normals)
    assert margins.min() >= kept.robot.fingertip_radius
    dropped = face_edge_distance(shape, every.surface_points, every.surface_normals) < kept.robot.fingertip_radius
    assert dropped.sum() == every.n_points - kept.n_points


def test_initial_contacts_stay_candidates():
    task = task_of("peg_in_hole_side", 1e3)  # no point is that far inside a face
    starts = [c for c in task.scenario.initial_contacts if c is not None]
    assert task.n_points == len(starts)
    assert all(i >= 0 for i in task.initial_fingers)
