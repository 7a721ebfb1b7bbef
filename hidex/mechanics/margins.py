"""Robustness margins of one contact configuration: how far the world may differ before it fails.

A plan executed open loop meets another friction, another mass and forces that are not the
planned ones. Two numbers say how much of that a step tolerates:

- the **friction margin** 1 − u*, where u* is the smallest fraction of every sticking contact's
  friction coefficient with which the contacts still do their job (0: some contact must use
  its whole cone, the plan slips at the first disturbance; 1: no friction is needed at all);
- the **wrench margin** ε: the largest disturbance, in weights of the object (forces) and
  weight × characteristic length (torques), that the contacts resist in each of the twelve
  directions ±eᵢ on top of the load they carry (Ferrari and Canny's ε, for a load and
  bounded finger forces rather than unit normal forces).

Both ask the same question as the planner's checks, with the cones written by generators
that are linear in μ: a sticking contact's pyramid edges are n ± μ tᵢ, so the generators with
a fraction κ of μ are W₀ + κ (W₁ − W₀), W₀ built with no friction and W₁ with all of it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from scipy import sparse
from scipy.optimize import linprog

from hidex.mechanics.forces import balances, balances_within

BISECTION_STEPS = 10  # the friction margin to 2⁻¹⁰ ≈ 0.001
WRENCH_MARGIN_CAP = 2.0  # weights: a grasp this strong is strong enough; bounds the LPs


def friction_margin(holds: Callable[[float], bool]) -> float:
    """1 − the smallest κ ∈ [0, 1] with ``holds(κ)`` (``holds`` monotone in κ); 0 when even κ = 1 fails."""
    if holds(0.0):
        return 1.0
    if not holds(1.0):
        return 0.0
    low, high = 0.0, 1.0
    for _ in range(BISECTION_STEPS):
        mid = 0.5 * (low + high)
        if holds(mid):
            high = mid
        else:
            low = mid
    return 1.0 - high


def quasistatic_holds(W0: np.ndarray, W1: np.ndarray, f_ext: np.ndarray, groups: Sequence[slice],
                      bound: float) -> Callable[[float], bool]:
    """``holds(κ)``: the generators with a fraction κ of friction balance ``f_ext`` (each finger's
    group of columns pressing at most ``bound`` when ``bound`` > 0)."""
    dW = W1 - W0

    def holds(kappa: float) -> bool:
        W = W0 + kappa * dW
        if bound > 0 and groups:
            return balances_within(W, f_ext, groups, bound)
        return balances(W, f_ext)

    return holds


def disturbance_directions(weight: float, length: float) -> np.ndarray:
    """(6, 12) the directions ±eᵢ of the wrench margin: forces of one ``weight``, torques of one
    ``weight`` × ``length``."""
    scale = np.array([weight] * 3 + [weight * length] * 3)
    return np.hstack((np.diag(scale), -np.diag(scale)))


def wrench_margin(W: np.ndarray, f_ext: np.ndarray, directions: np.ndarray, groups: Sequence[slice] = (),
                  bound: float = 0.0, cap: float = WRENCH_MARGIN_CAP) -> float:
    """The largest ε ≤ ``cap`` such that the generators balance ``f_ext + ε d`` for every column d
    of ``directions``, λ ≥ 0 and each finger group at most ``bound`` (> 0); 0 when ``f_ext``
    itself is not balanced. One LP over all directions at once: a block of λ_d per direction
    with W λ_d + ε d = −f_ext, maximising the shared ε."""
    n = W.shape[1]
    k = directions.shape[1]
    if n == 0:
        return 0.0
    A_eq = sparse.hstack((sparse.block_diag([sparse.csr_matrix(W)] * k), sparse.csr_matrix(directions.T.reshape(-1, 1))))
    A_ub = b_ub = None
    if bound > 0 and len(groups) > 0:
        S = np.zeros((len(groups), n))
        for i, g in enumerate(groups):
            S[i, g] = 1.0
        A_ub = sparse.hstack((sparse.block_diag([sparse.csr_matrix(S)] * k), sparse.csr_matrix((len(groups) * k, 1))))
        b_ub = np.full(len(groups) * k, bound)
    c = np.zeros(n * k + 1)
    c[-1] = -1.0
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq.tocsr(), b_eq=np.tile(-np.asarray(f_ext, dtype=float), k),
                  bounds=[(0, None)] * (n * k) + [(0, cap)], method="highs")
    return float(res.x[-1]) if res.status == 0 else 0.0
