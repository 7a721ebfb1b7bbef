"""Reference-style task folders (``setup.yaml`` + ``assets/``) load into the model.

By default on task folders of our own (``tests/data/folders``), written to reach every feature of
``hidex.scenario.reference``: each object kind, the three robot sections, planner options (all
written out, or left to our defaults), initial contacts, disabled directions, subsampling,
sampled surfaces, negated normals and environment parts of every kind. The reference planner's
own folders, with the numbers they hold, are checked when ``HIDEX_REFERENCE_DATA`` names them.
"""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import numpy as np
import pytest
import trimesh

from hidex.errors import ScenarioError
from hidex.geometry.shapes import Box, Cylinder, Ellipsoid
from hidex.scenario import load
from hidex.scenario.model import DDHand, DeltaArray, FreeSpheres, MCTSOptions, PlannerOptions, RRTOptions
from hidex.search import plan_scenario
from tests.conftest import FOLDERS

OURS = sorted(p.parent.name for p in FOLDERS.glob("*/setup.yaml"))
UNITS = {"ddhand_lift": "cm", "ddhand_peg": "cm", "delta_push": "cm"}


def edited_copy(tmp_path: Path, name: str, edit) -> Path:
    """A copy of our folder ``name`` (assets included) whose setup.yaml is ``edit(text)``."""
    folder = tmp_path / name
    shutil.copytree(FOLDERS / name, folder)
    setup = folder / "setup.yaml"
    setup.write_text(edit(setup.read_text()))
    return folder


def file_points(name: str, file: str, size) -> np.ndarray:
    return file_points_of(FOLDERS / name, file, size)


def file_points_of(folder: Path, file: str, size) -> np.ndarray:
    rows = np.loadtxt(folder / "assets" / file, delimiter=",", ndmin=2)
    return rows[:, :3] * np.asarray(size, dtype=float)


def plan_to_first_solution(scenario, seed: int):
    """``plan_scenario`` stopped once a first solution exists (its plan finalised as usual)."""
    found = [False]

    def progress(snapshot) -> None:
        found[0] = found[0] or snapshot.best_value > 0

    return plan_scenario(scenario, seed=seed, progress=progress, stop=lambda: found[0])


def test_our_folders_are_the_ones_listed():
    assert OURS == ["card", "cube", "ddhand_lift", "ddhand_peg", "delta_push", "peg_out_hole", "prism", "roller", "shelf", "well"]


@pytest.mark.parametrize("name", OURS)
def test_our_folder_loads(name):
    s = load(FOLDERS / name)
    assert s.name == name and s.source == FOLDERS / name
    assert s.units == UNITS.get(name, "unitless")
    assert len(s.content_hash) == 64
    np.testing.assert_allclose(np.linalg.norm(s.object.surface.normals, axis=1), 1.0)
    assert s.planner.seed >= 0


def test_card_box_points_and_every_planner_option():
    s = load(FOLDERS / "card")
    # the file's unit-cube points scaled by the 2 × 1 × 0.4 box; its malformed last row is skipped
    np.testing.assert_allclose(s.object.surface.points, [[0.6, 0, 0.2], [0.6, 0, -0.2], [0.9, 0, 0.2], [0.9, 0, -0.2]])
    np.testing.assert_allclose(s.object.surface.normals[:, 2], [-1, 1, -1, 1])
    assert s.object.shape == Box((2.0, 1.0, 0.4))
    assert (s.friction.robot, s.friction.environment, s.dynamics) == (0.6, 0.3, "quasistatic")
    np.testing.assert_allclose(s.start, [0, 0, 0.2, 0, 0, 0, 1])
    np.testing.assert_allclose(s.goal.pose, [2, 0, 1.2, 0, np.sqrt(0.5), 0, np.sqrt(0.5)])
    np.testing.assert_allclose(s.object.weight, [0, 0, -0.2, 0, 0, 0])
    np.testing.assert_allclose(s.object.inertia, np.diag([1, 1, 1, 0.1, 0.1, 0.1]))
    assert s.robot == FreeSpheres(count=2, radius=0.12, patch_contact=True, placement="centred")
    assert s.goal.tolerance == 0.3
    p = s.planner
    assert (p.rrt.max_samples, p.rrt.goal_bias, p.rrt.extend_translation, p.rrt.extend_rotation_deg) == (40, 0.6, 0.6, 40)
    assert (p.rrt.weight_rotation, p.rrt.weight_translation, p.grasp_measure_length) == (0.5, 1.0, 0.3)
    np.testing.assert_allclose([p.rrt.sampling.position_lower, p.rrt.sampling.position_upper], [[-1, -1, 0], [4, 1, 0.6]])
    assert p.rrt.sampling.so3 and not p.rrt.search_with_manipulator_config
    m = p.mcts
    assert (m.l1_first_iterations, m.l1_iterations, m.l2_first_iterations, m.l2_iterations) == (6, 2, 15, 4)
    assert (m.final_l2_first_iterations, m.final_l2_iterations, m.max_time) == (30, 3, 4.0)
    assert (p.refine_enabled, p.refine_distance, p.transition_pruning, p.characteristic_length) == (False, 0.4, False, 1.0)
    assert (p.level_1_reward, p.level_2_reward, p.level_2_sampler) == ("CMGLevel1Reward", "CMGLevel2Reward", "env")
    assert p.seed == 0  # the reference's -1 (seed from the clock) becomes our default seed
    assert [e.name for e in s.environment] == ["block_1"]
    np.testing.assert_allclose(s.environment[0].pose, [0, 0, -0.0999, 0, 0, 0, 1])
    assert s.initial_contacts is None


def test_shelf_disabled_directions_workspaces_and_block_order():
    s = load(FOLDERS / "shelf")
    # six face centres; the bottom face (inward +z) and the +y face (inward -y) are disabled
    np.testing.assert_allclose(s.object.surface.points, [[-0.5, 0, 0], [0.5, 0, 0], [0, -1.5, 0], [0, 0, 1]])
    np.testing.assert_allclose(s.object.surface.normals, [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, 0, -1]])
    assert [p.name for p in s.environment] == ["block_1", "block_2", "block_3"]  # by number, not file order
    assert s.environment[2].shape == Box((4.0, 0.2, 4.0))
    np.testing.assert_allclose(s.environment[2].pose[:3], [0, -2, 2])
    r = s.robot
    assert isinstance(r, FreeSpheres) and (r.count, r.radius, r.patch_contact) == (3, 0.2, False)
    np.testing.assert_allclose(r.workspaces, [[-3, 3, -3, 3, 0, 5], [-3, 3, -3, 3, 0, 5], [-3, 0, -3, 3, 0, 5]])
    p = s.planner
    assert (p.seed, p.refine_enabled, p.refine_distance, p.transition_pruning) == (5, True, 1.5, True)
    assert (p.characteristic_length, p.grasp_measure_length) == (1.5, -1.0)
    assert (s.friction.robot, s.friction.environment) == (0.9, 0.15)


def test_cube_subsamples_150_points_to_60_deterministically_in_file_order():
    a, b = load(FOLDERS / "cube"), load(FOLDERS / "cube")
    assert len(a.object.surface) == 60
    np.testing.assert_array_equal(a.object.surface.points, b.object.surface.points)  # seeded: the same every load
    rows = file_points("cube", "cube_grid.csv", [1, 1, 1])
    index = [int(np.flatnonzero((rows == p).all(axis=1))[0]) for p in a.object.surface.points]
    assert np.all(np.diff(index) > 0)  # a subset of the file's rows, in file order
    assert a.dynamics == "quasidynamic" and a.robot.count == 1
    rrt = a.planner.rrt
    assert not rrt.sampling.so3 and rrt.extend_rotation_deg == 45
    np.testing.assert_allclose(rrt.sampling.axis, [0, 1, 0])
    assert a.planner.mcts.final_l2_first_iterations == 15


def test_prism_mesh_with_negated_normals_and_finger_workspaces():
    s = load(FOLDERS / "prism")
    shape = s.object.shape
    assert shape.kind == "mesh" and shape.scale == 0.5 and shape.path == FOLDERS / "prism" / "assets" / "prism.stl"
    surface = s.object.surface
    assert len(surface) == 26  # 6 faces × 3 + 2 caps × 4
    assert np.einsum("ij,ij->i", surface.points, surface.normals).max() < 0  # negated: every normal points inward
    _, distance, _ = trimesh.proximity.closest_point(shape.mesh, surface.points)
    assert distance.max() < 1e-9  # the file's points scaled with the mesh lie on it
    assert isinstance(s.robot, FreeSpheres) and s.robot.count == 4 and len(s.robot.workspaces) == 4
    np.testing.assert_allclose(s.robot.workspaces[0], [-0.7, -0.2, -0.6, 0.6, -0.6, 0.6])
    assert s.planner.level_2_sampler == "inhand" and s.planner.level_1_reward == "InhandLevel1Reward"
    assert s.environment[0].pose[2] == -500  # the file's own far-away block is kept
    assert s.planner.seed == 3


def test_prism_normals_as_written_without_negation(tmp_path):
    folder = edited_copy(tmp_path, "prism", lambda t: t.replace("negate_contact_normal: true", "negate_contact_normal: false"))
    surface = load(folder).object.surface
    assert np.einsum("ij,ij->i", surface.points, surface.normals).min() > 0  # the file's outward normals


def test_missing_environment_means_no_environment(tmp_path):
    def drop_environment(text: str) -> str:
        start = text.index("environment: #")
        return text[:start] + text[text.index("transition_pruning", start):]

    assert load(edited_copy(tmp_path, "prism", drop_environment)).environment == ()


def test_contact_file_none_samples_the_mesh(tmp_path):
    folder = edited_copy(tmp_path, "prism", lambda t: t.replace('contact_file: "assets/prism.csv"', 'contact_file: "none"'))
    a, b = load(folder), load(folder)
    assert len(a.object.surface) == 100  # maximum_surface_contact_points
    np.testing.assert_array_equal(a.object.surface.points, b.object.surface.points)
    _, distance, _ = trimesh.proximity.closest_point(a.object.shape.mesh, a.object.surface.points)
    assert distance.max() < 1e-9


def test_ddhand_lift_drops_the_face_against_the_block():
    s = load(FOLDERS / "ddhand_lift")
    assert len(s.object.surface) == 18  # 24 outline points less the 6 of the +x face
    assert not np.any(s.object.surface.normals[:, 0] < -0.9)  # the +x face (inward normal -x) is gone
    r = s.robot
    assert isinstance(r, DDHand) and r.scale == 100 and r.finger_type == "horizontal"
    np.testing.assert_allclose(r.hand_pose, [-0.5, 0, 8, 0, 0, 0, 1])
    np.testing.assert_allclose(r.calibration_location, [-1.6, 0, 0.4])
    np.testing.assert_allclose(r.default_locations, [[-1.6, 0, 0.9], [1.6, 0, 0.9]])
    assert r.relocation_distance == 0.7 and s.planner.rrt.search_with_manipulator_config
    np.testing.assert_allclose(s.object.inertia, np.diag([0.2, 0.2, 0.2, 0.03, 0.03, 0.03]))
    assert s.planner.seed == 2 and s.initial_contacts is None


def test_ddhand_peg_initial_contacts_are_kept_and_appended():
    s = load(FOLDERS / "ddhand_peg")
    assert len(s.object.surface) == 26  # 24 outline points + the two initial contacts
    first, second = s.initial_contacts
    np.testing.assert_allclose([first.point, first.normal], [[-0.5, 0, 1.0], [1, 0, 0]])  # the normal made unit
    np.testing.assert_allclose([second.point, second.normal], [[0.5, 0, 1.0], [-1, 0, 0]])
    np.testing.assert_allclose(s.object.surface.points[-2:], [first.point, second.point])  # finger 1 first
    np.testing.assert_allclose(s.object.surface.normals[-2:], [first.normal, second.normal])
    r = s.robot
    assert r.finger_type == "vertical" and r.relocation_distance == 0.6
    assert r.calibration_location is None and r.default_locations is None
    assert len(s.environment) == 5 and s.dynamics == "quasidynamic"
    rrt = s.planner.rrt
    assert not rrt.sampling.so3 and (rrt.weight_translation, rrt.weight_rotation) == (0.5, 0.2)
    np.testing.assert_allclose(rrt.sampling.axis, [0, 1, 0])


def test_delta_push_locations_and_some_initial_contacts():
    s = load(FOLDERS / "delta_push")
    r = s.robot
    assert isinstance(r, DeltaArray) and r.finger_count == 6
    np.testing.assert_allclose(r.locations[4], [-2, 3, 0])
    assert (r.finger_radius, r.workspace_radius, r.workspace_height, r.patch_contact) == (0.6, 2.2, 5, True)
    assert [c is None for c in s.initial_contacts] == [True, False, True, True, False, True]
    np.testing.assert_allclose(s.initial_contacts[1].point, [0, -1, 0])
    np.testing.assert_allclose(s.initial_contacts[4].normal, [0, -1, 0])
    assert len(s.object.surface) == 22  # 20 side points + the two initial contacts
    assert s.object.shape == Box((6.0, 2.0, 2.0))
    np.testing.assert_allclose(s.start[3:], [0, 0, np.sqrt(0.5), np.sqrt(0.5)])
    assert s.planner.grasp_measure_length == 6 and s.planner.rrt.goal_bias == 1.0


def test_roller_samples_its_cylinder_orders_every_part_kind_and_defaults_the_options():
    s = load(FOLDERS / "roller")
    assert s.object.shape == Cylinder(0.5, 2.0)
    surface = s.object.surface
    assert len(surface) == 40  # contact_file "none": maximum_surface_contact_points sampled
    assert not np.any(surface.normals[:, 2] > 0.9)  # none on the disabled bottom cap
    assert [p.name for p in s.environment] == ["block_1", "ellipsoid_1", "cylinder_1", "block_2"]  # k, then kind
    assert [type(p.shape) for p in s.environment] == [Box, Ellipsoid, Cylinder, Box]
    assert s.environment[2].shape == Cylinder(0.5, 1.0)
    assert s.dynamics == "force_closure" and s.robot.patch_contact is False
    # the file sets only the sampling box and the goal threshold: every other option is our default
    p = s.planner
    assert dataclasses.replace(p, rrt=None) == PlannerOptions(rrt=None)
    assert dataclasses.replace(p.rrt, sampling=None) == RRTOptions(sampling=None)
    assert p.mcts == MCTSOptions()
    np.testing.assert_allclose(p.rrt.sampling.position_upper, [2, 1, 2])


def test_an_ellipsoid_object(tmp_path):
    folder = edited_copy(tmp_path, "roller", lambda t: t.replace("cylinder_object:\n  radius: 0.5\n  height: 2",
                                                                   "ellipsoid_object:\n  semi_axis: [0.8, 0.5, 1]"))
    s = load(folder)
    assert s.object.shape == Ellipsoid((0.8, 0.5, 1.0)) and len(s.object.surface) == 40


def test_well_points_off_the_surface_move_onto_it():
    """The file's (0, 0, 1) scales to 1 above the peg's top face; a contact point of ours lies on the
    surface, so it moves to the nearest surface point (here along its normal: the top centre)."""
    s = load(FOLDERS / "well")
    np.testing.assert_allclose(s.object.surface.points[-1], [0, 0, 1])
    np.testing.assert_allclose(s.object.surface.normals[-1], [0, 0, -1])
    np.testing.assert_allclose(s.object.surface.points[:-1], file_points("well", "well_points.csv", [1, 1, 2])[:-1])


def test_well_fingertip_radius_is_a_clearance_and_the_folder_plans():
    """0.18 is the reference's clearance sphere on the contact point (wider than the 0.15 gap beside
    the peg, narrower than the 0.3 left once the peg leans on a wall): the folder plans as written."""
    s = load(FOLDERS / "well")
    assert s.robot == FreeSpheres(count=3, radius=0.18, patch_contact=True, placement="centred")
    result = plan_to_first_solution(s, seed=1)
    assert result.solved, result.failure


def test_setup_yaml_path_and_folder_load_the_same():
    a = load(FOLDERS / "card")
    b = load(str(FOLDERS / "card" / "setup.yaml"))
    assert a.content_hash == b.content_hash and a.source == b.source


def test_the_content_hash_follows_the_files_not_the_folder(tmp_path):
    copied = edited_copy(tmp_path, "card", lambda t: t)
    assert load(copied).content_hash == load(FOLDERS / "card").content_hash
    points = copied / "assets" / "edge_points.csv"
    points.write_text(points.read_text().replace("0.45,0,0.5,0,0,-1", "0.4,0,0.5,0,0,-1"))
    assert load(copied).content_hash != load(FOLDERS / "card").content_hash


def test_reference_overrides_use_our_field_names():
    s = load(FOLDERS / "card", overrides={"planner.seed": 3, "goal.tolerance": 0.5, "planner.mcts.max_time": 9})
    assert (s.planner.seed, s.goal.tolerance, s.planner.mcts.max_time) == (3, 0.5, 9.0)
    with pytest.raises(ScenarioError, match="overrides: object.weight: cannot be set on a reference task folder"):
        load(FOLDERS / "card", overrides={"object.weight": [0, 0, -1, 0, 0, 0]})


# ---- the reference planner's task folders (HIDEX_REFERENCE_DATA) ---------------------------------

TASKS = [
    "pick_card", "bookshelf", "peg_out_hole", "reorient", "inhand",
    "ddhand_tasks/ddhand_occluded_grasp", "ddhand_tasks/ddhand_push_reorient", "ddhand_tasks/ddhand_flip_pinch",
    "ddhand_tasks/ddhand_peg_in_hole_side", "ddhand_tasks/ddhand_peg_in_hole_upward",
    "delta_array_tasks/passage", "delta_array_tasks/planar_reorient",
]  # fmt: skip


def test_every_reference_folder_is_covered(reference_data):
    found = sorted(str(p.parent.relative_to(reference_data)) for p in reference_data.rglob("setup.yaml"))
    assert found == sorted(TASKS)


@pytest.mark.parametrize("task", TASKS)
def test_reference_folder_loads(reference_data, task):
    s = load(reference_data / task)
    assert s.name == task.split("/")[-1]
    assert s.source == reference_data / task
    assert s.units == ("cm" if "/" in task else "unitless")
    assert len(s.content_hash) == 64
    np.testing.assert_allclose(np.linalg.norm(s.object.surface.normals, axis=1), 1.0)
    assert s.planner.seed >= 0


def test_reference_pick_card(reference_data):
    s = load(reference_data / "pick_card")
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


def test_reference_bookshelf_disabled_directions_keep_all_four_points(reference_data):
    s = load(reference_data / "bookshelf")
    assert len(s.object.surface) == 4
    assert [p.name for p in s.environment] == ["block_1", "block_2", "block_3", "block_4"]
    assert (s.friction.robot, s.friction.environment, s.robot.count) == (0.9, 0.1, 3)
    np.testing.assert_allclose(s.object.weight, [0, 0, -1, 0, 0, 0])
    np.testing.assert_allclose(s.planner.rrt.sampling.position_lower, [-1, -6, 0])


def test_reference_peg_out_hole_ninth_point_moves_onto_the_top_face(reference_data):
    s = load(reference_data / "peg_out_hole")
    assert len(s.object.surface) == 9
    # the file's (0, 0, 1) scales to (0, 0, 4), 2 above the top face: moved along its normal onto it
    np.testing.assert_allclose(s.object.surface.points[-1], [0, 0, 2])
    np.testing.assert_allclose(s.object.surface.normals[-1], [0, 0, -1])
    np.testing.assert_allclose(s.object.surface.points[:8], file_points_of(reference_data / "peg_out_hole",
                                                                          "unit_cube_surface_contacts.csv", [2, 2, 4])[:8])
    assert s.robot.radius == 0.36 and s.robot.placement == "centred"  # the reference's clearance radius
    assert s.planner.refine_enabled and s.planner.refine_distance == 2.0


def test_reference_peg_out_hole_plans_as_written(reference_data):
    """The folder as the reference means it (clearance radius 0.36 in a 0.3 gap) plans; it had no
    plan within 30 s while a centred sphere's relocations were routed r outside the surface."""
    result = plan_to_first_solution(load(reference_data / "peg_out_hole"), seed=1)
    assert result.solved, result.failure


def test_reference_reorient_subsamples_400_points_to_100_deterministically(reference_data):
    a, b = load(reference_data / "reorient"), load(reference_data / "reorient")
    assert len(a.object.surface) == 100
    np.testing.assert_array_equal(a.object.surface.points, b.object.surface.points)
    assert a.dynamics == "quasidynamic" and a.robot.count == 1 and a.planner.mcts.final_l2_first_iterations == 20


def test_reference_inhand(reference_data):
    s = load(reference_data / "inhand")
    assert s.object.shape.kind == "mesh" and s.object.shape.scale == 0.75
    assert len(s.object.surface) == 100
    assert isinstance(s.robot, FreeSpheres) and s.robot.count == 4 and len(s.robot.workspaces) == 4
    np.testing.assert_allclose(s.robot.workspaces[0], [-0.75, -0.25, -0.625, 0.625, -0.625, 0.625])
    assert s.planner.level_2_sampler == "inhand" and s.planner.level_1_reward == "InhandLevel1Reward"
    assert s.environment[0].pose[2] == -1000  # the file's own far-away block is kept


def test_reference_occluded_grasp_drops_the_face_touching_the_block(reference_data):
    s = load(reference_data / "ddhand_tasks/ddhand_occluded_grasp")
    assert len(s.object.surface) == 30
    assert not np.any(s.object.surface.normals[:, 0] < -0.9)  # the +x face (inward normal -x) is gone
    r = s.robot
    assert isinstance(r, DDHand) and r.scale == 100 and r.finger_type == "horizontal"
    np.testing.assert_allclose(r.hand_pose, [-1, 0, 8.3, 0, 0, 0, 1])
    np.testing.assert_allclose(r.calibration_location, [-1.7, 0, 0.5])
    np.testing.assert_allclose(r.default_locations, [[-1.7, 0, 1], [1.7, 0, 1]])
    assert r.relocation_distance == 0.8 and s.planner.rrt.search_with_manipulator_config
    np.testing.assert_allclose(s.object.inertia, np.diag([0.1, 0.1, 0.1, 0.0167, 0.0167, 0.0167]))


def test_reference_push_reorient_and_flip_pinch(reference_data):
    push = load(reference_data / "ddhand_tasks/ddhand_push_reorient")
    assert push.planner.seed == 1 and len(push.object.surface) == 40 and push.friction.robot == 0.7
    flip = load(reference_data / "ddhand_tasks/ddhand_flip_pinch")
    assert flip.dynamics == "quasidynamic" and not flip.planner.rrt.sampling.so3
    np.testing.assert_allclose(flip.planner.rrt.sampling.axis, [0, 1, 0])
    assert flip.planner.rrt.weight_translation == 0.5


@pytest.mark.parametrize("task, weight", [("ddhand_peg_in_hole_side", [0.1, 0, 0]), ("ddhand_peg_in_hole_upward", [0, 0, 0.1])])
def test_reference_peg_in_hole_initial_contacts_are_kept_and_appended(reference_data, task, weight):
    s = load(reference_data / "ddhand_tasks" / task)
    assert len(s.object.surface) == 42  # 40 grid points + the two initial contacts
    first, second = s.initial_contacts
    np.testing.assert_allclose([first.point, first.normal], [[-0.5, 0, 1.275], [1, 0, 0]])
    np.testing.assert_allclose([second.point, second.normal], [[0.5, 0, 1.275], [-1, 0, 0]])
    np.testing.assert_allclose(s.object.surface.points[-2:], [first.point, second.point])
    np.testing.assert_allclose(s.object.weight[:3], weight)
    assert len(s.environment) == 5


def test_reference_delta_array_tasks(reference_data):
    passage = load(reference_data / "delta_array_tasks/passage")
    r = passage.robot
    assert isinstance(r, DeltaArray) and r.finger_count == 6
    np.testing.assert_allclose(r.locations[4], [0, -5.914, 0])
    assert (r.finger_radius, r.workspace_radius, r.workspace_height, r.patch_contact) == (0.75, 2.4, 6, True)
    assert len(passage.object.surface) == 40 and passage.planner.grasp_measure_length == 9
    assert passage.planner.rrt.goal_bias == 1.0
    reorient = load(reference_data / "delta_array_tasks/planar_reorient")
    assert reorient.robot.finger_count == 5 and reorient.object.shape.size == (20, 2.5, 2.5)
    np.testing.assert_allclose(reorient.start[3:], [0, 0, np.sqrt(0.5), np.sqrt(0.5)])


def test_reference_setup_yaml_path_and_folder_load_the_same(reference_data):
    a = load(reference_data / "pick_card")
    b = load(str(reference_data / "pick_card" / "setup.yaml"))
    assert a.content_hash == b.content_hash and a.source == b.source


def test_reference_inhand_without_environment(reference_data, tmp_path):
    folder = tmp_path / "inhand"
    shutil.copytree(reference_data / "inhand", folder, ignore=shutil.ignore_patterns("*.stl", "*.csv"))
    text = (folder / "setup.yaml").read_text()
    start = text.index("environment: # maximum 20 blocks")
    text = text[:start] + text[text.index("transition_pruning", start) :]
    assets = reference_data / "inhand" / "assets"
    text = text.replace('"assets/', f'"{assets}/')
    (folder / "setup.yaml").write_text(text)
    assert load(folder).environment == ()


def test_reference_contact_file_none_samples_the_banana(reference_data, tmp_path):
    folder = tmp_path / "inhand"
    folder.mkdir()
    text = (reference_data / "inhand" / "setup.yaml").read_text()
    text = text.replace('contact_file: "assets/banana.csv"', 'contact_file: "none"')
    text = text.replace('"assets/', f'"{reference_data / "inhand" / "assets"}/')
    (folder / "setup.yaml").write_text(text)
    a, b = load(folder), load(folder)
    assert len(a.object.surface) == 100
    np.testing.assert_array_equal(a.object.surface.points, b.object.surface.points)


def test_reference_negate_contact_normal_flips_the_cylinder_normals_inward(reference_data, tmp_path):
    folder = tmp_path / "cylinder"
    folder.mkdir()
    text = (reference_data / "inhand" / "setup.yaml").read_text()
    text = text.replace("banana", "cylindar_l_2_r_1").replace("negate_contact_normal: false", "negate_contact_normal: true")
    text = text.replace("scale: 0.75", "scale: 0.5").replace('"assets/', f'"{reference_data / "inhand" / "assets"}/')
    (folder / "setup.yaml").write_text(text)
    surface = load(folder).object.surface
    assert np.einsum("ij,ij->i", surface.points, surface.normals).max() < 0  # every normal points inward


def test_reference_folder_overrides_use_our_field_names(reference_data):
    s = load(reference_data / "pick_card", overrides={"planner.seed": 3, "goal.tolerance": 0.5, "planner.mcts.max_time": 9})
    assert (s.planner.seed, s.goal.tolerance, s.planner.mcts.max_time) == (3, 0.5, 9.0)
    with pytest.raises(ScenarioError, match="overrides: object.weight: cannot be set on a reference task folder"):
        load(reference_data / "pick_card", overrides={"object.weight": [0, 0, -1, 0, 0, 0]})
