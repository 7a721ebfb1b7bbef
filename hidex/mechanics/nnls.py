"""``scipy.optimize.nnls`` without its per-call argument handling.

The search solves tens of thousands of tiny non-negative least-squares problems (6 rows, a few
dozen columns) per plan; scipy's wrapper spends about as long validating and converting its
arguments (a deprecation decorator, two ``asarray_chkfinite``, shape checks) as its compiled
Lawson–Hanson routine takes to solve one. ``nnls`` here calls that same routine directly, so
the answers are the same bits; non-finite input, and any scipy whose routine is not the one
checked at import, go through ``scipy.optimize.nnls`` as before.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import nnls as scipy_nnls

try:  # scipy ≥ 1.15: the compiled routine the wrapper calls as _nnls(A, b, maxiter)
    from scipy.optimize._slsqplib import nnls as _routine
except ImportError:  # pragma: no cover - older or newer scipy layouts
    _routine = None


def _direct(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, float]:
    x, rnorm, info = _routine(A, b, 3 * A.shape[1])
    if info == 3:
        raise RuntimeError("Maximum number of iterations reached.")
    return x, rnorm


def _routine_agrees() -> bool:
    """The direct call answers a small problem exactly as scipy's wrapper does."""
    if _routine is None:
        return False
    A = np.array([[1.0, 0.0, 2.0], [1.0, 1.0, 0.0], [0.0, 1.0, 3.0]])
    b = np.array([2.0, 1.0, -1.0])
    try:
        x, r = _direct(A, b)
    except Exception:
        return False
    y, s = scipy_nnls(A, b)
    return bool(np.array_equal(x, y) and r == s)


_FAST = _routine_agrees()


def nnls(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, float]:
    """argmin ‖A x − b‖ over x ≥ 0, and the residual norm (``scipy.optimize.nnls``).

    A problem with no columns answers x = [], ‖b‖ (scipy 1.17's routine frees memory twice and
    aborts the process on it; the planner's callers never ask one).
    """
    if np.shape(A)[-1] == 0:
        return np.zeros(0), float(np.linalg.norm(np.asarray(b, dtype=float)))
    if _FAST:
        A = np.asarray(A, dtype=np.float64, order="C")
        b = np.asarray(b, dtype=np.float64)
        if A.ndim == 2 and b.ndim == 1 and A.shape[0] == b.shape[0] and np.isfinite(A).all() and np.isfinite(b).all():
            return _direct(A, b)
    return scipy_nnls(A, b)
