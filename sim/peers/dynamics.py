"""Joint dynamics behind the peers: the one seam a physics backend (pybullet) replaces.

A backend turns a block of per-tick joint targets into the measured joint positions after
each tick. The default is a first-order lag per joint (a stiff position servo), which is
enough to exercise tracking-error checks without any physics.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np
from scipy.signal import lfilter


class JointDynamics(Protocol):
    def reset(self, positions: np.ndarray) -> None:
        """Place the joints at ``positions`` (J,), at rest."""
        ...

    def step(self, targets: np.ndarray) -> None:
        """Advance one tick per row of ``targets`` (n, J); ``positions`` then reads where the joints are."""
        ...

    @property
    def positions(self) -> np.ndarray:
        """Current joint positions (J,)."""
        ...


class FirstOrderDynamics:
    """x[k+1] = x[k] + α (u[k] − x[k]) with α = 1 − exp(−dt/τ): exact for a first-order lag."""

    def __init__(self, joints: int, dt: float, time_constant: float):
        self._alpha = 1.0 - math.exp(-dt / time_constant)
        self._x = np.zeros(joints)

    def reset(self, positions: np.ndarray) -> None:
        self._x = np.array(positions, dtype=float)

    def step(self, targets: np.ndarray) -> None:
        u = np.asarray(targets, dtype=float)
        if len(u) == 0:
            return
        a = self._alpha
        zi = ((1.0 - a) * self._x)[None, :]
        y, _ = lfilter([a], [1.0, a - 1.0], u, axis=0, zi=zi)
        self._x = y[-1].copy()

    @property
    def positions(self) -> np.ndarray:
        return self._x.copy()
