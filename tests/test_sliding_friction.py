"""planner.sliding_friction: a sliding contact's friction in the quadrant of its signs, or opposite its velocity."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hidex.errors import ScenarioError
from hidex.mechanics.constraints import environment_generators
from hidex.mechanics.forces import ForceProblem, balances, quasistatic
from hidex.contact.modes import mode_from_velocity
from hidex.scenario import load
from hidex.scene.types import Contacts

MU = 0.4
ONE = Contacts(np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]), np.zeros(1), np.zeros(1, dtype=int))
# Sliding mostly along +x, a little along +y: the signs are (+, +), so the quadrant holds friction
# anywhere in -x..-y, while Coulomb's friction points along -(1, 0.02).
TWIST = np.array([1.0, 0.02, 0.0, 0.0, 0.0, 0.0])


def sideways_push() -> np.ndarray:
    """1 N of weight plus a push of μ N along +y: only friction along -y can hold it."""
    return np.array([0.0, MU, -1.0, 0.0, 0.0, 0.0])


def test_quadrant_lets_friction_push_across_the_sliding_direction():
    mode = mode_from_velocity(ONE, TWIST)
    assert mode == (0, 1, 1)
    assert balances(environment_generators(ONE, mode, MU).wrenches, sideways_push())
    assert not balances(environment_generators(ONE, mode, MU, twist=TWIST).wrenches, sideways_push())


def test_coulomb_friction_along_the_sliding_direction_still_balances():
    d = TWIST[:2] / np.linalg.norm(TWIST[:2])
    push_along = np.array([MU * d[0], MU * d[1], -1.0, 0.0, 0.0, 0.0])  # what friction opposite v holds
    mode = mode_from_velocity(ONE, TWIST)
    assert balances(environment_generators(ONE, mode, MU, twist=TWIST).wrenches, push_along)


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-1, 1), min_size=6, max_size=6), st.lists(st.floats(-1, 1), min_size=3, max_size=3))
def test_coulomb_friction_opposes_the_contact_velocity(xi, point):
    contacts = Contacts(np.array([point]), np.array([[0.0, 0.6, 0.8]]), np.zeros(1), np.zeros(1, dtype=int))
    xi = np.asarray(xi)
    v = contacts.jacobians[0] @ xi  # tangent x, tangent y, normal
    mode = (0,) + tuple(int(np.sign(c)) if abs(c) > 1e-3 else 0 for c in v[:2])
    if not any(mode[1:]):
        return
    g = environment_generators(contacts, mode, MU, twist=xi)
    frame = contacts.frames[0]
    for f in g.forces:
        local = frame.T @ f
        assert local[2] == pytest.approx(1.0)
        tangential = local[:2]
        assert 0.99 * MU - 1e-9 <= np.linalg.norm(tangential) <= 1.01 * MU + 1e-9
        # antiparallel to the sliding velocity
        assert tangential @ v[:2] == pytest.approx(-np.linalg.norm(tangential) * np.linalg.norm(v[:2]))


def test_force_problem_passes_the_twist_to_its_sliding_contacts():
    mode = mode_from_velocity(ONE, TWIST)
    none = np.zeros((0, 3))
    quadrant = ForceProblem(ONE, mode, none, none, sideways_push(), MU, 0.8)
    coulomb = ForceProblem(ONE, mode, none, none, sideways_push(), MU, 0.8, TWIST)
    assert quasistatic(quadrant) and not quasistatic(coulomb)


def test_sticking_contacts_ignore_the_twist():
    sticking = (0, 0, 0)
    np.testing.assert_array_equal(environment_generators(ONE, sticking, MU).wrenches,
                                  environment_generators(ONE, sticking, MU, twist=TWIST).wrenches)


def test_the_option_is_checked():
    assert load("occluded_grasp").planner.sliding_friction == "quadrant"
    assert load("occluded_grasp", overrides={"planner.sliding_friction": "coulomb"}).planner.sliding_friction == "coulomb"
    assert load("planar_reorient_6").planner.sliding_friction == "coulomb"  # inherited from planar_reorient_5
    with pytest.raises(ScenarioError, match="planner.sliding_friction"):
        load("planar_reorient_5", overrides={"planner.sliding_friction": "exact"})
