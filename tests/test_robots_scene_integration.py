"""The robot models against the real ``hidex.scene.Scene`` on shipped scenarios and recorded plans."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hidex.robots import make_robot
from hidex.scenario import load

scene_module = pytest.importorskip("hidex.scene.scene")
PLANS = Path(__file__).parent / "data" / "plans"


def single_finger_batch(points: np.ndarray, normals: np.ndarray, fingers: int, finger: int):
    batch_points = np.full((len(points), fingers, 3), np.nan)
    batch_normals = np.zeros((len(points), fingers, 3))
    batch_points[:, finger], batch_normals[:, finger] = points, normals
    return batch_points, batch_normals


def test_ddhand_rods_against_the_occluded_grasp_scene():
    scenario = load("occluded_grasp")
    robot = make_robot(scenario)
    scene = scene_module.Scene.from_scenario(scenario)
    surface = scenario.object.surface
    batch = single_finger_batch(surface.points, surface.normals, 2, 0)
    clear = robot.collision_feasibility_many(scenario.start, *batch, scene)
    single = [bool(robot.collision_feasibility(scenario.start, p, n, scene)) for p, n in zip(*batch)]
    assert clear.tolist() == single
    bottom = surface.normals[:, 2] > 0.5  # inward +z: the face on the table
    assert not clear[bottom].any()
    top = surface.normals[:, 2] < -0.5
    top_left = top & (surface.points[:, 0] < 1.0)  # away from block_2 on the right
    assert clear[top_left].all()
    # a relocation across the top face keeps every waypoint clear of the table and block_2
    k = np.flatnonzero(top_left)
    start, end = (surface.points[k[0]], surface.normals[k[0]]), (surface.points[k[-1]], surface.normals[k[-1]])
    path = robot.relocation_path(scenario.start, 0, start, end, scene)
    assert path is not None and len(path) >= 4


def assert_rows_collision_free(scenario, rows: np.ndarray) -> None:
    """Rows of per-finger contact point and normal (object frame) then the object pose."""
    robot = make_robot(scenario)
    scene = scene_module.Scene.from_scenario(scenario)
    n = robot.finger_count
    for row in rows:
        fingers = row[: 6 * n].reshape(n, 6)
        assert robot.collision_feasibility(row[6 * n :], fingers[:, :3], fingers[:, 3:], scene)


def test_delta_planned_fingertips_are_collision_free_in_the_passage_scene():
    """Our recorded passage_6 plan (tests/data/plans): its step poses and the object paths between them."""
    rows = np.loadtxt(PLANS / "delta_passage_6.csv", delimiter=",", ndmin=2)
    assert len(rows) > 20 and np.isnan(rows).any()  # fingers off the object are in it too
    assert_rows_collision_free(load("passage_6"), rows)


def test_delta_reference_fingertips_are_collision_free_in_the_passage_scene(reference_data):
    folder = reference_data / "delta_array_tasks" / "passage"
    assert_rows_collision_free(load(folder), np.genfromtxt(folder / "output.csv", delimiter=",", max_rows=20))


@pytest.mark.parametrize("name", ["occluded_grasp", "cube_reorient", "flip_pinch", "peg_in_hole_side",
                                  "peg_in_hole_upward", "passage_2", "passage_6", "planar_reorient_5",
                                  "planar_reorient_6"])
def test_park_points_are_clear_of_the_scene_at_the_start_and_the_goal(name):
    """Fingers that never touch the object sit at their park points while it moves."""
    scenario = load(name)
    robot = make_robot(scenario)
    scene = scene_module.Scene.from_scenario(scenario)
    for pose in (scenario.start, scenario.goal.pose):
        for finger, park in enumerate(robot.park_positions()):
            assert not robot.free_finger_collides(pose, finger, park[None], scene)[0], (name, finger)
    assert robot.inverse_kinematics(np.full((1, robot.finger_count, 3), np.nan)).ok.all()
