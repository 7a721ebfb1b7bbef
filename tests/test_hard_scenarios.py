"""The hard extrinsic-dexterity scenarios (ours, not the paper's): they validate, start where they
should, are catalogued, and (slow) plan with a verified plan.

How they were measured (seeds 0–9, CPU seconds to the first solution): docs/tasks.md, "Hard
scenarios"; the script is ``benchmarks/hard_scenarios.py``.
"""

from __future__ import annotations

import numpy as np
import pytest

from hidex.geometry.pose import PoseMetric
from hidex.scenario import list_scenarios, load
from hidex.scenario.checks import scenario_warnings
from hidex.scenario.model import FreeSpheres
from hidex.scenario.shipped import shipped_folder
from hidex.scenario.working_units import in_working_units
from hidex.scene import Scene
from tests.conftest import REPO

# name → (fingers, start contacts with the environment, a seed that solves it, the parts it must touch)
HARD = {
    "step_up": (1, 4, 0, {"table"}),
    "over_bump": (1, 4, 0, {"table"}),
    "pivot_against_block": (1, 8, 2, {"table", "block"}),
    "lay_down": (2, 0, 8, set()),
    "corner_regrasp": (2, 12, 0, {"table", "wall_x", "wall_y"}),
    "shelf_regrasp": (3, 8, 0, {"shelf", "back"}),
}  # fmt: skip


@pytest.fixture(scope="module")
def scenarios() -> dict:
    return {name: load(name) for name in HARD}


@pytest.mark.parametrize("name", sorted(HARD))
def test_hard_scenario_validates_without_warnings(scenarios: dict, name: str) -> None:
    """Shipped, one-line description, the robot it says, no warnings, a header comment."""
    s = scenarios[name]
    assert s.source == shipped_folder() / f"{name}.yaml"
    assert s.description and "\n" not in s.description
    assert isinstance(s.robot, FreeSpheres) and s.robot.finger_count == HARD[name][0]
    assert scenario_warnings(s) == []
    header = (shipped_folder() / f"{name}.yaml").read_text().splitlines()[0]
    assert header.startswith("# "), "a header comment says what the task asks and why it is hard"


@pytest.mark.parametrize("name", sorted(HARD))
def test_hard_scenario_starts_in_contact_where_it_should(scenarios: dict, name: str) -> None:
    """The start pose touches exactly the parts it should, with the expected number of contacts."""
    s = in_working_units(scenarios[name])
    scene = Scene.from_scenario(s)
    contacts = scene.contacts(np.asarray(s.start, dtype=float))
    assert len(contacts) == HARD[name][1]
    touched = {s.environment[int(k)].name for k in contacts.parts}
    assert touched == HARD[name][3]
    assert (contacts.distances <= 1e-3).all()


def test_hard_scenarios_are_listed_and_catalogued() -> None:
    """Listed by ``hidex-plan --list`` and in the catalogue and the hard-task table of docs/tasks.md."""
    infos = {i.name: i for i in list_scenarios()}
    tasks = (REPO / "docs" / "tasks.md").read_text()
    hard = tasks[tasks.index("## Hard scenarios (ours)"):]
    for name in HARD:
        assert infos[name].robot == "free_spheres" and infos[name].description
        assert f"| `{name}` |" in tasks and "ours: not in the paper" in tasks
        assert f"| `{name}` |" in hard and f"- **`{name}`**" in hard  # its table row and what it asks


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(HARD))
def test_hard_scenario_plans_and_the_plan_verifies(name: str) -> None:
    """One seed that solves it: the plan verifies and ends within the goal tolerance."""
    from hidex.search import plan_scenario
    from hidex.search.verify import verify_plan

    s = load(name, overrides={"planner.mcts.improve_rollouts": 0})  # the first solution only
    result = plan_scenario(s, seed=HARD[name][2], time_limit=120)
    assert result.solved, result.failure
    assert verify_plan(result.plan, s) == []
    rrt = s.planner.rrt
    metric = PoseMetric(s.planner.characteristic_length, rrt.weight_translation, rrt.weight_rotation)
    assert metric(result.plan.steps[-1].pose, s.goal.pose) <= s.goal.tolerance
