"""Waypoint-path helpers shared by the relocation planners of the robot models."""

from __future__ import annotations

import numpy as np

# Lift-off distances tried, as fractions of the relocation distance, longest first: a finger
# leaving the object backs off as far as it can up to the full distance (docs/robots.md, DDHand: Relocation).
LIFT_FRACTIONS = np.linspace(1.0, 0.1, 10)
# A finger resting off the object (parked, or held where a release left it) keeps this fraction of
# its body radius clear of everything: the object in physics is never exactly where the plan has it.
FREE_CLEARANCE = 0.25


def path_length(path: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


def polyline(corners: list[np.ndarray], max_step: float) -> np.ndarray:
    """The corners joined by straight segments sampled at most ``max_step`` apart (repeats dropped)."""
    return polylines([corners], max_step)[0]


def polylines(routes: list[list[np.ndarray]], max_step: float) -> list[np.ndarray]:
    """``polyline`` of every route, in one numpy pass: a relocation tries ten routes at a time."""
    sizes = np.array([len(r) for r in routes])
    c = np.asarray([p for r in routes for p in r], dtype=float).reshape(-1, 3)
    ends = np.cumsum(sizes)
    delta = np.diff(c, axis=0)
    lengths = np.linalg.norm(delta, axis=1)
    within = np.ones(len(delta), dtype=bool)
    joins = ends[:-1][ends[:-1] > 0] - 1  # from one route's last corner to the next route's first
    within[joins] = False
    counts = np.where(within & (lengths > 0), np.maximum(1, np.ceil(lengths / max_step)), 0).astype(int)
    which = np.repeat(np.arange(len(delta)), counts)  # the segment of every sample
    k = np.arange(len(which)) - np.repeat(np.cumsum(counts) - counts, counts) + 1  # 1..count within it
    samples = c[which] + (k / counts[which])[:, None] * delta[which]
    per_route = np.bincount(np.searchsorted(ends, np.arange(len(delta)), side="right"), weights=counts,
                            minlength=len(routes)).astype(int)[: len(routes)]
    parts = np.split(samples, np.cumsum(per_route)[:-1])
    return [np.concatenate((c[start : start + min(size, 1)], part)) for start, size, part in zip(ends - sizes, sizes, parts)]
