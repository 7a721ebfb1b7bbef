"""Waypoint-path helpers shared by the relocation planners of the robot models."""

from __future__ import annotations

import math

import numpy as np

# Lift-off distances tried, as fractions of the relocation distance, longest first: a finger
# leaving the object backs off as far as it can up to the full distance (robots.md §2.10).
LIFT_FRACTIONS = np.linspace(1.0, 0.1, 10)


def path_length(path: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def segment(a: np.ndarray, b: np.ndarray, max_step: float) -> np.ndarray:
    """Points from ``a`` (excluded) to ``b`` (included), at most ``max_step`` apart."""
    count = max(1, math.ceil(float(np.linalg.norm(b - a)) / max_step))
    fractions = np.arange(1, count + 1)[:, None] / count
    return a + fractions * (b - a)


def polyline(corners: list[np.ndarray], max_step: float) -> np.ndarray:
    """The corners joined by straight segments sampled at most ``max_step`` apart (repeats dropped)."""
    pieces = [corners[0][None, :]]
    for a, b in zip(corners[:-1], corners[1:]):
        if np.any(a != b):
            pieces.append(segment(a, b, max_step))
    return np.concatenate(pieces)
