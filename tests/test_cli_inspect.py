"""``hidex-inspect`` as a user runs it: contacts and modes at the start or a given pose."""

from __future__ import annotations

import json
import subprocess
import sys


def inspect(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "hidex.cli.inspect", *args], capture_output=True, text=True,
                          timeout=60)


def test_pick_card_start_has_four_table_corners_and_ten_modes():
    run = inspect("pick_card", "--json")
    assert run.returncode == 0, run.stderr
    report = json.loads(run.stdout)
    assert len(report["contacts"]) == 4
    for c in report["contacts"]:
        assert abs(c["point"][2]) < 1e-3 and c["normal"] == [0.0, 0.0, 1.0] and c["distance"] <= 0.0
    assert len(report["cs_modes"]) == 10 and report["cs_modes"][0] == [0, 0, 0, 0]
    assert "full_modes" not in report


def test_sliding_lists_full_modes_and_a_lifted_pose_has_none():
    report = json.loads(inspect("pick_card", "--json", "--sliding").stdout)
    assert all(len(m) == 12 for m in report["full_modes"]) and [0] * 12 in report["full_modes"]
    lifted = json.loads(inspect("pick_card", "--json", "--pose", "0", "0", "2", "0", "0", "0", "1").stdout)
    assert lifted["contacts"] == [] and lifted["cs_modes"] == [[]]


def test_a_bad_pose_is_named():
    run = inspect("pick_card", "--pose", "0", "0", "0.25", "0", "0", "0", "0")
    assert run.returncode == 2 and run.stderr.startswith("error: --pose") and "Traceback" not in run.stderr
