"""``hidex.mechanics.nnls``: scipy's NNLS routine called directly answers exactly as scipy's wrapper."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import nnls as scipy_nnls

from hidex.mechanics import nnls as fast


def test_the_direct_routine_is_used_here():
    assert fast._FAST  # this scipy (constraints.txt) has the routine the wrapper checks at import


@pytest.mark.parametrize("shape", [(6, 1), (6, 24), (9, 7), (12, 40), (3, 100)])
def test_same_bits_as_scipy(shape):
    rng = np.random.default_rng(shape[1])
    for _ in range(50):
        A = rng.normal(size=shape)
        b = rng.normal(size=shape[0])
        x, r = fast.nnls(A, b)
        y, s = scipy_nnls(A, b)
        assert np.array_equal(x, y) and r == s


def test_views_and_integer_input_as_scipy():
    rng = np.random.default_rng(1)
    A = rng.normal(size=(12, 8))
    b = rng.normal(size=12)
    x, r = fast.nnls(A[::2].T[:, :5], b[:8])  # a non-contiguous view
    y, s = scipy_nnls(A[::2].T[:, :5], b[:8])
    assert np.array_equal(x, y) and r == s
    x, r = fast.nnls(np.array([[1, 0], [0, 2]]), np.array([1, -1]))
    np.testing.assert_array_equal(x, [1.0, 0.0])


def test_no_columns_is_the_residual_of_b():
    x, r = fast.nnls(np.zeros((6, 0)), np.array([3.0, 4.0, 0, 0, 0, 0]))
    assert x.shape == (0,) and r == 5.0


def test_non_finite_input_fails_as_in_scipy():
    A = np.eye(3)
    A[1, 1] = np.nan
    with pytest.raises(ValueError):
        fast.nnls(A, np.ones(3))
    with pytest.raises(ValueError):
        fast.nnls(np.eye(3), np.array([1.0, np.inf, 0.0]))
