"""What the fuzz suites (tests/test_fuzz_*.py) share: hostile mutations of documents and bytes, and
the contract every command keeps on any input.

The contract (issue 26): a command run in-process on a mutated input returns an exit code (never
raises), prints no traceback, and when it refuses (exit 2) prints exactly one ``error:`` line
that names the file it could not use, quickly. ``Outcomes`` counts the cases by input kind and
outcome; with ``HIDEX_FUZZ_STATS=FILE`` the counts are added up in that JSON file, and with
``HIDEX_FUZZ_COUNT_ONLY=1`` nothing is asserted: every case is only counted (to measure a version).
"""

from __future__ import annotations

import contextlib
import copy
import io
import json
import math
import os
import time
import traceback
from collections import Counter
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import yaml
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

DATA = Path(__file__).parent / "data" / "fuzz"
COUNT_ONLY = os.environ.get("HIDEX_FUZZ_COUNT_ONLY") == "1"
SECONDS_PER_CASE = 10.0  # "in under a few seconds", with room for a loaded 2-core machine

# Small budgets in the default suite (the whole fuzz suite in about 30 s), larger under -m slow.
FAST = settings(max_examples=40, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                       HealthCheck.data_too_large])
SLOW = settings(FAST, max_examples=400, derandomize=False)


# ---- hostile values ----------------------------------------------------------------------------

HOSTILE = [
    None, True, False, 0, -1, 1, 7, 2 ** 31, 2 ** 63, -(2 ** 63), 10 ** 30, 1e308, -1e308, 1e-300, 0.5,
    math.nan, math.inf, -math.inf, "", "x", "none", "${assets}/nothing.stl", "../" * 20 + "etc/passwd",
    "a" * 5000, "\u00e9\u4e2d\U0001f600", "x" * 300 + ".yaml", "x" * 300 + ".stl", "a\x00b.csv", "/dev/zero",
    "/proc/self/mem", "/tmp", "card.yaml", "pick_card", [], [0], [[1]], [None], [0] * 7, [0, 0, 0, 0, 0, 0, 0],
    [1, 2, 3], [math.nan] * 3, [1e308] * 6, ["1"] * 3, {}, {"a": 1}, {"box": {"size": [1, 1, 1]}},
    [[0] * 6] * 6, list(range(50)),
]

hostile_values = st.one_of(
    st.sampled_from(HOSTILE),
    st.integers(min_value=-(2 ** 70), max_value=2 ** 70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=8),
    st.lists(st.integers(-3, 3), max_size=8),
)


def paths_of(doc: Any, prefix: tuple = ()) -> list[tuple]:
    """Every place in a document: tuples of keys and list indices (the root is ())."""
    out = [prefix]
    if isinstance(doc, dict):
        for key, value in doc.items():
            out += paths_of(value, (*prefix, key))
    elif isinstance(doc, list):
        for i, value in enumerate(doc):
            out += paths_of(value, (*prefix, i))
    return out


def _parent(doc: Any, path: tuple) -> Any:
    for key in path[:-1]:
        doc = doc[key]
    return doc


OPERATIONS = ("replace", "replace", "replace", "delete", "unknown_key", "wrap", "repeat", "nest", "swap_type")


@st.composite
def mutated(draw, doc: Any, focus: Callable[[tuple], bool] | None = None) -> tuple[Any, str]:
    """One to three hostile edits of a copy of ``doc`` and what they were (for the failure message)."""
    doc = copy.deepcopy(doc)
    done = []
    for _ in range(draw(st.integers(1, 3))):
        places = [p for p in paths_of(doc) if p and (focus is None or focus(p))]
        if not places:
            break
        path = draw(st.sampled_from(places))
        op = draw(st.sampled_from(OPERATIONS))
        parent = _parent(doc, path)
        key = path[-1]
        if op == "replace":
            parent[key] = copy.deepcopy(draw(hostile_values))  # later edits must not change HOSTILE
        elif op == "delete":
            del parent[key]
        elif op == "unknown_key" and isinstance(parent[key], dict):
            parent[key][draw(st.sampled_from(["extra", "Size", "shape", "count", "1", "pose "]))] = 1
        elif op == "wrap":
            parent[key] = [parent[key]]
        elif op == "repeat" and isinstance(parent[key], list):
            parent[key] = parent[key] * draw(st.sampled_from([0, 2, 3, 1000]))
        elif op == "nest":
            parent[key] = {"value": parent[key]}
        elif op == "swap_type":
            value = parent[key]
            other = copy.deepcopy(draw(st.sampled_from([1, [1], {"a": 1}])))
            parent[key] = str(value) if not isinstance(value, str) else other
        else:
            parent[key] = copy.deepcopy(draw(hostile_values))
        done.append(f"{op} {'.'.join(map(str, path))}")
    return doc, "; ".join(done)


@st.composite
def mutated_bytes(draw, data: bytes) -> tuple[bytes, str]:
    """A byte-level corruption: truncated, bytes flipped or inserted, garbage, empty, or repeated."""
    kind = draw(st.sampled_from(["truncate", "flip", "insert", "garbage", "empty", "repeat", "nul", "latin1"]))
    if kind == "truncate":
        cut = draw(st.integers(0, max(len(data) - 1, 0)))
        return data[:cut], f"truncated at byte {cut}"
    if kind == "flip":
        out = bytearray(data)
        for _ in range(draw(st.integers(1, 8))):
            i = draw(st.integers(0, len(out) - 1))
            out[i] = draw(st.integers(0, 255))
        return bytes(out), "bytes flipped"
    if kind == "insert":
        i = draw(st.integers(0, len(data)))
        junk = draw(st.binary(min_size=1, max_size=64))
        return data[:i] + junk + data[i:], f"{len(junk)} bytes inserted at {i}"
    if kind == "garbage":
        return draw(st.binary(max_size=2048)), "random bytes"
    if kind == "empty":
        return b"", "empty"
    if kind == "repeat":
        return data * draw(st.integers(2, 50)), "repeated"
    if kind == "nul":
        return data.replace(b"\n", b"\x00\n", 3), "NUL bytes"
    return data.decode("utf-8", "replace").encode("latin-1", "replace") + b"\xe9\xff", "latin-1"


def dump_yaml(doc: Any) -> str:
    try:
        return yaml.safe_dump(doc, sort_keys=False, allow_unicode=True)
    except yaml.YAMLError:
        return json.dumps(doc)  # JSON is YAML


def dump_json(doc: Any) -> str:
    return json.dumps(doc, allow_nan=True)


# ---- the contract --------------------------------------------------------------------------------


class Outcomes:
    """Counts per input kind: cases, exit codes, tracebacks; written out with HIDEX_FUZZ_STATS."""

    def __init__(self, kind: str):
        self.kind = kind
        self.counts: Counter = Counter()

    def add(self, outcome: str) -> None:
        self.counts[outcome] += 1
        self.counts["cases"] += 1

    def save(self) -> None:
        target = os.environ.get("HIDEX_FUZZ_STATS")
        if not target:
            return
        path = Path(target)
        stats = json.loads(path.read_text()) if path.exists() else {}
        mine = Counter(stats.get(self.kind, {}))
        mine.update(self.counts)
        stats[self.kind] = dict(mine)
        path.write_text(json.dumps(stats, indent=1, sort_keys=True) + "\n")


def run_command(main: Callable[[Sequence[str]], int], argv: Sequence[Any]) -> tuple[int | str, str, str, float]:
    """(exit code or 'exception: …', stdout, stderr, seconds) of a CLI run in-process."""
    out, err = io.StringIO(), io.StringIO()
    start = time.perf_counter()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code: int | str = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse
        code = exc.code if isinstance(exc.code, int) else 2
    except BaseException:  # noqa: BLE001 - the contract: nothing escapes
        code = "exception: " + traceback.format_exc()
    return code, out.getvalue(), err.getvalue(), time.perf_counter() - start


def check_contract(outcomes: Outcomes, main, argv, allowed: set[int], names: Sequence[str], what: str) -> int:
    """Run and assert the contract; returns the exit code. ``names``: file names an error may name."""
    code, out, err, seconds = run_command(main, argv)
    if isinstance(code, str) or "Traceback" in err:
        outcomes.add("traceback")
        if COUNT_ONLY:
            return -1
        raise AssertionError(f"{what}: a traceback\n{code if isinstance(code, str) else err}")
    if COUNT_ONLY:  # measuring (HIDEX_FUZZ_COUNT_ONLY=1): tally every case, assert nothing
        outcomes.add(f"exit {code}" + ("" if code in allowed else " (outside the contract)"))
        return code
    outcomes.add(f"exit {code}")
    assert code in allowed, f"{what}: exit {code} (allowed {sorted(allowed)})\nstderr: {err}\nstdout: {out[:500]}"
    assert seconds < SECONDS_PER_CASE, f"{what}: took {seconds:.1f} s"
    if code == 2:
        lines = [line for line in err.splitlines() if not line.startswith("warning: ")]
        assert len(lines) == 1 and lines[0].startswith("error: "), f"{what}: not one error line:\n{err}"
        assert any(name in lines[0] for name in names), f"{what}: the error names no input file: {lines[0]}"
    return code
