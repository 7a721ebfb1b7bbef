"""Real planner plans for the tests (tests/data/plans/, written by tests/data/record_plans.py), and
the fixture for drills that stream hand-made plans.

``recorded_plan(name)`` is the path of a plan of shipped scenario ``name`` made for its current
content: the recorded file, or — when the scenario changed since it was recorded — the same seed
planned again for this session (a warning says to re-record), or a skip when that finds no plan.
"""

from __future__ import annotations

import contextlib
import functools
import sys
import tempfile
import warnings
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parent / "data"
sys.path.insert(0, str(DATA))
from record_plans import FOLDER, PLANS, record  # noqa: E402


@functools.lru_cache(maxsize=None)
def recorded_plan(name: str) -> Path:
    from hidex.plan import Plan
    from hidex.scenario import load

    seed = PLANS[name]
    path = FOLDER / f"{name}-{seed}.json"
    current = load(name).content_hash
    if Plan.read(path).scenario_hash == current:
        return path
    fresh = Path(tempfile.mkdtemp(prefix="hidex-plans-"))
    if record(name, seed, fresh) is None:
        pytest.skip(f"{path.name} was recorded for an older {name} (its content hash is now {current[:12]}…) and "
                    f"re-planning seed {seed} found no plan: run python tests/data/record_plans.py {name}")
    warnings.warn(f"{path.name} was recorded for an older {name}: re-planned for this session; "
                  f"run python tests/data/record_plans.py {name}", stacklevel=2)
    return fresh / path.name


@contextlib.contextmanager
def plan_check_skipped():
    """For drills that stream hand-made plans (a 1 cm push, fingers on no planner's surface points,
    no forces), which the pre-flight plan check refuses: the stages after it are what such a test is
    about. The plan check itself: test_verify_tampered.py."""
    from hidex.hardware import preflight

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(preflight, "check_plan", lambda plan, scenario, source="plan": None)
        yield


@pytest.fixture
def unverified():
    """``plan_check_skipped`` for one test."""
    with plan_check_skipped():
        yield
