"""Every validation rule of the scenario format: exit code 2 and a one-line message naming file and field."""

from __future__ import annotations

import copy
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from hidex.cli.plan import main
from hidex.errors import ScenarioError
from hidex.scenario import load
from hidex.scenario.shipped import shipped_assets
from tests.conftest import FOLDERS, YCB_ASSETS

BASE = {
    "format": "hidex/1",
    "name": "card",
    "description": "a card on a table",
    "object": {
        "shape": {"box": {"size": [2, 2, 0.5]}},
        "surface_points": {"points": [[0.75, 0, 0.25, 0, 0, -1], [0.75, 0, -0.25, 0, 0, 1]]},
        "weight": [0, 0, -0.1, 0, 0, 0],
    },
    "environment": [{"name": "table", "box": {"size": [4, 4, 0.2]}, "pose": [0, 0, -0.0999, 0, 0, 0, 1]}],
    "robot": {"free_spheres": {"count": 2, "radius": 0.15}},
    "start": [0, 0, 0.25, 0, 0, 0, 1],
    "goal": {"pose": [2.5, 0, 1.5, 0, -0.7071, 0, 0.7071], "tolerance": 0.35},
    "planner": {"rrt": {"sampling": {"position_lower": [-1, -1, 0], "position_upper": [5, 1, 0.5]}}},
}


def edited(**changes) -> dict:
    """BASE with dotted keys set (value ``...`` deletes the key)."""
    doc = copy.deepcopy(BASE)
    for dotted, value in changes.items():
        *parents, last = dotted.split("__")
        node = doc
        for key in parents:
            node = node[int(key)] if isinstance(node, list) else node[key]
        if value is ...:
            del node[last]
        elif isinstance(node, list):
            node[int(last)] = value
        else:
            node[last] = value
    return doc


def write(folder: Path, doc: dict | str, name: str = "card.yaml") -> Path:
    path = folder / name
    path.write_text(doc if isinstance(doc, str) else yaml.safe_dump(doc, sort_keys=False))
    return path


def validate(path: Path, capsys, *extra: str) -> str:
    """Run ``hidex-plan PATH --validate`` in process; assert exit 2 and one stderr line; return it."""
    code = main([str(path), "--validate", *extra])
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err
    return lines[0]


CASES = [
    # (rule, document changes, field named, words in the message)
    ("wrong type", {"friction": {"robot": "high"}}, "friction.robot", "must be a number"),
    ("missing required field", {"goal__tolerance": ...}, "goal.tolerance", "required"),
    ("missing section", {"robot": ...}, "robot", "required"),
    ("non-positive size", {"object__shape__box__size": [2, 2, -1]}, "object.shape.box.size[2]", "must be > 0, got -1"),
    ("non-positive radius", {"robot__free_spheres__radius": 0}, "robot.free_spheres.radius", "must be > 0"),
    ("non-positive count", {"robot__free_spheres__count": 0}, "robot.free_spheres.count", "≥ 1"),
    ("negative friction", {"friction": {"environment": -0.1}}, "friction.environment", "≥ 0"),
    ("non-finite number", {"start": [0, 0, float("nan"), 0, 0, 0, 1]}, "start[2]", "finite"),
    ("infinite number", {"object__weight": [0, 0, float("-inf"), 0, 0, 0]}, "object.weight[2]", "finite"),
    ("zero quaternion", {"start": [0, 0, 0.25, 0, 0, 0, 0]}, "start", "zero length"),
    ("wrong-length vector", {"object__weight": [0, 0, -1]}, "object.weight", "must have 6 numbers, got 3"),
    ("wrong-length pose", {"goal__pose": [2.5, 0, 1.5]}, "goal.pose", "must have 7 numbers"),
    ("unknown choice", {"dynamics": "quasi-static"}, "dynamics", "did you mean 'quasistatic'"),
    ("unknown format", {"format": "hidex/9"}, "format", "unsupported format"),
    (
        "inverted sampling bounds",
        {"planner__rrt__sampling__position_lower": [6, -1, 0]},
        "planner.rrt.sampling.position_lower",
        "x lower bound 6 is above the upper bound 5",
    ),
    ("probability out of range", {"planner__rrt__goal_bias": 1.5}, "planner.rrt.goal_bias", "≤ 1"),
    ("negative seed", {"planner__seed": -1}, "planner.seed", "≥ 0"),
    (
        "inhand sampler without workspaces",
        {"planner__level_2_sampler": "inhand"},
        "planner.level_2_sampler",
        "no workspaces",
    ),
    (
        "workspace count mismatch",
        {"robot__free_spheres__workspaces": [[-1, 1, -1, 1, -1, 1]]},
        "robot.free_spheres.workspaces",
        "2 fingers but 1 workspace boxes",
    ),
    (
        "inverted workspace box",
        {"robot__free_spheres__workspaces": [[1, -1, -1, 1, -1, 1], None]},
        "robot.free_spheres.workspaces[0]",
        "xmin 1 is above xmax -1",
    ),
    (
        "initial contact count mismatch",
        {"initial_contacts": [None, None, None]},
        "initial_contacts",
        "2 fingers but 3 initial contacts",
    ),
    (
        "goal fingertip count mismatch",
        {"goal__fingertips": [[0, 0, 0]]},
        "goal.fingertips",
        "2 fingers but 1 goal fingertips",
    ),
    ("start in penetration", {"start": [0, 0, 0.1, 0, 0, 0, 1]}, "start", "0.15 deep inside environment part 'table'"),
    ("two shapes", {"object__shape": {"box": {"size": [1, 1, 1]}, "cylinder": {"radius": 1, "height": 1}}},
     "object.shape", "exactly one of"),  # fmt: skip
    ("duplicate part name", {"environment": [BASE["environment"][0], BASE["environment"][0]]},
     "environment[1].name", "used by another part"),  # fmt: skip
    ("zero normal", {"object__surface_points__points": [[0.75, 0, 0.25, 0, 0, 0]]},
     "object.surface_points.points", "row 1: the normal is zero"),  # fmt: skip
    ("every point disabled", {"object__surface_points__disabled_normals": [[0, 0, 1], [0, 0, -1]]},
     "object.surface_points", "no surface points are left"),  # fmt: skip
    ("inertia not positive definite", {"object__inertia": {"matrix": [0] * 36}}, "object.inertia.matrix",
     "positive definite"),  # fmt: skip
]


@pytest.mark.parametrize("rule, changes, field, words", CASES, ids=[c[0] for c in CASES])
def test_rule_is_reported_with_file_and_field(tmp_path, capsys, rule, changes, field, words):
    path = write(tmp_path, edited(**changes))
    line = validate(path, capsys)
    assert f"{path}: {field}: " in line
    assert words in line


def test_the_base_document_is_valid(tmp_path, capsys):
    assert main([str(write(tmp_path, BASE)), "--validate"]) == 0
    assert capsys.readouterr().out.startswith("ok: card:")


def test_malformed_yaml_names_the_line(tmp_path, capsys):
    path = write(tmp_path, "format: hidex/1\nobject: [1, 2\nrobot: {}\n")
    line = validate(path, capsys)
    assert f"{path}: line 3: invalid YAML" in line


def test_duplicate_keys_are_an_error(tmp_path, capsys):
    path = write(tmp_path, "format: hidex/1\nname: a\nname: b\n")
    assert "line 3: invalid YAML: duplicate key 'name'" in validate(path, capsys)


def test_unknown_key_suggests_the_closest(tmp_path, capsys):
    doc = edited()
    doc["object"]["weigth"] = doc["object"].pop("weight")
    line = validate(write(tmp_path, doc), capsys)
    assert "object.weigth: unknown key; did you mean 'weight'?" in line


def test_unknown_planner_option_suggests_the_closest(tmp_path, capsys):
    line = validate(write(tmp_path, edited(planner__rrt__goal_biased_prob=0.7)), capsys)
    assert "planner.rrt.goal_biased_prob: unknown key; did you mean 'goal_bias'?" in line


def test_missing_file_names_the_field_and_the_path(tmp_path, capsys):
    path = write(tmp_path, edited(object__surface_points={"file": "assets/nowhere.csv"}))
    line = validate(path, capsys)
    assert f"{path}: object.surface_points.file: file not found: {tmp_path / 'assets/nowhere.csv'}" in line


def test_bad_csv_row_names_the_row(tmp_path, capsys):
    (tmp_path / "points.csv").write_text("0.75,0,0.25,0,0,-1\n0.75,0,oops,0,0,1\n")
    line = validate(write(tmp_path, edited(object__surface_points={"file": "points.csv"})), capsys)
    assert "object.surface_points.file: points.csv: row 2: not a number" in line


def test_assets_placeholder_without_a_folder_means_the_shipped_meshes(tmp_path, monkeypatch):
    monkeypatch.delenv("HIDEX_ASSETS", raising=False)
    doc = edited(
        object__shape={"mesh": {"file": "${assets}/apple.stl"}},
        object__surface_points={"file": "${assets}/apple.csv", "coordinates": "unit_shape"},
        environment=[],
    )
    assert load(write(tmp_path, doc)).object.shape.path == shipped_assets() / "apple.stl"


def test_an_assets_folder_that_does_not_exist_is_named(tmp_path, capsys):
    doc = edited(object__shape={"mesh": {"file": "${assets}/apple.stl"}})
    line = validate(write(tmp_path, doc), capsys, "--assets", str(tmp_path / "nowhere"))
    assert "object.shape.mesh.file: the assets folder" in line and "nowhere does not exist" in line


@pytest.mark.parametrize("relative", [False, True], ids=["absolute", "relative"])
def test_assets_placeholder_resolves_from_argument_or_environment(tmp_path, monkeypatch, relative):
    doc = edited(
        object__shape={"mesh": {"file": "${assets}/apple.stl"}},
        object__surface_points={"file": "${assets}/apple.csv", "coordinates": "unit_shape"},
        environment=[],
    )
    path = write(tmp_path, doc)
    folder = YCB_ASSETS
    if relative:  # ``--assets ../data`` is read from where the user stands, not from the scenario's folder
        monkeypatch.chdir(YCB_ASSETS.parent)
        folder = Path(YCB_ASSETS.name)
    monkeypatch.delenv("HIDEX_ASSETS", raising=False)
    from_argument = load(path, assets=folder)
    monkeypatch.setenv("HIDEX_ASSETS", str(folder))
    from_environment = load(path)
    assert from_argument.object.shape.path == from_environment.object.shape.path == YCB_ASSETS / "apple.stl"
    assert from_argument.content_hash == from_environment.content_hash


def test_unknown_placeholder(tmp_path, capsys):
    line = validate(write(tmp_path, edited(object__surface_points={"file": "${data}/x.csv"})), capsys)
    assert "unknown placeholder ${data}" in line


def test_a_mesh_object_starting_inside_a_rotated_part(tmp_path, capsys):
    tilted = {"name": "ramp", "box": {"size": [4, 4, 0.2]}, "pose": [0, 0, -0.2, 0, 0.0872, 0, 0.9962]}  # 10° about y
    doc = edited(
        object__shape={"mesh": {"file": "${assets}/apple.stl"}},
        object__surface_points={"file": "${assets}/apple.csv", "coordinates": "unit_shape"},
        environment=[tilted],
        start=[0, 0, 0.3, 0, 0, 0, 1],
    )
    line = validate(write(tmp_path, doc), capsys, "--assets", str(YCB_ASSETS))
    assert "start: the object starts" in line and "deep inside environment part 'ramp'" in line


def test_non_unit_quaternions_are_normalised(tmp_path):
    s = load(write(tmp_path, edited(start=[0, 0, 0.25, 0, 0, 0, 2], goal__pose=[2.5, 0, 1.5, 0, -2, 0, 2])))
    np.testing.assert_allclose(s.start[3:], [0, 0, 0, 1])
    np.testing.assert_allclose(s.goal.pose[3:], [0, -0.70710678, 0, 0.70710678])


def test_reference_start_overlap_of_1e4_is_accepted(tmp_path):
    assert load(write(tmp_path, BASE)).start[2] == 0.25  # the table top is at 1e-4


def test_ddhand_scale_must_match_the_units(tmp_path, capsys):
    hand = {"ddhand": {"hand_pose": [0, 0, 8, 0, 0, 0, 1], "scale": 1000}}
    line = validate(write(tmp_path, edited(units="cm", robot=hand)), capsys)
    assert "robot.ddhand.scale: must be 100 (scenario units per metre) for units cm" in line


def test_circular_extends(tmp_path, capsys):
    write(tmp_path, {"format": "hidex/1", "extends": "b.yaml"}, "a.yaml")
    write(tmp_path, {"format": "hidex/1", "extends": "a.yaml"}, "b.yaml")
    line = validate(tmp_path / "a.yaml", capsys)
    assert "extends: extends itself" in line


def test_a_copied_shipped_file_whose_base_stayed_behind_is_told_the_shipped_name(tmp_path, capsys):
    path = write(tmp_path, {"format": "hidex/1", "extends": "passage_6.yaml", "name": "mine"}, "mine.yaml")
    line = validate(path, capsys)
    assert line.endswith(f"extends: file not found: {tmp_path / 'passage_6.yaml'}; "
                         "for the shipped scenario write 'extends: passage_6'")


def test_error_in_a_base_file_names_the_base(tmp_path, capsys):
    write(tmp_path, edited(friction={"robot": "high"}), "base.yaml")
    path = write(tmp_path, {"format": "hidex/1", "extends": "base.yaml", "name": "child"}, "child.yaml")
    line = validate(path, capsys)
    assert f"{tmp_path / 'base.yaml'}: friction.robot: must be a number" in line


def test_bad_override_names_the_override(tmp_path):
    with pytest.raises(ScenarioError) as err:
        load(write(tmp_path, BASE), overrides={"planner.seed": -3})
    assert str(err.value) == "overrides: planner.seed: must be ≥ 0, got -3"


def test_unknown_shipped_name_suggests_the_closest(capsys):
    code = main(["pick_crd", "--validate"])
    assert code == 2
    assert "error: pick_crd: no such file, folder or shipped scenario; did you mean 'pick_card'?" in capsys.readouterr().err


# ---- reference-format task folders report errors the same way ------------------------------------


def reference_copy(tmp_path: Path, task: str, edit) -> Path:
    """A copy of our reference-format folder ``tests/data/folders/<task>`` whose setup.yaml is ``edit(text)``."""
    folder = tmp_path / task
    shutil.copytree(FOLDERS / task, folder)
    text = (folder / "setup.yaml").read_text()
    changed = edit(text)
    assert changed != text, "the edit did not apply"
    (folder / "setup.yaml").write_text(changed)
    return folder


def test_reference_unknown_key_suggests_the_closest(tmp_path, capsys):
    folder = reference_copy(tmp_path, "card", lambda t: t.replace("transition_pruning:", "transition_prunning:"))
    line = validate(folder, capsys)
    assert f"{folder / 'setup.yaml'}: transition_prunning: unknown key; did you mean 'transition_pruning'?" in line


def test_reference_bad_value_names_the_reference_key(tmp_path, capsys):
    folder = reference_copy(tmp_path, "card", lambda t: t.replace("shape: [2,1,0.4]", "shape: [2,1,-0.4]"))
    assert f"{folder / 'setup.yaml'}: box_object.shape[2]: must be > 0, got -0.4" in validate(folder, capsys)


def test_reference_inverted_bounds_name_the_reference_key(tmp_path, capsys):
    folder = reference_copy(
        tmp_path, "card", lambda t: t.replace("position_lower_bound: [-1,-1,0]", "position_lower_bound: [6,-1,0]")
    )
    assert "rrt_options.sample.position_lower_bound: x lower bound 6" in validate(folder, capsys)


def test_reference_penetration_names_the_start_key(tmp_path, capsys):
    folder = reference_copy(
        tmp_path, "card", lambda t: t.replace("object_start_pose: [0,0,0.2", "object_start_pose: [0,0,0.05")
    )
    assert "object_start_pose: the object starts 0.15 deep" in validate(folder, capsys)


def test_reference_inhand_without_workspaces(tmp_path, capsys):
    def drop_limits(text: str) -> str:
        start = text.index("  workspace_limits:")
        return text[:start] + text[text.index("environment:", start) :]

    folder = reference_copy(tmp_path, "prism", drop_limits)
    assert "action_probability_L2: 'inhand' samples contacts inside each finger's workspace" in validate(folder, capsys)


def test_folder_without_setup_yaml(tmp_path, capsys):
    assert f"error: {tmp_path}: not a task folder: no setup.yaml" in validate(tmp_path, capsys)


def test_reference_delta_locations_with_a_gap(tmp_path, capsys):
    folder = reference_copy(tmp_path, "delta_push", lambda t: t.replace("    robot_5:", "    robot_7:"))
    line = validate(folder, capsys)
    assert "delta_array.locations.robot_7: one too many: robot_5 is missing before it" in line


def test_reference_workspace_box_beyond_the_finger_count(tmp_path, capsys):
    folder = reference_copy(tmp_path, "prism", lambda t: t.replace("number_of_contacts: 4", "number_of_contacts: 3", 1))
    line = validate(folder, capsys)
    assert "free_sphere_robot.workspace_limits.box_4: one too many: the robot has 3 fingers" in line


def test_unreadable_mesh(tmp_path, capsys):
    (tmp_path / "broken.stl").write_text("solid nothing here\n")
    doc = edited(object__shape={"mesh": {"file": "broken.stl"}}, object__surface_points={"sample": {"count": 10}})
    line = validate(write(tmp_path, doc), capsys)
    assert "object.shape.mesh.file: " in line and "broken.stl" in line
