"""The README is a contract: its example scenario loads and plans, its commands exist."""

from __future__ import annotations

import re
import tomllib

from hidex.scenario import load
from hidex.search import plan_scenario
from hidex.search.verify import verify_plan
from tests.conftest import REPO

README = (REPO / "README.md").read_text()


def test_the_readme_example_scenario_validates_and_plans(tmp_path):
    example = re.search(r"```yaml\n(format: hidex/1\n.*?)```", README, re.S).group(1)
    path = tmp_path / "tip_against_wall.yaml"
    path.write_text(example)
    scenario = load(path)
    result = plan_scenario(scenario, seed=1)
    assert result.solved, result.failure
    assert verify_plan(result.plan, scenario) == []


def test_the_readme_commands_are_registered():
    scripts = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["scripts"]
    for command in ("hidex-run", "hidex-plan", "hidex-inspect"):
        assert command in scripts and command in README
    assert "pip install -e \".[test]\"" in README and "python -m pytest" in README
    assert "hidex-run --robot ddhand occluded_grasp" in README
