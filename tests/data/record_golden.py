"""Record the golden plans: every shipped scenario with seeds 0, 1 and 2, their SHA-256 in golden.json.

    python tests/data/record_golden.py [--missing] [NAME ...]   # default: every shipped scenario

Each plan is ``plan_scenario(load(name), seed=seed)`` with the default budgets and wall-time cap,
which count work (rollouts), so machine load does not change it; its bytes are what
``hidex-plan NAME --seed SEED --out PLAN.json`` writes. The plans themselves go to golden/ (not
committed); golden.json keeps their hashes (or the failure, when a seed finds no plan) and the
platform fingerprint, since plans are bit-sensitive to the CPU and the numpy build: the tests
(tests/test_golden_plans.py) compare only on a matching fingerprint.

The file is rewritten after every plan, so a run can be stopped and resumed with ``--missing``
(only the scenarios and seeds not recorded yet: new scenarios from another branch). Recording on
another fingerprint starts the file afresh.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import platform
import sys
import time
from pathlib import Path

DATA = Path(__file__).resolve().parent
GOLDEN = DATA / "golden.json"
PLANS = DATA / "golden"
SEEDS = (0, 1, 2)


def cpu_model() -> str:
    """The CPU's model name from /proc/cpuinfo, or "" where there is none."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return ""
    for line in text.splitlines():
        key, _, value = line.partition(":")
        if key.strip() in ("model name", "Model", "cpu model"):
            return value.strip()
    return ""


def fingerprint() -> dict[str, str]:
    """What a plan's bits depend on beyond the code: the interpreter, numpy, scipy and the CPU."""
    import numpy
    import scipy

    return {"python": platform.python_version(), "numpy": numpy.__version__, "scipy": scipy.__version__,
            "machine": platform.machine(), "cpu": cpu_model()}


def plan_bytes(plan) -> bytes:
    """The plan file's bytes, exactly as ``Plan.write`` (``hidex-plan --out``) writes them."""
    return (json.dumps(plan.to_json(), indent=1, allow_nan=False) + "\n").encode()


def outcome(name: str, seed: int) -> tuple[dict, bytes | None]:
    """One golden entry for ``name`` planned with ``seed``, and the plan's bytes (None: no plan)."""
    from hidex.scenario import load
    from hidex.search import plan_scenario

    scenario = load(name)
    start = time.process_time()
    result = plan_scenario(scenario, seed=seed)
    entry = {"scenario_hash": scenario.content_hash, "cpu_s": round(time.process_time() - start, 2),
             "time_limit_hit": bool(result.statistics["time_limit_hit"])}
    if result.plan is None:
        return dict(entry, sha256=None, failure=result.failure), None
    data = plan_bytes(result.plan)
    return dict(entry, sha256=hashlib.sha256(data).hexdigest(), steps=len(result.plan.steps)), data


def read_golden(path: Path = GOLDEN) -> dict:
    return json.loads(path.read_text()) if path.is_file() else {}


def write_golden(doc: dict, path: Path = GOLDEN) -> None:
    path.write_text(json.dumps(doc, indent=1, sort_keys=True) + "\n")


def main(argv: list[str]) -> int:
    from hidex.scenario import list_scenarios

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="scenarios to record (default: every shipped one)")
    parser.add_argument("--missing", action="store_true", help="only the scenarios and seeds not in golden.json")
    args = parser.parse_args(argv)
    doc = read_golden()
    here = fingerprint()
    if doc.get("fingerprint") != here:
        doc = {"fingerprint": here, "seeds": list(SEEDS), "plans": {}}
    PLANS.mkdir(exist_ok=True)
    for name in args.names or [i.name for i in list_scenarios()]:
        for seed in SEEDS:
            recorded = doc["plans"].setdefault(name, {})
            if args.missing and str(seed) in recorded:
                continue
            entry, data = outcome(name, seed)
            if data is not None:
                (PLANS / f"{name}-{seed}.json").write_bytes(data)
            recorded[str(seed)] = entry
            write_golden(doc)
            told = f"{entry['steps']} steps" if data is not None else f"no plan: {entry['failure']}"
            print(f"{name} seed {seed}: {told} ({entry['cpu_s']:.1f} s CPU)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
