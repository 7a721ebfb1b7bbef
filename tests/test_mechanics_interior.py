"""Level 3's contact forces with room: a pinch, a push, the finger bound, and steps that cannot balance."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hidex.mechanics.forces import ForceProblem, optimal_forces
from hidex.mechanics.interior import MOST_OF_CONE, ROOM, UTILISATION, interior_forces
from hidex.scene.types import Contacts

NO_CONTACTS = Contacts(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0), np.zeros(0, dtype=int))
WEIGHT = np.array([0, 0, -1.0, 0, 0, 0])
PINCH_POINTS = np.array([[-1.0, 0, 0], [1.0, 0, 0]])
PINCH_NORMALS = np.array([[1.0, 0, 0], [-1.0, 0, 0]])


def pinch(mu: float = 0.8) -> ForceProblem:
    return ForceProblem(NO_CONTACTS, (), PINCH_POINTS, PINCH_NORMALS, WEIGHT, 0.4, mu)


def utilisation(force: np.ndarray, normal: np.ndarray, mu: float) -> float:
    fn = float(force @ normal)
    return float(np.linalg.norm(force - fn * normal)) / (mu * fn)


def wrench_of(points, forces) -> np.ndarray:
    return np.concatenate((forces.sum(axis=0), np.cross(points, forces).sum(axis=0)))


def test_a_pinch_squeezes_until_it_uses_half_of_each_cone_where_minimum_norm_uses_all():
    owner = np.array([0, 1])
    least = optimal_forces(pinch(), owner, 2.0)
    assert utilisation(least.robot[0], PINCH_NORMALS[0], 0.8) == pytest.approx(1.0, abs=1e-4)
    room = interior_forces(pinch(), owner, 2.0)
    assert np.allclose(wrench_of(PINCH_POINTS, room.robot) + WEIGHT, 0, atol=1e-6)
    normal_forces = np.einsum("ij,ij->i", room.robot, PINCH_NORMALS)
    assert np.all(normal_forces <= 2.0 + 1e-6)
    # each finger carries half the weight by friction, using UTILISATION of its cone: the squeeze
    # 0.5 / (0.8 · UTILISATION) = 1.25 N, below the bound, and no more
    for k in range(2):
        assert utilisation(room.robot[k], PINCH_NORMALS[k], 0.8) == pytest.approx(UTILISATION, abs=1e-4)
    assert normal_forces == pytest.approx(0.5 / (0.8 * UTILISATION), abs=1e-4)


@settings(max_examples=20, deadline=None)
@given(st.floats(0.3, 1.5), st.floats(0.8, 3.0))
def test_every_interior_balance_keeps_its_bound_and_balances(mu, bound):
    owner = np.array([0, 1])
    room = interior_forces(pinch(mu), owner, bound)
    if 2 * mu * bound * MOST_OF_CONE < 1.0 - 1e-9:  # squeezing at the bound holds the weight only near the cones' edges
        assert room is None  # Level 3 then takes the minimum-norm forces
        return
    assert room is not None
    assert np.allclose(wrench_of(PINCH_POINTS, room.robot) + WEIGHT, 0, atol=1e-6)
    assert np.all(np.einsum("ij,ij->i", room.robot, PINCH_NORMALS) <= bound + 1e-6)
    assert all(utilisation(room.robot[k], PINCH_NORMALS[k], mu) <= MOST_OF_CONE + 1e-6 for k in range(2))


def test_no_interior_force_reaches_past_the_verifiers_inscribed_pyramids():
    """A pinch that needs 0.96 of its cones gets them from the circular cone, inside the verifier's
    16-sided pyramids (cos(π/16) ≈ 0.981 of μ); one that needs 0.99 gets none (minimum norm then)."""
    owner = np.array([0, 1])
    for needed, expect in ((0.96, True), (0.99, False)):
        bound = 1.0 / (2 * 0.8 * needed)
        room = interior_forces(pinch(0.8), owner, bound)
        assert (room is not None) is expect, needed
        if room is not None:
            assert all(utilisation(room.robot[k], PINCH_NORMALS[k], 0.8) <= MOST_OF_CONE + 1e-6 for k in range(2))


def test_a_block_resting_on_the_table_needs_no_finger():
    table = Contacts(np.array([[x, y, -0.5] for x in (-0.5, 0.5) for y in (-0.5, 0.5)]), np.array([[0, 0, 1.0]] * 4),
                     np.zeros(4), np.zeros(4, dtype=int))
    problem = ForceProblem(table, (0, 0, 0, 0), np.array([[-0.5, 0, 0]]), np.array([[1.0, 0, 0]]), WEIGHT, 0.4, 0.8)
    room = interior_forces(problem, np.array([0]), 2.0)
    # the table carries it: a finger beside it presses nothing (it would push the box)
    assert np.linalg.norm(room.robot) < 1e-3  # a thousandth of the weight: the environment weight's trade
    assert room.env[:, 2].sum() == pytest.approx(1.0, abs=1e-3)


def test_a_weight_nothing_can_hold_has_no_forces():
    lifted = ForceProblem(NO_CONTACTS, (), PINCH_POINTS[:1], PINCH_NORMALS[:1], WEIGHT, 0.4, 0.8)
    assert interior_forces(lifted, np.array([0]), 2.0) is None
