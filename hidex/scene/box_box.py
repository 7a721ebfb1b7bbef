"""Analytic box–box contact manifolds: separating-axis test plus face clipping.

python-fcl's box–box routine caps the manifold at 4 points (a box yawed 45° on a
block has 8), so this is written here. The separating-axis test covers all 15 axes
(3 + 3 face normals, 9 edge–edge crosses; Gottschalk's OBB formulas in the
environment box's frame) and stops at the first axis that separates the pair by more
than the touch band. The winning axis gives the normal and depth: a face axis clips
the incident face against the reference face (Sutherland–Hodgman) and keeps the
vertices inside the band; an edge axis gives one point.

This is the planner's hottest path, and numpy loses here: a pair needs ~40 array
operations on 3×3 data, ~1 µs of call overhead each, where the same test in plain
floats takes ~10 µs and usually exits after the first axis. So it works on tuples.
Rotations are row-major 3×3 tuples of rows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from hidex.scene.clipping import clip, closest_between_segments, simplify

EDGE_BIAS = 0.05  # an edge axis must beat the best face axis by 5 % of its depth (stable face normals)
PARALLEL_EDGES = 1e-6  # |e_i × a_j| below this: parallel edges, which the face axes already cover
SQUARE = ((-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0))  # face corners, in cyclic order

Vec = tuple[float, float, float]
Mat = tuple[Vec, Vec, Vec]


@dataclass(frozen=True)
class BoxPart:
    """One environment box: part index, rotation (rows), centre, half extents."""

    index: int
    R: Mat
    c: Vec
    half: Vec
    aligned: bool  # R is the identity (every reference task): skip the change of frame


@dataclass(frozen=True)
class Axis:
    """The chosen separating axis of a pair and the pair's relative placement."""

    kind: int  # 0 environment face, 1 object face, 2 edge pair
    axis: int  # face axis 0..2, or edge pair i*3 + j (environment edge i, object edge j)
    value: float  # signed separation along it (negative: penetration depth)
    deepest: float  # the unbiased best separation over all 15 axes
    rel: Mat  # object axes in the box frame: rel[i][j] = e_i · a_j
    t: Vec  # object centre in the box frame


def relative(R_o: Mat, c_o: Vec, part: BoxPart) -> tuple[Mat, Vec]:
    """The object's rotation and centre in the box's frame."""
    d = (c_o[0] - part.c[0], c_o[1] - part.c[1], c_o[2] - part.c[2])
    if part.aligned:
        return R_o, d
    E = part.R
    rel = tuple(
        tuple(E[0][i] * R_o[0][j] + E[1][i] * R_o[1][j] + E[2][i] * R_o[2][j] for j in range(3)) for i in range(3)
    )
    return rel, tuple(E[0][i] * d[0] + E[1][i] * d[1] + E[2][i] * d[2] for i in range(3))


# Per edge pair (environment edge i, object edge j), flat indices into rel (row-major):
# (i·3+j, i1·3+j, i2·3+j, i·3+j1, i·3+j2, i1, i2, j1, j2) with i1, i2, j1, j2 the next axes.
_EDGES = tuple(
    (3 * i + j, 3 * ((i + 1) % 3) + j, 3 * ((i + 2) % 3) + j, 3 * i + (j + 1) % 3, 3 * i + (j + 2) % 3,
     (i + 1) % 3, (i + 2) % 3, (j + 1) % 3, (j + 2) % 3)
    for i in range(3) for j in range(3)
)


def separating_axis(R_o: Mat, c_o: Vec, a: Vec, part: BoxPart, limit: float, tol: float) -> Axis | None:
    """The pair's contact axis, or None as soon as some axis separates it by more than ``limit``."""
    rel, t = relative(R_o, c_o, part)
    b = part.half
    r = rel[0] + rel[1] + rel[2]
    q = [abs(v) for v in r]
    a0, a1, a2 = a
    b0, b1, b2 = b
    t0, t1, t2 = t
    env = (
        abs(t0) - b0 - a0 * q[0] - a1 * q[1] - a2 * q[2],
        abs(t1) - b1 - a0 * q[3] - a1 * q[4] - a2 * q[5],
        abs(t2) - b2 - a0 * q[6] - a1 * q[7] - a2 * q[8],
    )
    obj = (
        abs(t0 * r[0] + t1 * r[3] + t2 * r[6]) - a0 - b0 * q[0] - b1 * q[3] - b2 * q[6],
        abs(t0 * r[1] + t1 * r[4] + t2 * r[7]) - a1 - b0 * q[1] - b1 * q[4] - b2 * q[7],
        abs(t0 * r[2] + t1 * r[5] + t2 * r[8]) - a2 - b0 * q[2] - b1 * q[5] - b2 * q[8],
    )
    best_env, best_obj = max(env), max(obj)
    if best_env > limit or best_obj > limit:
        return None
    best_edge, edge_axis = -math.inf, 0
    for k, (ij, i1j, i2j, ij1, ij2, i1, i2, j1, j2) in enumerate(_EDGES):
        cross = 1.0 - r[ij] * r[ij]
        if cross <= PARALLEL_EDGES * PARALLEL_EDGES:
            continue
        dist = abs(t[i2] * r[i1j] - t[i1] * r[i2j])
        s = (dist - b[i1] * q[i2j] - b[i2] * q[i1j] - a[j1] * q[ij2] - a[j2] * q[ij1]) / math.sqrt(cross)
        if s > best_edge:
            if s > limit:
                return None
            best_edge, edge_axis = s, k
    deepest = max(best_env, best_obj, best_edge)
    if best_obj > best_env + tol:  # ties go to the environment face: normals are its face normals
        kind, axis, value = 1, obj.index(best_obj), best_obj
    else:
        kind, axis, value = 0, env.index(best_env), best_env
    if best_edge > value + EDGE_BIAS * abs(value) + tol:
        kind, axis, value = 2, edge_axis, best_edge
    return Axis(kind, axis, value, deepest, rel, t)


def manifold(a: Vec, b: Vec, found: Axis, touch: float, tol: float) -> tuple[list[tuple[Vec, float]], Vec]:
    """([(object-frame point, signed distance)], object-frame normal) of one pair."""
    if found.kind == 0:
        return _environment_face(a, b, found.rel, found.t, found.axis, touch, tol)
    if found.kind == 1:
        return _object_face(a, b, found.rel, found.t, found.axis, touch, tol)
    return _edge_pair(a, b, found.rel, found.t, found.axis // 3, found.axis % 3, touch)


def _environment_face(a, b, rel, t, i, touch, tol):
    """Reference: the box face ±e_i; incident: the object's most opposed face, clipped to it.

    Each clip vertex carries (u, v, height, object-frame x, y, z); clipping interpolates
    them all, so the kept points are exact points of the object's face.
    """
    row = rel[i]
    s = 1.0 if t[i] >= 0.0 else -1.0
    j = 0 if abs(row[0]) >= abs(row[1]) and abs(row[0]) >= abs(row[2]) else (1 if abs(row[1]) >= abs(row[2]) else 2)
    sigma = -1.0 if s * row[j] > 0.0 else 1.0
    j1, j2 = (j + 1) % 3, (j + 2) % 3
    i1, i2 = (i + 1) % 3, (i + 2) % 3
    # The face centre and its two half-edge vectors, in (u, v, height) and in object coordinates.
    r1, r2, ri = rel[i1], rel[i2], rel[i]
    centre = (t[i1] + r1[j] * sigma * a[j], t[i2] + r2[j] * sigma * a[j], s * (t[i] + ri[j] * sigma * a[j]) - b[i])
    du = (r1[j1] * a[j1], r2[j1] * a[j1], s * ri[j1] * a[j1])
    dv = (r1[j2] * a[j2], r2[j2] * a[j2], s * ri[j2] * a[j2])
    subject = []
    for su, sv in SQUARE:
        y = [0.0, 0.0, 0.0]
        y[j], y[j1], y[j2] = sigma * a[j], su * a[j1], sv * a[j2]
        subject.append(
            (centre[0] + su * du[0] + sv * dv[0], centre[1] + su * du[1] + sv * dv[1],
             centre[2] + su * du[2] + sv * dv[2], y[0], y[1], y[2])
        )
    normal = (s * row[0], s * row[1], s * row[2])
    kept = simplify(clip(subject, _rectangle(b[i1], b[i2]), tol), tol)
    return [((p[3], p[4], p[5]), p[2]) for p in kept if p[2] <= touch], normal


def _object_face(a, b, rel, t, j, touch, tol):
    """Reference: the object face facing the box; incident: the box's most opposed face."""
    t_obj = [t[0] * rel[0][k] + t[1] * rel[1][k] + t[2] * rel[2][k] for k in range(3)]
    s = 1.0 if t_obj[j] >= 0.0 else -1.0  # the object's face −s·e_j faces the box
    i = max(range(3), key=lambda k: abs(rel[k][j]))
    sigma = 1.0 if s * rel[i][j] > 0.0 else -1.0
    i1, i2 = (i + 1) % 3, (i + 2) % 3
    j1, j2 = (j + 1) % 3, (j + 2) % 3
    subject = []
    for su, sv in SQUARE:
        x = [0.0, 0.0, 0.0]
        x[i], x[i1], x[i2] = sigma * b[i] - t[i], su * b[i1] - t[i1], sv * b[i2] - t[i2]
        y = [x[0] * rel[0][k] + x[1] * rel[1][k] + x[2] * rel[2][k] for k in range(3)]
        subject.append((y[j1], y[j2], -s * y[j] - a[j]))
    kept = simplify(clip(subject, _rectangle(a[j1], a[j2]), tol), tol)
    out = []
    for u, v, h in kept:
        if h <= touch:
            y = [0.0, 0.0, 0.0]
            y[j], y[j1], y[j2] = -s * a[j], u, v
            out.append(((y[0], y[1], y[2]), h))
    normal = [0.0, 0.0, 0.0]
    normal[j] = s
    return out, (normal[0], normal[1], normal[2])


def _edge_pair(a, b, rel, t, i, j, touch):
    """Edge–edge: one point, the object's edge point closest to the box edge."""
    col = (rel[0][j], rel[1][j], rel[2][j])  # object edge direction, box frame
    n = [0.0, 0.0, 0.0]  # e_i × col
    i1, i2 = (i + 1) % 3, (i + 2) % 3
    n[i1], n[i2] = -col[i2], col[i1]
    length = math.hypot(n[i1], n[i2])
    sign = 1.0 if n[0] * t[0] + n[1] * t[1] + n[2] * t[2] >= 0.0 else -1.0
    n = [sign * v / length for v in n]
    toward = [-(n[0] * rel[0][k] + n[1] * rel[1][k] + n[2] * rel[2][k]) for k in range(3)]  # object axes
    corner = [(-a[k] if toward[k] < 0.0 else a[k]) if k != j else 0.0 for k in range(3)]
    mid = [t[k] + rel[k][0] * corner[0] + rel[k][1] * corner[1] + rel[k][2] * corner[2] for k in range(3)]
    p0 = tuple(mid[k] - a[j] * col[k] for k in range(3))
    p1 = tuple(mid[k] + a[j] * col[k] for k in range(3))
    env_mid = [(-b[k] if n[k] < 0.0 else b[k]) if k != i else 0.0 for k in range(3)]
    q0, q1 = list(env_mid), list(env_mid)
    q0[i], q1[i] = -b[i], b[i]
    p, q = closest_between_segments(p0, p1, tuple(q0), tuple(q1))
    d = sum(n[k] * (p[k] - q[k]) for k in range(3))
    if d > touch:
        return [], (0.0, 0.0, 0.0)
    local = tuple(sum((p[k] - t[k]) * rel[k][m] for k in range(3)) for m in range(3))
    normal = tuple(sum(n[k] * rel[k][m] for k in range(3)) for m in range(3))
    return [(local, d)], normal


def _rectangle(hu: float, hv: float) -> list[tuple[float, float, float]]:
    return [(1.0, 0.0, hu), (-1.0, 0.0, hu), (0.0, 1.0, hv), (0.0, -1.0, hv)]
