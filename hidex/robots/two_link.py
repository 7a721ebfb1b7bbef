"""Closed-form kinematics of a planar 2-link finger with absolute link angles (docs/robots.md, DDHand).

Both motors sit at the base, so the joint variables are the *absolute* angles θ1 (proximal
link, length a) and θ2 (distal link, length b), counter-clockwise from the base frame's +x.
The relative (elbow) angle is φ = θ2 − θ1. Hand-written because it is three lines of
trigonometry that must run vectorised over whole trajectories.
"""

from __future__ import annotations

import numpy as np

ELBOW_REFERENCE = 1  # φ = +arccos(·) ∈ [0, π]: the branch the reference planner uses


def wrap_angle(theta: np.ndarray) -> np.ndarray:
    """Angles wrapped to (−π, π]."""
    return np.pi - np.mod(np.pi - theta, 2.0 * np.pi)


def two_link_fk(theta1: np.ndarray, theta2: np.ndarray, a: float, b: float) -> tuple[np.ndarray, np.ndarray]:
    """End point (x, z) of the finger for absolute link angles."""
    return a * np.cos(theta1) + b * np.cos(theta2), a * np.sin(theta1) + b * np.sin(theta2)


def two_link_ik(
    x: np.ndarray, z: np.ndarray, a: float, b: float, elbow: int = ELBOW_REFERENCE
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Absolute link angles reaching (x, z), and a mask of targets strictly inside the annulus.

    ``elbow`` = +1 takes φ ∈ [0, π], −1 the mirror branch φ ∈ [−π, 0]. θ2 is wrapped to
    (−π, π] and θ1 = θ2 − φ is *not* wrapped, so θ1 stays continuous with θ2 and a link
    pointing past −180° is reported as such (the joint limits rely on it). Targets on or
    outside the boundary ρ = a ± b (a degenerate, straight or folded, finger) are marked
    unreachable; their angles are finite but meaningless.
    """
    rho2 = x * x + z * z
    reachable = (rho2 > (a - b) ** 2) & (rho2 < (a + b) ** 2)
    cos_phi = np.minimum(np.maximum((rho2 - a * a - b * b) / (2.0 * a * b), -1.0), 1.0)
    phi = elbow * np.arccos(cos_phi)
    theta1 = np.arctan2(z, x) - np.arctan2(b * np.sin(phi), a + b * cos_phi)
    theta2 = wrap_angle(theta1 + phi)
    return theta2 - phi, theta2, reachable
