"""Refined states take a mode some motion has: where contact tracking carries an edge's mode onto
contacts that no rigid motion moves that way (one contact of a face separating while the other
three stay), the state takes the mode of the edge's own motion from there.

Before, the final check refused such plans ("its environment mode [0, 1, 0, 0] is not a feasible
mode of its contacts"), and these seeds had no plan when the search stopped at its first solution.
"""

from __future__ import annotations

import pytest

from hidex.scenario import load
from hidex.search import plan_scenario
from hidex.search.verify import verify_plan


@pytest.mark.parametrize("name, seed", [("step_up", 3), ("over_bump", 7)])
def test_a_first_solution_with_refined_states_verifies(name, seed):
    scenario = load(name, overrides={"planner.mcts.improve_rollouts": 0})
    result = plan_scenario(scenario, seed=seed)
    assert result.plan is not None, result.failure
    assert verify_plan(result.plan, scenario) == []
