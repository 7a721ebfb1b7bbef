"""Fuzzing saved plans (issue 26): a plan the planner wrote, mutated as a document and as bytes, then
re-checked by ``hidex-plan --verify`` in-process (and, in the slow suite, run by ``hidex-run --plan``
on a DDHand plan). The contract: exit 0, 1 or 2, never a traceback; a mutation of a step's pose,
path or fingers is never accepted as valid; ``hidex-run`` refusing a plan writes no log."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzing import DATA, FAST, SLOW, Outcomes, check_contract, dump_json, mutated, mutated_bytes
from hidex.cli import plan as plan_cli
from hidex.cli import run as run_cli

PLAN = json.loads((DATA / "card_plan.json").read_text())
GEOMETRY = ("pose", "path", "fingers")  # what verify re-checks: a change there is never a valid plan


def _geometry(path: tuple) -> bool:
    return len(path) >= 3 and path[0] == "steps" and path[2] in GEOMETRY


@pytest.fixture(scope="module")
def outcomes():
    tally = Outcomes("plan JSON")
    yield tally
    tally.save()


@pytest.fixture
def files(tmp_path: Path) -> Path:
    shutil.copy(DATA / "card.yaml", tmp_path / "card.yaml")
    return tmp_path


def verify(outcomes, files: Path, text: str | bytes, what: str, allowed: set[int]) -> int:
    plan = files / "plan.json"
    (plan.write_bytes if isinstance(text, bytes) else plan.write_text)(text)
    return check_contract(outcomes, plan_cli.main, ["--verify", plan, files / "card.yaml"], allowed,
                          [plan.name], what)


def document_cases(budget, focus=None):
    @budget
    @given(case=mutated(PLAN, focus))
    def case(files, outcomes, case):
        doc, what = case
        changed = json.loads(dump_json(doc)) != PLAN if "nan" not in dump_json(doc).lower() else True
        geometry = focus is _geometry and changed
        verify(outcomes, files, dump_json(doc), what, {1, 2} if geometry else {0, 1, 2})

    return case


def bytes_cases(budget):
    @budget
    @given(case=mutated_bytes((DATA / "card_plan.json").read_bytes()))
    def case(files, outcomes, case):
        data, what = case
        verify(outcomes, files, data, what, {0, 1, 2})

    return case


test_fuzz_plan_document = document_cases(FAST)
test_fuzz_plan_geometry = document_cases(FAST, _geometry)
test_fuzz_plan_bytes = bytes_cases(FAST)
test_fuzz_plan_document_long = pytest.mark.slow(document_cases(SLOW))
test_fuzz_plan_geometry_long = pytest.mark.slow(document_cases(SLOW, _geometry))
test_fuzz_plan_bytes_long = pytest.mark.slow(bytes_cases(SLOW))


def test_the_unmutated_plan_is_valid(files, outcomes):
    assert verify(outcomes, files, (DATA / "card_plan.json").read_text(), "unmutated", {0, 1}) == 0


@pytest.fixture(scope="module")
def ddhand_plan_doc() -> dict:
    from test_hw_support import ddhand_plan

    return ddhand_plan()[2].to_json()


@pytest.mark.slow
@given(data=st.data())
@settings(SLOW, max_examples=25)
def test_fuzz_hidex_run_plan(tmp_path_factory, ddhand_plan_doc, outcomes, data):
    """hidex-run --plan with a mutated DDHand plan: it runs, stops on a fault, or refuses (no log)."""
    doc, what = data.draw(mutated(ddhand_plan_doc))
    folder = tmp_path_factory.mktemp("run")
    plan, log = folder / "plan.json", folder / "run.mcap"
    plan.write_text(dump_json(doc))
    code = check_contract(outcomes, run_cli.main, ["--robot", "ddhand", "--plan", plan, "--no-physics", "--json",
                                                   "--log", log], {0, 1, 2}, [plan.name, "plan"], what)
    if code == 2:
        assert not log.exists(), f"{what}: refused, yet a log was written"
