"""The shipped scenarios: all validate, are physically plausible, and match the reference numbers.

The comparison with the reference planner's task folders runs when ``HIDEX_REFERENCE_DATA`` names them.
"""

from __future__ import annotations

import dataclasses
import fnmatch
import tomllib

import numpy as np
import pytest
import yaml

from hidex.contact.modes import mode_from_velocity
from hidex.geometry.pose import slerp, transform_points
from hidex.mechanics.forces import ForceProblem, quasistatic
from hidex.robots.contact_patches import expand_contacts
from hidex.scenario import list_scenarios, load
from hidex.scenario.model import DDHand, DeltaArray, FreeSpheres
from hidex.scenario.shipped import shipped_folder, shipped_names
from hidex.scene.types import Contacts
from tests.conftest import REPO, YCB_ASSETS

NAMES = shipped_names()
EXPECTED = {
    "pick_card", "bookshelf", "peg_out_hole", "block_flip", "inhand_3", "inhand_4", "inhand_5",
    "inhand_3_tuna_fish_can", "inhand_3_b_lego_duplo", "inhand_3_cylinder",
    "inhand_4_apple", "inhand_4_clamp", "inhand_4_mug", "inhand_4_power_drill",
    "inhand_5_banana", "inhand_5_airplanetoy_b", "inhand_5_hammer", "inhand_5_c_lego_duplo",
    "occluded_grasp", "cube_reorient", "flip_pinch", "peg_in_hole_side", "peg_in_hole_upward",
    "passage_6", "passage_2", "planar_reorient_5", "planar_reorient_6",
    # ours, not in the paper (tests/test_hard_scenarios.py)
    "step_up", "over_bump", "pivot_against_block", "lay_down", "corner_regrasp", "shelf_regrasp",
}  # fmt: skip


@pytest.fixture(scope="module")
def shipped() -> dict:
    return {name: load(name, assets=YCB_ASSETS) for name in NAMES}


def test_the_catalogue_is_complete():
    assert set(NAMES) == EXPECTED


@pytest.mark.parametrize("name", NAMES)
def test_shipped_scenario_validates(shipped, name):
    s = shipped[name]
    assert s.name == name
    assert s.description and "\n" not in s.description
    assert s.source == shipped_folder() / f"{name}.yaml" and len(s.content_hash) == 64
    assert s.units == ("cm" if isinstance(s.robot, DDHand | DeltaArray) else "unitless")


def test_list_matches_the_files():
    infos = list_scenarios()
    assert [i.name for i in infos] == NAMES
    robots = {i.name: i.robot for i in infos}
    assert robots["occluded_grasp"] == "ddhand" and robots["passage_2"] == "delta_array"
    assert robots["inhand_4_mug"] == "free_spheres"  # inherited through extends
    assert all(i.description for i in infos)


def test_shipped_files_are_package_data():
    """pip install . copies only what package-data lists: every shipped file must match a pattern."""
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert config["package-dir"]["hidex.scenarios"] == "scenarios"
    patterns = config["package-data"]["hidex.scenarios"]
    folder = REPO / "scenarios"
    files = [p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file() and p.suffix != ".py"]
    files = [f for f in files if "__pycache__" not in f]
    assert files and all(any(fnmatch.fnmatchcase(f, pat) for pat in patterns) for f in files), files
    assert (folder / "assets" / "ycb").is_dir()  # the YCB meshes ship as package data too


# ---- the same numbers as the reference ---------------------------------------------------------

PAIRS = {
    "pick_card": "pick_card",
    "bookshelf": "bookshelf",
    "peg_out_hole": "peg_out_hole",
    "block_flip": "reorient",
    "occluded_grasp": "ddhand_tasks/ddhand_occluded_grasp",
    "cube_reorient": "ddhand_tasks/ddhand_push_reorient",
    "flip_pinch": "ddhand_tasks/ddhand_flip_pinch",
    "peg_in_hole_side": "ddhand_tasks/ddhand_peg_in_hole_side",
    "peg_in_hole_upward": "ddhand_tasks/ddhand_peg_in_hole_upward",
    "passage_6": "delta_array_tasks/passage",
    "planar_reorient_5": "delta_array_tasks/planar_reorient",
}


def assert_same(a, b, where=""):
    """Recursive equality of model values (dataclasses, tuples, arrays, numbers)."""
    if dataclasses.is_dataclass(a):
        assert type(a) is type(b), where
        for f in dataclasses.fields(a):
            assert_same(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    elif isinstance(a, tuple | list):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{where}[{i}]")
    elif isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        np.testing.assert_allclose(a, b, atol=1e-9, err_msg=where)
    else:
        assert a == b, where


def reference_robot_in_our_convention(name, robot):
    """Reference sphere fingertips are centred clearance spheres; ours sit outside the surface.

    peg_out_hole's clearance of 0.36 along the normal is a sphere of radius 0.18 outside it.
    """
    if robot.kind != "free_spheres":
        return robot
    radius = robot.radius / 2 if name == "peg_out_hole" else robot.radius
    return dataclasses.replace(robot, placement="outside", radius=radius)


@pytest.mark.parametrize("name", sorted(PAIRS))
def test_shipped_scenario_has_the_reference_numbers(shipped, reference_data, name):
    ours, theirs = shipped[name], load(reference_data / PAIRS[name])
    # the robot's force bound, the friction margin, the edge clearance and Coulomb sliding have no counterpart
    # in the reference's setups
    ours = dataclasses.replace(ours, planner=dataclasses.replace(ours.planner, max_finger_force=0.0, friction_margin=1.0,
                                                                 edge_clearance=0.0, sliding_friction="quadrant"))
    for field in ("friction", "dynamics", "start", "goal", "planner", "initial_contacts"):
        assert_same(getattr(ours, field), getattr(theirs, field), field)
    assert_same(ours.robot, reference_robot_in_our_convention(name, theirs.robot), "robot")
    assert_same(ours.object.shape, theirs.object.shape, "shape")
    assert_same(ours.object.weight, theirs.object.weight, "weight")
    assert_same(ours.object.inertia, theirs.object.inertia, "inertia")
    assert_same([(p.shape, p.pose) for p in ours.environment], [(p.shape, p.pose) for p in theirs.environment])
    if name == "block_flip":  # sampled instead of the reference's 400-point file
        assert len(ours.object.surface) == len(theirs.object.surface) == 100
    else:  # peg_out_hole's ninth point too: the folder loader moves it onto the top face, as shipped
        assert_same(ours.object.surface, theirs.object.surface, "surface")


def test_inhand_variants_keep_the_reference_planner(shipped, reference_data):
    reference = load(reference_data / "inhand").planner
    for name in NAMES:
        if name.startswith("inhand_"):
            # The reference's 3-finger hand prunes transitions; ours does not (measured, inhand_3.yaml).
            assert_same(shipped[name].planner, dataclasses.replace(reference, transition_pruning=False), name)


# ---- physically plausible -----------------------------------------------------------------------


def in_box(points: np.ndarray, box: np.ndarray) -> np.ndarray:
    return np.all((points >= box[0::2]) & (points <= box[1::2]), axis=1)


@pytest.mark.parametrize("name", [n for n in NAMES if n.startswith("inhand_")])
def test_inhand_object_fits_every_finger_workspace(shipped, name):
    s = shipped[name]
    assert isinstance(s.robot, FreeSpheres)
    for pose in (s.start, s.goal.pose):
        world = transform_points(pose, s.object.surface.points)
        counts = [int(in_box(world, box).sum()) for box in s.robot.workspaces]
        assert min(counts) >= 3, (name, counts)


def path_poses(s, steps: int = 50):
    for t in np.linspace(0.0, 1.0, steps):
        yield np.concatenate(((1 - t) * s.start[:3] + t * s.goal.pose[:3], slerp(s.start[3:], s.goal.pose[3:], t)))


def reachable(s, pose) -> np.ndarray:
    """(robots, points) bool: surface point inside that delta robot's workspace cylinder."""
    r = s.robot
    world = transform_points(pose, s.object.surface.points)
    horizontal = np.linalg.norm(world[None, :, :2] - r.locations[:, None, :2], axis=2)
    height = world[None, :, 2] - r.locations[:, None, 2]
    return (horizontal <= r.workspace_radius) & (height >= 0) & (height <= r.workspace_height)


@pytest.mark.parametrize("name", ["passage_6", "passage_2", "planar_reorient_5", "planar_reorient_6"])
def test_delta_robots_reach_the_object_along_the_way(shipped, name):
    s = shipped[name]
    reach = np.array([reachable(s, pose).any(axis=1) for pose in path_poses(s)])  # (steps, robots)
    assert reach.any(axis=0).all(), "a robot that never reaches the object"
    assert (reach.sum(axis=1) >= 2).all(), "a stretch where fewer than two robots reach the object"


def test_passage_2_pinch_pushes_the_block_quasistatically(shipped):
    """Both robots pinch the side faces; with the block sliding along -y the forces balance."""
    s = shipped["passage_2"]
    table = Contacts(
        points=np.array([[x, y, -1.5] for x in (-4.5, 4.5) for y in (-4.5, 4.5)]),
        normals=np.tile([0.0, 0.0, 1.0], (4, 1)),
        distances=np.zeros(4),
        parts=np.zeros(4, dtype=int),
    )
    sliding = mode_from_velocity(table, np.array([0, -1.0, 0, 0, 0, 0]))
    reach = reachable(s, s.start)
    pinch = [int(np.flatnonzero(reach[i])[0]) for i in range(2)]  # first reachable point per robot
    points, normals, _ = expand_contacts(
        s.object.surface.points[pinch], s.object.surface.normals[pinch], np.arange(2), s.robot.finger_radius
    )
    problem = ForceProblem(table, sliding, points, normals, s.object.weight, s.friction.environment, s.friction.robot)
    assert quasistatic(problem)
    assert not quasistatic(dataclasses.replace(problem, robot_points=points[:3], robot_normals=normals[:3]))


def test_yaml_files_are_plain_text_mappings():
    for name in NAMES:
        doc = yaml.safe_load((shipped_folder() / f"{name}.yaml").read_text())
        assert doc["format"] == "hidex/1" and doc["name"] == name


def test_mesh_candidate_points_lie_on_their_mesh(shipped):
    """A fingertip touches the mesh: the cylinder's file points, 0.01–0.05 inside its faceted mesh,
    are moved onto it (the fingertip collided with the object at 86 % of them); the other YCB
    files already lie on theirs and load unchanged."""
    import trimesh

    for name, scenario in shipped.items():
        shape = scenario.object.shape
        if shape.kind != "mesh":
            continue
        _, distance, _ = trimesh.proximity.closest_point(shape.mesh, scenario.object.surface.points)
        assert distance.max() <= 1e-6 * shape.bounding_radius(), name


def test_mesh_points_off_the_surface_move_onto_it_with_their_normals(tmp_path):
    import trimesh

    from hidex.geometry.shapes import Mesh
    from hidex.scenario.model import SurfacePoints
    from hidex.scenario.surface import onto_mesh

    trimesh.creation.box((2.0, 2.0, 2.0)).export(tmp_path / "box.stl")
    box = Mesh(tmp_path / "box.stl")
    points = np.array([[0.98, 0.2, 0.1], [1.0, -0.3, 0.4], [0.1, 0.2, -0.95]])
    normals = np.array([[-1.0, 0, 0], [-1.0, 0, 0], [0, 0, 1.0]])
    moved = onto_mesh(SurfacePoints(points, normals), box)
    assert np.allclose(moved.points, [[1.0, 0.2, 0.1], [1.0, -0.3, 0.4], [0.1, 0.2, -1.0]])
    assert np.array_equal(moved.points[1], points[1])  # on the surface: untouched
    assert np.array_equal(moved.normals, normals)
