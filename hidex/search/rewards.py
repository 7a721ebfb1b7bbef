"""Path features and the reference's reward functions (docs/algorithm.md §10.2–§10.3).

σ(y) = 1/(1 + e^y) is a *decreasing* logistic, so each term rewards small feature
values (short travel, few states, few finger changes). The coefficients are the
reference's, which the paper fitted to hand-labelled feature values.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


def sigma(y: float) -> float:
    if y > 700.0:
        return 0.0
    return 1.0 / (1.0 + math.exp(y))


def _finger_term(f: float) -> float:
    return sigma(11.14845406 * f - 4.59804752)


def _dist_term(d: float) -> float:
    return sigma(3.39617221 * d - 7.59164285)


def _size_term(s: float) -> float:
    return sigma(0.64872688 * s - 4.52948518)


def sigma_many(y: np.ndarray) -> np.ndarray:
    """``sigma`` elementwise."""
    y = np.asarray(y, dtype=float)
    return np.where(y > 700.0, 0.0, 1.0 / (1.0 + np.exp(np.minimum(y, 700.0))))


GRASP_SLOPE = 6.90675  # the grasp-measure term sigma(a·(g − 1)) of the reference


def grasp_term(g: float) -> float:
    return sigma(GRASP_SLOPE * g - GRASP_SLOPE)


def grasp_terms(g: np.ndarray) -> np.ndarray:
    """``grasp_term`` elementwise (Level 2 weighs many candidate sets at once)."""
    return sigma_many(GRASP_SLOPE * np.asarray(g, dtype=float) - GRASP_SLOPE)


def level2_finger_term(f: float) -> float:
    return sigma(10.80772595 * f - 4.59511985)


@dataclass(frozen=True)
class Level1Features:
    travel_distance_ratio: float
    path_size: float
    finger_change_ratio: float
    env_contact_changes: float


@dataclass(frozen=True)
class Level2Features:
    finger_change_ratio: float
    grasp_centroid_distance: float  # < 0 when disabled
    goal_fingertip_distance: float  # < 0 when there are no goal fingertips


def cmg_level1(f: Level1Features) -> float:
    """CMGLevel1Reward: 0.4 r_dist + 0.3 r_path + 0.4 r_finger (max 1.1; the env term is unused)."""
    return (
        0.4 * _dist_term(f.travel_distance_ratio)
        + 0.3 * _size_term(f.path_size)
        + 0.4 * _finger_term(f.finger_change_ratio)
    )


def inhand_level1(f: Level1Features) -> float:
    """InhandLevel1Reward: 0.4 r_dist + 0.4 r_path + 0.2 r_finger."""
    return (
        0.4 * _dist_term(f.travel_distance_ratio)
        + 0.4 * _size_term(f.path_size)
        + 0.2 * _finger_term(f.finger_change_ratio)
    )


def cmg_level2(f: Level2Features) -> float:
    r_f = level2_finger_term(f.finger_change_ratio)
    if f.grasp_centroid_distance > 0:
        return 0.5 * r_f + 0.5 * grasp_term(f.grasp_centroid_distance)
    return r_f


def inhand_level2(f: Level2Features) -> float:
    r_f = level2_finger_term(f.finger_change_ratio)
    g, d = f.grasp_centroid_distance, f.goal_fingertip_distance
    r_g = grasp_term(g)
    r_fd = sigma(3.62 * d - 2.09)
    if g >= 0 and d >= 0:
        return 0.1 * r_f + 0.1 * r_g + 0.8 * r_fd
    if g >= 0:
        return 0.5 * r_f + 0.5 * r_g
    if d >= 0:
        return 0.2 * r_f + 0.8 * r_fd
    return r_f


def baseline_level2(finger_change_per_step: float) -> float:
    """The per-timestep baseline's reward (§9.7)."""
    return level2_finger_term(finger_change_per_step)


LEVEL1_REWARDS: dict[str, Callable[[Level1Features], float]] = {
    "CMGLevel1Reward": cmg_level1,
    "InhandLevel1Reward": inhand_level1,
}
LEVEL2_REWARDS: dict[str, Callable[[Level2Features], float]] = {
    "CMGLevel2Reward": cmg_level2,
    "InhandLevel2Reward": inhand_level2,
}


def reference_level2_score(level1_name: str, level2_name: str, l1: Level1Features, l2: Level2Features) -> float:
    """The reference's wiring of the Level-2 score (B1, B2).

    "CMGLevel2Reward" builds a CMGLevel1Reward object (B1), so CMG tasks score Level 2 with
    the Level-1 reward on the Level-1 features; other Level-2 rewards have their features
    fed into the Level-1 reward object's (travel, size, finger) slots (B2).
    """
    score = LEVEL1_REWARDS[level1_name]
    if level2_name == "CMGLevel2Reward":
        return score(l1)
    return score(Level1Features(l2.finger_change_ratio, l2.grasp_centroid_distance, l2.goal_fingertip_distance, 0.0))
