"""Fuzzing saved plans (issue 26): a plan the planner wrote, mutated as a document and as bytes, then
re-checked by ``hidex-plan --verify`` in-process (and, in the slow suite, run by ``hidex-run --plan``
on a DDHand plan). The contract: exit 0, 1 or 2, never a traceback; a mutation of a step's pose,
path or fingers is never accepted as valid; ``hidex-run`` refusing a plan writes no log."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzing import DATA, FAST, SLOW, Outcomes, check_contract, dump_json, mutated, mutated_bytes
from hidex.cli import plan as plan_cli
from hidex.cli import run as run_cli
from hidex.plan import Plan, PlanFormatError

# a real plan of tests/data/fuzz/card.yaml; after a planner change that alters its controls, record it
# again: hidex-plan tests/data/fuzz/card.yaml --seed 1 --out tests/data/fuzz/card_plan.json
PLAN = json.loads((DATA / "card_plan.json").read_text())
GEOMETRY = ("pose", "path", "fingers")  # what verify re-checks: a change there is never a valid plan


def _geometry(path: tuple) -> bool:
    return len(path) >= 3 and path[0] == "steps" and path[2] in GEOMETRY


def _moved(doc: dict) -> bool:
    """Does the mutated plan place the object or a finger anywhere else at a step? (A path quaternion
    is read normalised, so [0, 0, 0, 7] is the identity; an unreadable plan counts as moved.)"""
    try:
        plan = Plan.from_json(json.loads(dump_json(doc)))
    except (PlanFormatError, ValueError):
        return True
    original = Plan.from_json(PLAN)
    if len(plan.steps) != len(original.steps):
        return True
    for a, b in zip(plan.steps, original.steps):
        # The path's ends must meet the poses; its interior may move within the verifier's
        # continuity bound (0.5 of the pose metric) and stay valid, so only its ends count here.
        path_a, path_b = (p[[0, -1]].copy() for p in (a.path, b.path))
        for path in (path_a, path_b):
            path[:, 3:] /= np.linalg.norm(path[:, 3:], axis=1, keepdims=True)
        if path_a.shape != path_b.shape or not np.allclose(path_a, path_b, rtol=0, atol=1e-12):
            return True
        if not np.allclose(a.pose, b.pose, rtol=0, atol=1e-12) or len(a.fingers) != len(b.fingers):
            return True
        for f, g in zip(a.fingers, b.fingers):
            if (f is None) != (g is None) or (f is not None and not (
                    np.allclose(f.point, g.point, rtol=0, atol=1e-12) and np.allclose(f.normal, g.normal, rtol=0,
                                                                                       atol=1e-12))):
                return True
    return False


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
        geometry = focus is _geometry and _moved(doc)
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
