"""Greedy walk over an object's surface points around an axis (DDHand relocations, docs/robots.md).

A finger that relocates while staying near the object moves *around* it: from the current
surface point it jumps to the nearest surface point that lies strictly further along the
chosen rotational direction about ``axis`` (through the object origin) and not past the
target, until no such point is left. The reference tests the side with the sign of a cross
product's y component; measuring the angle about the axis is the same test, and never
overshooting the target makes the walk terminate after at most N steps.
"""

from __future__ import annotations

import math

import numpy as np

FULL_TURN = 2.0 * math.pi
SAME_ANGLE = 1e-9


def angles_about(points: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Angle of each point (…, 3) about the unit ``axis`` through the origin."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    return np.arctan2(points @ e2, points @ e1)


def surface_walk(
    surface: np.ndarray, start: np.ndarray, target: np.ndarray, axis: np.ndarray, direction: int
) -> np.ndarray:
    """Indices of the surface points (N, 3) visited between ``start`` and ``target`` (both excluded).

    ``direction`` +1 walks counter-clockwise about ``axis`` (right-hand rule), −1 clockwise.
    """
    psi = angles_about(surface, axis)
    psi_start, psi_target = angles_about(np.stack((start, target)), axis)
    remaining = float(np.mod(direction * (psi_target - psi_start), FULL_TURN))
    if remaining < SAME_ANGLE or remaining > FULL_TURN - SAME_ANGLE:
        return np.zeros(0, dtype=int)
    visited: list[int] = []
    current, psi_current = start, psi_start
    while True:
        progress = np.mod(direction * (psi - psi_current), FULL_TURN)
        ahead = (progress > SAME_ANGLE) & (progress < remaining - SAME_ANGLE)
        if not ahead.any():
            return np.array(visited, dtype=int)
        distance2 = np.where(ahead, np.einsum("ij,ij->i", surface - current, surface - current), np.inf)
        step = int(np.argmin(distance2))
        visited.append(step)
        remaining -= float(progress[step])
        current, psi_current = surface[step], psi[step]
