"""python-fcl calls, with collision objects built once and only re-posed per query."""

from __future__ import annotations

import fcl
import numpy as np

_DISTANCE = fcl.DistanceRequest(enable_nearest_points=True, enable_signed_distance=True)
_COLLIDE = fcl.CollisionRequest()


class FclBody:
    """One fcl collision object for a fixed geometry; ``place`` moves it."""

    def __init__(self, geometry, R: np.ndarray | None = None, c: np.ndarray | None = None):
        self.object = fcl.CollisionObject(geometry, fcl.Transform())
        if R is not None:
            self.place(R, c)

    def place(self, R: np.ndarray, c: np.ndarray) -> "FclBody":
        self.object.setTransform(fcl.Transform(R, c))
        return self


def signed_distance(a: FclBody, b: FclBody) -> tuple[float, np.ndarray, np.ndarray]:
    """(signed distance, witness point on a, witness point on b), world frame (GJK/EPA)."""
    result = fcl.DistanceResult()
    d = fcl.distance(a.object, b.object, _DISTANCE, result)
    return float(d), np.asarray(result.nearest_points[0], dtype=float), np.asarray(result.nearest_points[1], dtype=float)


def collide(a: FclBody, b: FclBody) -> bool:
    return fcl.collide(a.object, b.object, _COLLIDE, fcl.CollisionResult()) > 0
