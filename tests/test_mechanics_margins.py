"""Robustness margins: analytic cases (an incline, a box on a table, a pinch) and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hidex.mechanics.constraints import sticking_generators
from hidex.mechanics.margins import (
    WRENCH_MARGIN_CAP,
    disturbance_directions,
    friction_margin,
    quasistatic_holds,
    wrench_margin,
)

TABLE_CORNERS = np.array([[x, y, -0.5] for x in (-0.5, 0.5) for y in (-0.5, 0.5)])
UP = np.array([[0.0, 0.0, 1.0]] * 4)


def generators(points, normals, mu):
    """Friction-free and full-friction generator matrices of sticking point contacts."""
    return sticking_generators(points, normals, 0.0).wrenches, sticking_generators(points, normals, mu).wrenches


@given(st.floats(0.0, 1.0))
def test_the_margin_is_one_minus_the_threshold_of_a_monotone_test(threshold):
    margin = friction_margin(lambda kappa: kappa >= threshold)
    assert margin == pytest.approx(1.0 - threshold, abs=2e-3)


def test_a_test_that_fails_with_all_friction_has_no_margin():
    assert friction_margin(lambda kappa: False) == 0.0


def test_a_box_resting_flat_needs_no_friction():
    W0, W1 = generators(TABLE_CORNERS, UP, 0.5)
    assert friction_margin(quasistatic_holds(W0, W1, np.array([0, 0, -1.0, 0, 0, 0]), [], 0.0)) == 1.0


@settings(max_examples=25, deadline=None)
@given(st.floats(2.0, 25.0), st.floats(0.6, 1.0))
def test_a_box_on_an_incline_uses_tan_theta_over_mu(theta_deg, mu):
    """Weight tilted by θ against a flat support: |f_t| = tan θ · f_n, so the inscribed pyramid
    needs a fraction tan θ / μ of the friction coefficient."""
    theta = math.radians(theta_deg)
    weight = np.array([math.sin(theta), 0.0, -math.cos(theta), 0, 0, 0])
    W0, W1 = generators(TABLE_CORNERS, UP, mu)
    margin = friction_margin(quasistatic_holds(W0, W1, weight, [], 0.0))
    assert margin == pytest.approx(max(0.0, 1.0 - math.tan(theta) / mu), abs=3e-3)


def test_a_resting_box_resists_a_lift_of_its_own_weight_and_no_more():
    W = sticking_generators(TABLE_CORNERS, UP, 0.5).wrenches
    weight = np.array([0, 0, -1.0, 0, 0, 0])
    up = np.array([[0, 0, 1.0, 0, 0, 0]]).T
    assert wrench_margin(W, weight, up) == pytest.approx(1.0, abs=1e-6)
    sideways = np.array([[1.0, 0, 0, 0, 0, 0]]).T
    assert wrench_margin(W, weight, sideways) == pytest.approx(0.5, abs=1e-6)  # μ × the weight
    # the twelve directions: the weakest is the twist about z. Each corner, 0.5·√2 from the axis,
    # resists a diagonal tangential force of μ f_n / √2 in the inscribed pyramid: 4 · 0.5√2 · 0.125/√2
    assert wrench_margin(W, weight, disturbance_directions(1.0, 1.0)) == pytest.approx(0.25, abs=1e-6)


def test_a_bounded_pinch_resists_up_to_its_bound():
    """Two fingers squeeze a weightless block along x with μ = 1: any vertical disturbance up to
    2 μ f_max is held, so with f_max = 0.4 the margin on ±z is 0.8 (and the cap does not bind)."""
    points = np.array([[-1.0, 0, 0], [1.0, 0, 0]])
    normals = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    W = sticking_generators(points, normals, 1.0).wrenches
    groups = [slice(0, 4), slice(4, 8)]
    z = np.array([[0, 0, 1.0, 0, 0, 0], [0, 0, -1.0, 0, 0, 0]]).T
    assert wrench_margin(W, np.zeros(6), z, groups, 0.4) == pytest.approx(0.8, abs=1e-6)
    assert wrench_margin(W, np.zeros(6), z) == WRENCH_MARGIN_CAP  # unbounded squeeze: the cap


def test_a_load_the_contacts_cannot_carry_has_no_wrench_margin():
    W = sticking_generators(TABLE_CORNERS, UP, 0.5).wrenches
    lift = np.array([0, 0, 1.0, 0, 0, 0])  # a load pushing the object up off the table
    assert wrench_margin(W, lift, disturbance_directions(1.0, 1.0)) == 0.0
    assert wrench_margin(np.zeros((6, 0)), lift, disturbance_directions(1.0, 1.0)) == 0.0
