"""The Python API (hidex.api): the README's snippet runs as written, and the calls say what they refuse."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

import hidex
from hidex.errors import HidexError
from hidex.plan import Plan
from tests.conftest import REPO
from tests.recorded_plans import recorded_plan

README = (REPO / "README.md").read_text()


def readme_snippet() -> str:
    section = README[README.index("## Python API"):]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_the_readme_snippet_plans_verifies_and_executes(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    names: dict = {}
    exec(compile(readme_snippet(), "README.md", "exec"), names)
    assert names["problems"] == []
    run = names["run"]
    assert isinstance(run, hidex.Execution) and run.report.fault is None and run.outcome is not None
    assert run.done == run.outcome.reached_goal
    assert (tmp_path / "run.mcap").stat().st_size > 0
    assert capsys.readouterr().out.splitlines()[0].startswith("solved")


def test_import_hidex_stays_light():
    code = "import sys, hidex; print(sorted(m for m in sys.modules if m.startswith(('hidex.', 'numpy'))))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
    assert {"load", "solve", "verify", "execute", "Execution"} <= set(dir(hidex))
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        hidex.nothing  # noqa: B018


def test_a_recorded_plan_runs_on_the_protocol_peers(tmp_path):
    plan = Plan.read(recorded_plan("passage_6"))
    scenario = hidex.load("passage_6")
    assert hidex.verify(plan, scenario) == []
    run = hidex.execute(plan, scenario, physics=False, log=tmp_path / "run.mcap")
    assert run.done and run.outcome is None and run.simulation is None
    assert run.report.robot == "delta_array" and run.report.samples_played == len(run.prepared.trajectory.positions)


def test_execute_refuses_before_anything_moves():
    plan = Plan.read(recorded_plan("passage_6"))
    with pytest.raises(HidexError, match="drive no robot"):
        hidex.execute(plan, hidex.load("pick_card"))
    with pytest.raises(HidexError, match="needs its rig"):
        hidex.execute(plan, hidex.load("passage_6"), sim=False)
    with pytest.raises(HidexError, match="unknown kind"):
        hidex.execute(plan, hidex.load("passage_6"), fault="meteor")
