"""Contact-plane geometry: clip an incident feature against a reference feature.

Everything happens in a 2D frame of the contact plane, with each incident vertex
carrying its height above the reference plane, so clipped points keep their exact
position on the incident feature. The features have at most 8 vertices, so plain
Python floats beat numpy here (no per-call array overhead).
"""

from __future__ import annotations

import math

import numpy as np

def plane_basis(w) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors completing the unit normal ``w`` to a right-handed frame."""
    w0, w1, w2 = float(w[0]), float(w[1]), float(w[2])
    if abs(w0) < 0.9:  # e1 = w × x̂
        e1 = (0.0, w2, -w1)
    else:  # e1 = w × ŷ
        e1 = (-w2, 0.0, w0)
    n = math.sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2])
    e1 = (e1[0] / n, e1[1] / n, e1[2] / n)
    e2 = (w1 * e1[2] - w2 * e1[1], w2 * e1[0] - w0 * e1[2], w0 * e1[1] - w1 * e1[0])
    return np.array(e1), np.array(e2)


def half_planes(polygon: list[tuple[float, float]]) -> list[tuple[float, float, float]]:
    """Inside conditions ``a·u + b·v ≤ c`` for the edges of a convex polygon (either orientation)."""
    area2 = sum(u0 * v1 - u1 * v0 for (u0, v0), (u1, v1) in zip(polygon, polygon[1:] + polygon[:1]))
    flip = 1.0 if area2 > 0.0 else -1.0
    planes = []
    for (u0, v0), (u1, v1) in zip(polygon, polygon[1:] + polygon[:1]):
        a, b = flip * (v1 - v0), -flip * (u1 - u0)  # outward edge normal
        length = math.hypot(a, b)
        if length > 0.0:
            planes.append((a / length, b / length, (a * u0 + b * v0) / length))
    return planes


def clip(subject: list[tuple], planes: list[tuple[float, float, float]], eps: float) -> list[tuple]:
    """Sutherland–Hodgman: the part of a convex polygon, segment or point inside every plane.

    Vertices are tuples ``(u, v, *attributes)``; intersections interpolate every
    attribute linearly. A vertex within ``eps`` outside a plane counts as inside, so a
    vertex lying on a clip line is kept rather than replaced by a near-duplicate.
    """
    closed = len(subject) > 2
    points = subject
    for a, b, c in planes:
        if not points:
            break
        dist = [a * p[0] + b * p[1] - c for p in points]
        out: list[tuple] = []
        count = len(points)
        for i in range(count if closed else max(count - 1, 1)):
            p, dp = points[i], dist[i]
            if dp <= eps:
                out.append(p)
            if count == 1:
                break
            j = (i + 1) % count
            q, dq = points[j], dist[j]
            if (dp <= eps) != (dq <= eps):
                t = dp / (dp - dq)
                out.append(tuple(pk + t * (qk - pk) for pk, qk in zip(p, q)))
        if not closed and count == 2 and dist[1] <= eps:
            out.append(points[1])
        points = out
    return points


def simplify(polygon: list[tuple], tol: float) -> list[tuple]:
    """Drop near-duplicate neighbours and vertices within ``tol`` of their neighbours' chord.

    Compares the first three entries (u, v, height) of each vertex.
    """
    points = list(polygon)
    changed = True
    while changed and len(points) > 1:
        changed = False
        n = len(points)
        for i in range(n):
            p, q = points[i - 1], points[i]
            if math.hypot(q[0] - p[0], q[1] - p[1]) <= tol and abs(q[2] - p[2]) <= tol:
                del points[i]
                changed = True
                break
            if n > 2:
                r = points[(i + 1) % n]
                du, dv = r[0] - p[0], r[1] - p[1]
                length = math.hypot(du, dv)
                if length > tol and abs(du * (q[1] - p[1]) - dv * (q[0] - p[0])) / length <= tol:
                    del points[i]
                    changed = True
                    break
    return points


def closest_between_segments(p0, p1, q0, q1) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Closest points on segments p0–p1 and q0–q1, 3-sequences of floats (Ericson, RTCD §5.1.9)."""
    d1 = [p1[k] - p0[k] for k in range(3)]
    d2 = [q1[k] - q0[k] for k in range(3)]
    r = [p0[k] - q0[k] for k in range(3)]
    a = d1[0] * d1[0] + d1[1] * d1[1] + d1[2] * d1[2]
    e = d2[0] * d2[0] + d2[1] * d2[1] + d2[2] * d2[2]
    f = d2[0] * r[0] + d2[1] * r[1] + d2[2] * r[2]
    c = d1[0] * r[0] + d1[1] * r[1] + d1[2] * r[2]
    b = d1[0] * d2[0] + d1[1] * d2[1] + d1[2] * d2[2]
    denom = a * e - b * b
    s = min(max((b * f - c * e) / denom, 0.0), 1.0) if a > 0.0 and denom > 1e-18 * a * e else 0.0
    t = (b * s + f) / e if e > 0.0 else 0.0
    if t < 0.0:
        t, s = 0.0, (min(max(-c / a, 0.0), 1.0) if a > 0.0 else 0.0)
    elif t > 1.0:
        t, s = 1.0, (min(max((b - c) / a, 0.0), 1.0) if a > 0.0 else 0.0)
    return tuple(p0[k] + s * d1[k] for k in range(3)), tuple(q0[k] + t * d2[k] for k in range(3))


def distinct_rows(points: np.ndarray, tol: float) -> np.ndarray:
    """Indices of the first of each group of rows closer than ``tol`` (stable)."""
    if len(points) < 2:
        return np.arange(len(points))
    d2 = ((points[:, None, :] - points[None, :, :]) ** 2).sum(axis=2)
    close = np.triu(d2 <= tol * tol, k=1)
    return np.flatnonzero(~close.any(axis=0))
