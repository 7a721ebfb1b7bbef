"""Fuzzing the scenario inputs (issue 26): our YAML format, a reference task folder's setup.yaml,
the points CSV and the mesh file they name — each mutated, then read by ``hidex-plan --validate``
(and ``hidex-inspect``), in-process. The contract (tests/fuzzing.py): exit 0 or 2, never a
traceback, one ``error:`` line naming the file on exit 2, a few seconds at most."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from fuzzing import DATA, FAST, SLOW, Outcomes, check_contract, dump_yaml, mutated, mutated_bytes
from hidex.cli import inspect as inspect_cli
from hidex.cli import plan as plan_cli

CARD = yaml.safe_load((DATA / "card.yaml").read_text())
MESH = yaml.safe_load((DATA / "mesh_task" / "cube.yaml").read_text())
TASK = yaml.safe_load((DATA / "card_task" / "setup.yaml").read_text())


@pytest.fixture(scope="module")
def outcomes():
    tally: dict[str, Outcomes] = {}
    yield lambda kind: tally.setdefault(kind, Outcomes(kind))
    for o in tally.values():
        o.save()


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    """A copy of the fuzz data (scenario, mesh, points, task folder) to mutate."""
    target = tmp_path / "fuzz"
    shutil.copytree(DATA, target)
    return target


def validate(outcomes, kind: str, path: Path, what: str, inspect: bool = False) -> int:
    names = [path.name, path.parent.name]
    code = check_contract(outcomes(kind), plan_cli.main, [path, "--validate"], {0, 2}, names, what)
    if inspect:  # hidex-inspect reads the same scenario, then asks the scene for contacts
        check_contract(outcomes(kind), inspect_cli.main, [path, "--json"], {code}, names, what)
    return code


def scenario_cases(budget):
    @budget
    @given(case=mutated(CARD), inspect=st.booleans())
    def case(folder, outcomes, case, inspect):
        doc, what = case
        path = folder / "card.yaml"
        path.write_text(dump_yaml(doc))
        validate(outcomes, "scenario YAML", path, what, inspect)

    return case


def mesh_scenario_cases(budget):
    @budget
    @given(case=mutated(MESH))
    def case(folder, outcomes, case):
        doc, what = case
        path = folder / "mesh_task" / "cube.yaml"
        path.write_text(dump_yaml(doc))
        validate(outcomes, "scenario YAML", path, what)

    return case


def scenario_bytes_cases(budget):
    @budget
    @given(case=mutated_bytes((DATA / "card.yaml").read_bytes()))
    def case(folder, outcomes, case):
        data, what = case
        path = folder / "card.yaml"
        path.write_bytes(data)
        validate(outcomes, "scenario YAML", path, what)

    return case


def task_folder_cases(budget):
    @budget
    @given(case=st.one_of(mutated(TASK).map(lambda c: (dump_yaml(c[0]).encode(), c[1])),
                          mutated_bytes((DATA / "card_task" / "setup.yaml").read_bytes())))
    def case(folder, outcomes, case):
        data, what = case
        (folder / "card_task" / "setup.yaml").write_bytes(data)
        validate(outcomes, "reference task folder", folder / "card_task", what)

    return case


def points_cases(budget):
    rows = (DATA / "mesh_task" / "cube_points.csv").read_text().splitlines()
    cells = st.sampled_from(["nan", "inf", "-inf", "1e400", "", "x", "0", "1e308", "0x10", "1,2", '"', "#"])

    @st.composite
    def edited(draw):
        out = list(rows)
        for _ in range(draw(st.integers(1, 4))):
            i = draw(st.integers(0, len(out) - 1))
            row = out[i].split(",")
            row[draw(st.integers(0, len(row) - 1))] = draw(cells)
            out[i] = ",".join(row)
        return ("\n".join(out) + "\n").encode(), "cells edited"

    @budget
    @given(case=st.one_of(edited(), mutated_bytes((DATA / "mesh_task" / "cube_points.csv").read_bytes())),
           task=st.booleans())
    def case(folder, outcomes, case, task):
        data, what = case
        if task:  # the reference loader skips malformed rows, ours refuses them
            (folder / "card_task" / "assets" / "cube_points.csv").write_bytes(data)
            validate(outcomes, "points CSV", folder / "card_task", what)
        else:
            (folder / "mesh_task" / "cube_points.csv").write_bytes(data)
            validate(outcomes, "points CSV", folder / "mesh_task" / "cube.yaml", what)

    return case


def mesh_cases(budget):
    import struct

    stl = (DATA / "mesh_task" / "cube.stl").read_bytes()
    # a binary STL whose header claims far more triangles than it holds, and an ASCII one that ends early
    claims = stl[:80] + struct.pack("<I", 2 ** 32 - 1) + stl[84:]
    ascii_stl = b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"

    @budget
    @given(case=st.one_of(mutated_bytes(stl), st.just((claims, "triangle count 2^32-1")),
                          mutated_bytes(ascii_stl + b"endfacet\nendsolid x\n"), st.just((ascii_stl, "ascii, cut"))))
    def case(folder, outcomes, case):
        data, what = case
        (folder / "mesh_task" / "cube.stl").write_bytes(data)
        validate(outcomes, "mesh STL", folder / "mesh_task" / "cube.yaml", what)

    return case


test_fuzz_scenario_yaml = scenario_cases(FAST)
test_fuzz_mesh_scenario_yaml = mesh_scenario_cases(FAST)
test_fuzz_scenario_bytes = scenario_bytes_cases(FAST)
test_fuzz_task_folder = task_folder_cases(FAST)
test_fuzz_points_csv = points_cases(FAST)
test_fuzz_mesh_file = mesh_cases(FAST)

test_fuzz_scenario_yaml_long = pytest.mark.slow(scenario_cases(SLOW))
test_fuzz_mesh_scenario_yaml_long = pytest.mark.slow(mesh_scenario_cases(SLOW))
test_fuzz_scenario_bytes_long = pytest.mark.slow(scenario_bytes_cases(SLOW))
test_fuzz_task_folder_long = pytest.mark.slow(task_folder_cases(SLOW))
test_fuzz_points_csv_long = pytest.mark.slow(points_cases(SLOW))
test_fuzz_mesh_file_long = pytest.mark.slow(mesh_cases(SLOW))


def test_the_unmutated_fuzz_inputs_are_valid(outcomes):
    """The mutations start from inputs that load: a refusal is the mutation's doing."""
    for path in (DATA / "card.yaml", DATA / "mesh_task" / "cube.yaml", DATA / "card_task"):
        assert validate(outcomes, "baseline", path, "unmutated") == 0
