"""Planar robots (the DDHand) move the object in their plane, whatever the start's own turn."""

import numpy as np
import pytest

from hidex.geometry.rotation import quat_conj, quat_mul
from hidex.robots import make_robot
from hidex.scenario import load
from hidex.scene import Scene
from hidex.search import SearchSettings, plan_scenario
from hidex.search.rrt import RRT
from hidex.search.task import Task
from hidex.search.verify import verify_plan

YAW_45 = [0, 0, 0.3826834, 0.9238795]  # 45° about z: the cube's side faces are oblique to the rods

SLIDE = f"""
format: hidex/1
name: yawed_slide
units: cm
object:
  shape: {{box: {{size: [2, 2, 2]}}}}
  surface_points: {{sample: {{count: 60, seed: 0}}, disabled_normals: [[0, 0, 1]]}}
  weight: [0, 0, -0.1, 0, 0, 0]
environment:
  - {{name: table, box: {{size: [20, 20, 1]}}, pose: [0, 0, -0.5, 0, 0, 0, 1]}}
friction: {{environment: 0.4, robot: 0.8}}
dynamics: quasistatic
robot:
  ddhand: {{hand_pose: [0, 0, 8.3, 0, 0, 0, 1], scale: 100}}
start: [-1, 0, 1, {", ".join(map(str, YAW_45))}]
goal: {{pose: [1, 0, 1, {", ".join(map(str, YAW_45))}], tolerance: 0.3}}
planner:
  rrt:
    sampling: {{position_lower: [-1.5, 0, 1], position_upper: [1.5, 0, 1], so3: false, axis: [0, 1, 0]}}
"""


@pytest.fixture()
def yawed_slide(tmp_path):
    path = tmp_path / "yawed_slide.yaml"
    path.write_text(SLIDE)
    return load(path)


def _turned_about_y(q: np.ndarray, start: np.ndarray) -> bool:
    """q is the start turned about the world y axis (the DDHand's plane normal)."""
    turn = quat_mul(q, quat_conj(start))
    return abs(turn[0]) < 1e-9 and abs(turn[2]) < 1e-9


def test_samples_turn_the_start_about_the_plane_normal(yawed_slide):
    task = Task(yawed_slide, Scene.from_scenario(yawed_slide), make_robot(yawed_slide), np.random.default_rng(0))
    rrt = RRT(task, yawed_slide.start, SearchSettings())
    for _ in range(50):
        sample = rrt.sample_pose()
        assert sample[1] == pytest.approx(0.0) and _turned_about_y(sample[3:], yawed_slide.start[3:])


@pytest.mark.parametrize("seed", [0, 1])
def test_a_yawed_object_plans_and_stays_in_the_hands_plane(yawed_slide, seed):
    result = plan_scenario(yawed_slide, seed=seed)
    assert result.solved, result.failure
    assert verify_plan(result.plan, yawed_slide) == []
    for step in result.plan.steps:
        for pose in step.path:
            assert abs(pose[1]) < 1e-9, "the object left the hand's x-z plane"
            assert _turned_about_y(pose[3:], yawed_slide.start[3:])
