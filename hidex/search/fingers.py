"""Finger sets: which surface point each finger touches (-1 = free), and their uniform sampling.

The reference encodes every finger set as one integer over
Σ_a C(n_f, a)·P(N_s, a) sets and samples indices uniformly (overflowing a C int for 5
fingers × 100 points, B25). We keep sets as tuples and draw from the same uniform
distribution directly: the active count a with probability ∝ C(n_f, a)·P(N_s, a), then a
uniform subset of fingers, then a uniform ordered tuple of distinct points.
"""

from __future__ import annotations

import math

import numpy as np

FingerSet = tuple[int, ...]


def free(n_fingers: int) -> FingerSet:
    return (-1,) * n_fingers


def is_free(f: FingerSet) -> bool:
    return all(i < 0 for i in f)


def active(f: FingerSet) -> list[int]:
    return [k for k, i in enumerate(f) if i >= 0]


def distinct(f: FingerSet) -> bool:
    """No two fingers on one surface point."""
    used = [i for i in f if i >= 0]
    return len(used) == len(set(used))


def distinct_rows(sets: np.ndarray) -> np.ndarray:
    """``distinct`` for every row of a (B, n_fingers) array of point indices, as a (B,) bool."""
    if sets.shape[1] < 2:
        return np.ones(len(sets), dtype=bool)
    ordered = np.sort(sets, axis=1)
    return ~((ordered[:, 1:] == ordered[:, :-1]) & (ordered[:, 1:] >= 0)).any(axis=1)


def relocating(before: FingerSet, after: FingerSet) -> list[int]:
    """The fingers that leave their point going from ``before`` to ``after`` (to another, or free)."""
    return [k for k, (a, b) in enumerate(zip(before, after)) if a >= 0 and a != b]


def staying(before: FingerSet, after: FingerSet) -> FingerSet:
    """The fingers that keep their point from ``before`` to ``after``, the others free: the set
    that holds the object while the rest relocate."""
    return tuple(a if a == b else -1 for a, b in zip(before, after))


def changed_fingers(a: FingerSet, b: FingerSet) -> int:
    """How many fingers differ between two sets (a finger placed or released counts)."""
    return sum(1 for x, y in zip(a, b) if x != y)


class UniformFingerSets:
    """Uniform draws over every finger set of ``n_fingers`` fingers on ``n_points`` points."""

    def __init__(self, n_fingers: int, n_points: int):
        self.n_fingers = n_fingers
        self.n_points = n_points
        counts = [
            math.comb(n_fingers, a) * math.perm(n_points, a) if a <= n_points else 0 for a in range(n_fingers + 1)
        ]
        total = sum(counts)
        self.active_probability = np.array([c / total for c in counts])
        self.total = total

    def draw(self, rng: np.random.Generator) -> FingerSet:
        return self.draw_many(rng, 1)[0]

    def draw_many(self, rng: np.random.Generator, count: int) -> list[FingerSet]:
        """``count`` independent uniform draws, vectorised (random keys sorted give uniform subsets)."""
        n, m = self.n_fingers, self.n_points
        cumulative = np.cumsum(self.active_probability)
        actives = np.minimum(np.searchsorted(cumulative, rng.random(count), side="right"), n)
        finger_order = np.argsort(rng.random((count, n)), axis=1)
        point_order = np.argsort(rng.random((count, m)), axis=1)[:, :n]
        # The first ``a`` fingers of each order are placed, in ascending finger order, on the
        # first ``a`` points of the point order (one numpy pass instead of a loop per draw).
        chosen = np.zeros((count, n), dtype=bool)
        np.put_along_axis(chosen, finger_order, np.arange(n)[None, :] < actives[:, None], axis=1)
        rank = np.cumsum(chosen, axis=1) - 1
        sets = np.where(chosen, np.take_along_axis(point_order, np.maximum(rank, 0), axis=1), -1)
        return list(map(tuple, sets.tolist()))

    def draw_within(self, rng: np.random.Generator, count: int, allowed: np.ndarray) -> list[FingerSet]:
        """Up to ``count`` uniform draws among the sets whose finger k touches only points with
        ``allowed[k]`` (n_fingers, n_points): the uniform distribution above conditioned on the
        fingers reaching their points, without the draws that do not.

        Each finger picks uniformly among "free" and its allowed points; draws that put two
        fingers on one point are dropped (rejection keeps the conditional distribution uniform).
        """
        columns = []
        for k in range(self.n_fingers):
            options = np.concatenate(([-1], np.flatnonzero(allowed[k])))
            columns.append(options[rng.integers(len(options), size=count)])
        return [f for f in map(tuple, np.stack(columns, axis=1).tolist()) if distinct(f)]

