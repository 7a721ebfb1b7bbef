"""Small helpers on finger assignments shared by every robot model.

An assignment is object-frame contact points and inward unit normals, (n, 3) each, or a batch
(B, n, 3). A finger is *active* (touching the object) when its point is finite and its normal
is longer than 0.5 — the reference's DDHand rule, which also covers the NaN/zero encoding of
free fingers used everywhere else (docs/robots.md, Conventions).
"""

from __future__ import annotations

import numpy as np

from hidex.geometry.rotation import quat_to_rot

ACTIVE_NORMAL_LENGTH = 0.5
# Collision bodies are placed tangent to the object at the contact; they are queried with a
# radius shrunk by this fraction so that the intended touch does not count as a collision.
TOUCH_TOLERANCE = 0.02
# Workspace bounds are inclusive; this absolute slack (scenario units) keeps a point built on
# the boundary inside despite the rounding of the pose transform.
BOUNDARY_TOLERANCE = 1e-9


def active_fingers(points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """(…, n) bool: which fingers touch the object (a NaN normal counts as free)."""
    finite = np.isfinite(points).all(axis=-1)
    return finite & ((normals * normals).sum(axis=-1) > ACTIVE_NORMAL_LENGTH**2)


def first_code(conditions: list[np.ndarray], codes: list[int], default: int) -> np.ndarray:
    """Like ``np.select`` (the first true condition wins) but a few times cheaper on the tiny
    arrays of single planner queries."""
    out = np.full(np.shape(conditions[0]), default)
    for condition, code in zip(reversed(conditions), reversed(codes)):
        out = np.where(condition, code, out)
    return out


def pose_frame(pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation matrix and translation of a pose ``[x, y, z, qx, qy, qz, qw]``."""
    return quat_to_rot(pose[3:7]), np.asarray(pose[:3], dtype=float)


def as_batch(points: np.ndarray, normals: np.ndarray, fingers: int) -> tuple[np.ndarray, np.ndarray]:
    """Validate and reshape a batch of assignments to (B, fingers, 3) float arrays."""
    points = np.asarray(points, dtype=float)
    normals = np.asarray(normals, dtype=float)
    if points.shape != normals.shape or points.shape[-2:] != (fingers, 3):
        raise ValueError(
            f"assignment needs points and normals of shape (B, {fingers}, 3); got {points.shape} and {normals.shape}"
        )
    return points.reshape(-1, fingers, 3), normals.reshape(-1, fingers, 3)
