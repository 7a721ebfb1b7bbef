"""Fast forms in the search equal the plain forms they replaced (finger-set draws and filters)."""

from __future__ import annotations

import numpy as np
import pytest

from hidex.search.fingers import UniformFingerSets, distinct, distinct_rows


def draw_many_loop(sets: UniformFingerSets, rng: np.random.Generator, count: int) -> list[tuple[int, ...]]:
    """The per-draw loop ``UniformFingerSets.draw_many`` had: the same random numbers, the same sets."""
    n, m = sets.n_fingers, sets.n_points
    actives = np.minimum(np.searchsorted(np.cumsum(sets.active_probability), rng.random(count), side="right"), n)
    finger_order = np.argsort(rng.random((count, n)), axis=1)
    point_order = np.argsort(rng.random((count, m)), axis=1)[:, :n]
    out = []
    for a, fingers, points in zip(actives.tolist(), finger_order.tolist(), point_order.tolist()):
        f = [-1] * n
        for k, p in zip(sorted(fingers[:a]), points[:a]):
            f[k] = p
        out.append(tuple(f))
    return out


@pytest.mark.parametrize("fingers,points", [(1, 5), (2, 40), (3, 9), (4, 100), (5, 3), (6, 40)])
def test_draw_many_is_the_loop(fingers, points):
    sets = UniformFingerSets(fingers, points)
    for seed in range(10):
        drawn = sets.draw_many(np.random.default_rng(seed), 100)
        assert drawn == draw_many_loop(sets, np.random.default_rng(seed), 100)
        assert all(type(i) is int for f in drawn for i in f)


def test_distinct_rows_is_distinct_per_row():
    rng = np.random.default_rng(0)
    for n in (1, 2, 3, 6):
        rows = rng.integers(-1, 5, size=(500, n))
        assert distinct_rows(rows).tolist() == [distinct(tuple(r)) for r in rows.tolist()]
