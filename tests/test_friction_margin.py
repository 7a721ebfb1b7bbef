"""planner.friction_margin: the planner's checks let sticking contacts use only a fraction of μ."""

import numpy as np
import pytest

from hidex.errors import ScenarioError
from hidex.robots import make_robot
from hidex.mechanics.constraints import environment_generators
from hidex.mechanics.forces import balances
from hidex.scenario import load
from hidex.scene.scene import Scene
from hidex.scene.types import Contacts
from hidex.search.task import Task

MU = 0.5
# four contacts of a unit box's bottom on a table (object frame: normals up into the object)
FLOOR = Contacts(np.array([[x, y, -0.5] for x in (-0.5, 0.5) for y in (-0.5, 0.5)]),
                 np.tile([0.0, 0.0, 1.0], (4, 1)), np.zeros(4), np.zeros(4, dtype=int))


def push(ratio: float) -> np.ndarray:
    """The external wrench of 1 N of weight plus a horizontal push of ratio·μ N through the centre."""
    return np.array([ratio * MU, 0.0, -1.0, 0.0, 0.0, 0.0])


@pytest.mark.parametrize("ratio", [0.5, 0.85, 0.95])
def test_sticking_cone_shrinks_to_the_margin(ratio):
    sticking = (0,) * 12
    full = environment_generators(FLOOR, sticking, MU).wrenches
    kept = environment_generators(FLOOR, sticking, MU, sticking_mu=0.8 * MU).wrenches
    assert balances(full, push(ratio))
    assert balances(kept, push(ratio)) == (ratio <= 0.8)


def test_sliding_contacts_keep_the_full_coefficient():
    sliding = (0,) * 4 + (1, 0) * 4  # every contact slides along +x
    full = environment_generators(FLOOR, sliding, MU)
    kept = environment_generators(FLOOR, sliding, MU, sticking_mu=0.5 * MU)
    np.testing.assert_array_equal(full.wrenches, kept.wrenches)


def task_with(margin: float) -> Task:
    scenario = load("planar_reorient_6", overrides={"planner.friction_margin": margin})
    return Task(scenario, Scene.from_scenario(scenario), make_robot(scenario), np.random.default_rng(0))


def test_task_checks_use_the_margin():
    base, task = task_with(1.0), task_with(0.8)
    assert task.check_mu_robot == pytest.approx(0.8 * base.mu_robot)
    assert task.check_mu_env_sticking == pytest.approx(0.8 * base.mu_env)
    pose = task.scenario.start
    g_base, g_task = base._finger_generators(0, 0, pose), task._finger_generators(0, 0, pose)
    n = task.surface_normals[0]
    ratio = [np.linalg.norm(f - (f @ n) * n) / (f @ n) for f in (g_base.forces[0], g_task.forces[0])]
    assert ratio[1] == pytest.approx(0.8 * ratio[0])


@pytest.mark.parametrize("value", [0, 1.5, -0.2])
def test_margin_outside_zero_one_is_refused(value):
    with pytest.raises(ScenarioError, match="planner.friction_margin"):
        load("planar_reorient_6", overrides={"planner.friction_margin": value})
