"""Every reference task folder loads into the model with the numbers scenarios.md lists."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from hidex.errors import ScenarioError
from hidex.scenario import load
from hidex.scenario.model import DDHand, DeltaArray, FreeSpheres
from tests.conftest import REFERENCE_DATA

TASKS = [
    "pick_card", "bookshelf", "peg_out_hole", "reorient", "inhand",
    "ddhand_tasks/ddhand_occluded_grasp", "ddhand_tasks/ddhand_push_reorient", "ddhand_tasks/ddhand_flip_pinch",
    "ddhand_tasks/ddhand_peg_in_hole_side", "ddhand_tasks/ddhand_peg_in_hole_upward",
    "delta_array_tasks/passage", "delta_array_tasks/planar_reorient",
]  # fmt: skip


def test_every_reference_folder_is_covered():
    found = sorted(str(p.parent.relative_to(REFERENCE_DATA)) for p in REFERENCE_DATA.rglob("setup.yaml"))
    assert found == sorted(TASKS)


@pytest.mark.parametrize("task", TASKS)
def test_reference_folder_loads(task):
    s = load(REFERENCE_DATA / task)
    assert s.name == task.split("/")[-1]
    assert s.source == REFERENCE_DATA / task
    assert s.units == ("cm" if "/" in task else "unitless")
    assert len(s.content_hash) == 64
    np.testing.assert_allclose(np.linalg.norm(s.object.surface.normals, axis=1), 1.0)
    assert s.planner.seed >= 0


def test_pick_card():
    s = load(REFERENCE_DATA / "pick_card")
    np.testing.assert_allclose(
        s.object.surface.points, [[0.75, 0, 0.25], [0.75, 0, -0.25], [0.85, 0, 0.25], [0.85, 0, -0.25]]
    )
    np.testing.assert_allclose(s.object.surface.normals[:, 2], [-1, 1, -1, 1])
    assert (s.friction.robot, s.friction.environment) == (0.7, 0.2)
    np.testing.assert_allclose(s.start, [0, 0, 0.25, 0, 0, 0, 1])
    assert s.robot == FreeSpheres(count=2, radius=0.15, patch_contact=True, placement="centred")
    assert s.goal.tolerance == 0.35
    p = s.planner
    assert (p.rrt.max_samples, p.rrt.goal_bias, p.rrt.extend_translation, p.rrt.extend_rotation_deg) == (50, 0.7, 0.75, 35)
    assert (p.rrt.weight_rotation, p.rrt.weight_translation, p.grasp_measure_length) == (0.4, 1.0, 0.25)
    m = p.mcts
    assert (m.l1_first_iterations, m.l1_iterations, m.l2_first_iterations, m.l2_iterations) == (5, 3, 20, 5)
    assert (m.final_l2_first_iterations, m.final_l2_iterations, m.max_time) == (50, 5, 5.0)
    assert p.seed == 0  # the reference's -1 (clock) becomes our default seed
    np.testing.assert_allclose(s.environment[0].pose, [0, 0, -0.0999, 0, 0, 0, 1])


def test_bookshelf_disabled_directions_keep_all_four_points():
    s = load(REFERENCE_DATA / "bookshelf")
    assert len(s.object.surface) == 4
    assert [p.name for p in s.environment] == ["block_1", "block_2", "block_3", "block_4"]
    assert (s.friction.robot, s.friction.environment, s.robot.count) == (0.9, 0.1, 3)
    np.testing.assert_allclose(s.object.weight, [0, 0, -1, 0, 0, 0])
    np.testing.assert_allclose(s.planner.rrt.sampling.position_lower, [-1, -6, 0])


def test_peg_out_hole_keeps_the_reference_ninth_point():
    s = load(REFERENCE_DATA / "peg_out_hole")
    assert len(s.object.surface) == 9
    np.testing.assert_allclose(s.object.surface.points[-1], [0, 0, 4])  # 2 above the top face, as shipped
    assert s.robot.radius == 0.36 and s.planner.refine_enabled and s.planner.refine_distance == 2.0


def test_reorient_subsamples_400_points_to_100_deterministically():
    a, b = load(REFERENCE_DATA / "reorient"), load(REFERENCE_DATA / "reorient")
    assert len(a.object.surface) == 100
    np.testing.assert_array_equal(a.object.surface.points, b.object.surface.points)
    assert a.dynamics == "quasidynamic" and a.robot.count == 1 and a.planner.mcts.final_l2_first_iterations == 20


def test_inhand():
    s = load(REFERENCE_DATA / "inhand")
    assert s.object.shape.kind == "mesh" and s.object.shape.scale == 0.75
    assert len(s.object.surface) == 100
    assert isinstance(s.robot, FreeSpheres) and s.robot.count == 4 and len(s.robot.workspaces) == 4
    np.testing.assert_allclose(s.robot.workspaces[0], [-0.75, -0.25, -0.625, 0.625, -0.625, 0.625])
    assert s.planner.level_2_sampler == "inhand" and s.planner.level_1_reward == "InhandLevel1Reward"
    assert s.environment[0].pose[2] == -1000  # the file's own far-away block is kept


def test_occluded_grasp_drops_the_face_touching_the_block():
    s = load(REFERENCE_DATA / "ddhand_tasks/ddhand_occluded_grasp")
    assert len(s.object.surface) == 30
    assert not np.any(s.object.surface.normals[:, 0] < -0.9)  # the +x face (inward normal -x) is gone
    r = s.robot
    assert isinstance(r, DDHand) and r.scale == 100 and r.finger_type == "horizontal"
    np.testing.assert_allclose(r.hand_pose, [-1, 0, 8.3, 0, 0, 0, 1])
    np.testing.assert_allclose(r.calibration_location, [-1.7, 0, 0.5])
    np.testing.assert_allclose(r.default_locations, [[-1.7, 0, 1], [1.7, 0, 1]])
    assert r.relocation_distance == 0.8 and s.planner.rrt.search_with_manipulator_config
    np.testing.assert_allclose(s.object.inertia, np.diag([0.1, 0.1, 0.1, 0.0167, 0.0167, 0.0167]))


def test_push_reorient_and_flip_pinch():
    push = load(REFERENCE_DATA / "ddhand_tasks/ddhand_push_reorient")
    assert push.planner.seed == 1 and len(push.object.surface) == 40 and push.friction.robot == 0.7
    flip = load(REFERENCE_DATA / "ddhand_tasks/ddhand_flip_pinch")
    assert flip.dynamics == "quasidynamic" and not flip.planner.rrt.sampling.so3
    np.testing.assert_allclose(flip.planner.rrt.sampling.axis, [0, 1, 0])
    assert flip.planner.rrt.weight_translation == 0.5


@pytest.mark.parametrize("task, weight", [("ddhand_peg_in_hole_side", [0.1, 0, 0]), ("ddhand_peg_in_hole_upward", [0, 0, 0.1])])
def test_peg_in_hole_initial_contacts_are_kept_and_appended(task, weight):
    s = load(REFERENCE_DATA / "ddhand_tasks" / task)
    assert len(s.object.surface) == 42  # 40 grid points + the two initial contacts
    first, second = s.initial_contacts
    np.testing.assert_allclose([first.point, first.normal], [[-0.5, 0, 1.275], [1, 0, 0]])
    np.testing.assert_allclose([second.point, second.normal], [[0.5, 0, 1.275], [-1, 0, 0]])
    np.testing.assert_allclose(s.object.surface.points[-2:], [first.point, second.point])
    np.testing.assert_allclose(s.object.weight[:3], weight)
    assert len(s.environment) == 5


def test_delta_array_tasks():
    passage = load(REFERENCE_DATA / "delta_array_tasks/passage")
    r = passage.robot
    assert isinstance(r, DeltaArray) and r.finger_count == 6
    np.testing.assert_allclose(r.locations[4], [0, -5.914, 0])
    assert (r.finger_radius, r.workspace_radius, r.workspace_height, r.patch_contact) == (0.75, 2.4, 6, True)
    assert len(passage.object.surface) == 40 and passage.planner.grasp_measure_length == 9
    assert passage.planner.rrt.goal_bias == 1.0
    reorient = load(REFERENCE_DATA / "delta_array_tasks/planar_reorient")
    assert reorient.robot.finger_count == 5 and reorient.object.shape.size == (20, 2.5, 2.5)
    np.testing.assert_allclose(reorient.start[3:], [0, 0, np.sqrt(0.5), np.sqrt(0.5)])


def test_setup_yaml_path_and_folder_load_the_same():
    a = load(REFERENCE_DATA / "pick_card")
    b = load(str(REFERENCE_DATA / "pick_card" / "setup.yaml"))
    assert a.content_hash == b.content_hash and a.source == b.source


def test_missing_environment_means_no_environment(tmp_path):
    folder = tmp_path / "inhand"
    shutil.copytree(REFERENCE_DATA / "inhand", folder, ignore=shutil.ignore_patterns("*.stl", "*.csv"))
    text = (folder / "setup.yaml").read_text()
    start = text.index("environment: # maximum 20 blocks")
    text = text[:start] + text[text.index("transition_pruning", start) :]
    assets = REFERENCE_DATA / "inhand" / "assets"
    text = text.replace('"assets/', f'"{assets}/')
    (folder / "setup.yaml").write_text(text)
    assert load(folder).environment == ()


def test_contact_file_none_samples_the_mesh(tmp_path):
    folder = tmp_path / "inhand"
    folder.mkdir()
    text = (REFERENCE_DATA / "inhand" / "setup.yaml").read_text()
    text = text.replace('contact_file: "assets/banana.csv"', 'contact_file: "none"')
    text = text.replace('"assets/', f'"{REFERENCE_DATA / "inhand" / "assets"}/')
    (folder / "setup.yaml").write_text(text)
    a, b = load(folder), load(folder)
    assert len(a.object.surface) == 100
    np.testing.assert_array_equal(a.object.surface.points, b.object.surface.points)


def test_negate_contact_normal_flips_the_cylinder_normals_inward(tmp_path):
    folder = tmp_path / "cylinder"
    folder.mkdir()
    text = (REFERENCE_DATA / "inhand" / "setup.yaml").read_text()
    text = text.replace("banana", "cylindar_l_2_r_1").replace("negate_contact_normal: false", "negate_contact_normal: true")
    text = text.replace("scale: 0.75", "scale: 0.5").replace('"assets/', f'"{REFERENCE_DATA / "inhand" / "assets"}/')
    (folder / "setup.yaml").write_text(text)
    surface = load(folder).object.surface
    assert np.einsum("ij,ij->i", surface.points, surface.normals).max() < 0  # every normal points inward


def test_reference_overrides_use_our_field_names():
    s = load(REFERENCE_DATA / "pick_card", overrides={"planner.seed": 3, "goal.tolerance": 0.5, "planner.mcts.max_time": 9})
    assert (s.planner.seed, s.goal.tolerance, s.planner.mcts.max_time) == (3, 0.5, 9.0)
    with pytest.raises(ScenarioError, match="overrides: object.weight: cannot be set on a reference task folder"):
        load(REFERENCE_DATA / "pick_card", overrides={"object.weight": [0, 0, -1, 0, 0, 0]})
