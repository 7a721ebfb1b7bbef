"""Loading by name or path, content hashes, overrides, extends, and deterministic point sets."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from hidex.errors import ScenarioError
from hidex.scenario import load
from hidex.scenario.options import option_names
from hidex.scenario.shipped import shipped_folder
from hidex.scenario.surface import disabled_mask, parse_points_csv, subsample_indices
from tests.conftest import FOLDERS, REPO


def test_load_by_name_path_and_relative_path(tmp_path, monkeypatch):
    by_name = load("pick_card")
    path = shipped_folder() / "pick_card.yaml"
    assert load(path).content_hash == load(str(path)).content_hash == by_name.content_hash
    monkeypatch.chdir(shipped_folder())
    assert load("pick_card.yaml").source.resolve() == path.resolve()


def test_a_local_file_wins_over_a_shipped_name(tmp_path, monkeypatch):
    doc = yaml.safe_load((shipped_folder() / "pick_card.yaml").read_text())
    doc["description"] = "my own"
    (tmp_path / "pick_card").write_text(yaml.safe_dump(doc))
    monkeypatch.chdir(tmp_path)
    assert load("pick_card").description == "my own"


def test_content_hash_covers_the_file_and_its_assets(tmp_path):
    folder = tmp_path / "copy"
    shutil.copytree(shipped_folder(), folder)
    original = load("occluded_grasp")
    copied = load(folder / "occluded_grasp.yaml")
    assert copied.content_hash == original.content_hash  # independent of where the files live
    with open(folder / "assets" / "box_xz_grid.csv", "a") as f:
        f.write("# an edit\n")
    assert load(folder / "occluded_grasp.yaml").content_hash != original.content_hash


def test_content_hash_covers_the_base_of_extends(tmp_path):
    folder = tmp_path / "copy"
    shutil.copytree(shipped_folder(), folder)
    before = load(folder / "peg_in_hole_upward.yaml").content_hash
    with open(folder / "peg_in_hole_side.yaml", "a") as f:
        f.write("# an edit\n")
    assert load(folder / "peg_in_hole_upward.yaml").content_hash != before


def test_overrides_set_fields_before_validation():
    s = load("pick_card", overrides={"planner.seed": 7, "planner.mcts.max_time": 10, "goal.tolerance": 0.2})
    assert (s.planner.seed, s.planner.mcts.max_time, s.goal.tolerance) == (7, 10.0, 0.2)
    assert s.content_hash == load("pick_card").content_hash  # the hash covers files only
    with pytest.raises(ScenarioError, match="overrides: planner.sed: unknown key; did you mean 'seed'"):
        load("pick_card", overrides={"planner.sed": 1})


def test_extends_replaces_sections_but_merges_the_planner():
    side, upward = load("peg_in_hole_side"), load("peg_in_hole_upward")
    np.testing.assert_allclose(upward.object.weight, [0, 0, 0.1, 0, 0, 0])
    assert upward.planner.seed == 0 and side.planner.seed == 1
    assert upward.planner.rrt.sampling.so3 and not side.planner.rrt.sampling.so3
    np.testing.assert_allclose(upward.planner.rrt.sampling.axis, side.planner.rrt.sampling.axis)  # kept
    assert upward.planner.rrt.weight_rotation == side.planner.rrt.weight_rotation == 0.1
    assert upward.initial_contacts is not None and len(upward.environment) == 5


def test_extends_a_shipped_name(tmp_path):
    (tmp_path / "mine.yaml").write_text("format: hidex/1\nextends: pick_card\nplanner: {seed: 4}\n")
    s = load(tmp_path / "mine.yaml")
    assert s.name == "mine" and s.planner.seed == 4 and s.planner.rrt.weight_rotation == 0.4


def test_sampled_points_are_deterministic_and_on_the_surface():
    a, b = load("block_flip"), load("block_flip")
    np.testing.assert_array_equal(a.object.surface.points, b.object.surface.points)
    assert np.allclose(np.abs(a.object.surface.points).max(axis=1), 0.5)  # on the unit cube's faces


def test_subsampling_is_seeded(tmp_path):
    doc = yaml.safe_load((shipped_folder() / "block_flip.yaml").read_text())
    points_file = str(FOLDERS / "cube" / "assets" / "cube_grid.csv")  # 150 points on the unit cube
    doc["object"]["surface_points"] = {"file": points_file, "coordinates": "unit_shape", "max_count": 50}
    (tmp_path / "a.yaml").write_text(yaml.safe_dump(doc))
    doc["object"]["surface_points"]["subset_seed"] = 1
    (tmp_path / "b.yaml").write_text(yaml.safe_dump(doc))
    a, a2, b = load(tmp_path / "a.yaml"), load(tmp_path / "a.yaml"), load(tmp_path / "b.yaml")
    assert len(a.object.surface) == 50
    np.testing.assert_array_equal(a.object.surface.points, a2.object.surface.points)
    assert not np.array_equal(a.object.surface.points, b.object.surface.points)


@given(count=st.integers(0, 300), max_count=st.integers(1, 300), seed=st.integers(0, 2**32 - 1))
def test_subsample_indices_are_an_ordered_subset(count, max_count, seed):
    index = subsample_indices(count, max_count, seed)
    assert len(index) == min(count, max_count)
    assert np.all(np.diff(index) > 0) and (len(index) == 0 or (index[0] >= 0 and index[-1] < count))
    np.testing.assert_array_equal(index, subsample_indices(count, max_count, seed))


def test_disabled_directions_use_the_reference_threshold():
    normals = np.array([[0, 0, 1.0], [0, np.sin(0.4), np.cos(0.4)], [0, np.sin(0.5), np.cos(0.5)]])
    assert disabled_mask(normals, np.array([[0, 0, 1.0]])).tolist() == [True, True, False]  # cos 0.45 = 0.9


def test_points_csv_skips_comments_and_blank_lines():
    table = parse_points_csv("# x,y,z,nx,ny,nz\n\n1, 2, 3, 0, 0, 1\n", skip_malformed=False)
    np.testing.assert_allclose(table, [[1, 2, 3, 0, 0, 1]])
    assert len(parse_points_csv("1,2,3\n1,2,3,0,0,1\n", skip_malformed=True)) == 1


def test_exponents_without_a_dot_are_numbers(tmp_path):
    text = (shipped_folder() / "pick_card.yaml").read_text().replace("tolerance: 0.35", "tolerance: 35e-2")
    (tmp_path / "card.yaml").write_text(text)
    assert load(tmp_path / "card.yaml").goal.tolerance == 0.35


DOC = REPO / "docs" / "scenario-format.md"


def test_every_planner_option_is_documented():
    sections = option_names()
    leaves = [
        ".".join(filter(None, (section, name)))
        for section, names in sections.items()
        for name in names
        if ".".join(filter(None, (section, name))) not in sections
    ]
    text = DOC.read_text()
    assert len(leaves) >= 27
    assert [leaf for leaf in leaves if f"`planner.{leaf}`" not in text] == []


def test_the_documented_examples_load(tmp_path):
    blocks = [b.split("```")[0] for b in DOC.read_text().split("```yaml\n")[1:]]
    examples = [b for b in blocks if b.startswith("format: hidex/1")]
    assert len(examples) == 2
    for i, text in enumerate(examples):
        (tmp_path / f"example_{i}.yaml").write_text(text)
        assert load(tmp_path / f"example_{i}.yaml").name in ("pick_card", "example_1")
