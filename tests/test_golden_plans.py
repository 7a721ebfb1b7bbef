"""The golden plans: every shipped scenario, seeds 0–2, replans to the same bytes (tests/data/golden.json).

Plans are bit-sensitive to the CPU and the numpy build, so the hashes are compared only on the
platform they were recorded on (the fingerprint in golden.json); elsewhere the tests skip with
the first difference. ``python tests/data/record_golden.py`` records them (``--missing``: only
scenarios not recorded yet). The default suite replans two cheap ones; ``-m slow`` replans all.
"""

from __future__ import annotations

import hashlib
import sys
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parent / "data"
sys.path.insert(0, str(DATA))
from record_golden import GOLDEN, SEEDS, fingerprint, plan_bytes, read_golden  # noqa: E402

RECORD = "python tests/data/record_golden.py"
GOLDEN_DOC = read_golden(GOLDEN)
RECORDED = [(name, int(seed)) for name, seeds in sorted(GOLDEN_DOC.get("plans", {}).items()) for seed in seeds]
FAST = [("bookshelf", 0), ("pick_card", 0)]  # under 3 s each to replan


def platform_difference() -> str | None:
    """The first way this platform differs from the recording's, or None when it is the same."""
    recorded, here = GOLDEN_DOC.get("fingerprint", {}), fingerprint()
    for key in here:
        if recorded.get(key) != here[key]:
            return f"golden plans were recorded with {key} {recorded.get(key)!r}, this is {here[key]!r}"
    return None


def check_golden(name: str, seed: int) -> None:
    """Replan ``name`` with ``seed`` and compare with its golden entry (skips off the recording's platform)."""
    from hidex.scenario import load
    from hidex.search import plan_scenario

    difference = platform_difference()
    if difference is not None:
        pytest.skip(difference)
    entry = GOLDEN_DOC.get("plans", {}).get(name, {}).get(str(seed))
    if entry is None:
        pytest.skip(f"{name} seed {seed} has no golden plan: run {RECORD} --missing")
    if entry["time_limit_hit"]:
        pytest.skip(f"{name} seed {seed} hit the wall-time cap when recorded: its plan depends on the machine's speed")
    scenario = load(name)
    assert scenario.content_hash == entry["scenario_hash"], (
        f"{name} changed since its golden plans were recorded: rerun {RECORD} {name}")
    result = plan_scenario(scenario, seed=seed)
    if entry["sha256"] is None:
        assert result.plan is None and result.failure == entry["failure"]
        return
    assert result.plan is not None, f"{name} seed {seed}: no plan ({result.failure}); the golden one has {entry['steps']} steps"
    assert hashlib.sha256(plan_bytes(result.plan)).hexdigest() == entry["sha256"], (
        f"{name} seed {seed}: the plan is not byte-identical to the golden one (tests/data/golden/{name}-{seed}.json "
        "when recorded here)")


@pytest.mark.parametrize("name, seed", FAST)
def test_cheap_golden_plans_replan_byte_identical(name: str, seed: int):
    check_golden(name, seed)


@pytest.mark.slow
@pytest.mark.parametrize("name, seed", RECORDED)
def test_golden_plans_replan_byte_identical(name: str, seed: int):
    check_golden(name, seed)


def test_every_shipped_scenario_has_golden_plans():
    from hidex.scenario import list_scenarios

    plans = GOLDEN_DOC.get("plans", {})
    missing = [f"{i.name} seed {s}" for i in list_scenarios() for s in SEEDS if str(s) not in plans.get(i.name, {})]
    assert not missing, f"no golden plans for {', '.join(missing)}: run {RECORD} --missing"
