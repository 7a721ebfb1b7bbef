"""Analytic box–box contact manifolds: separating-axis test plus face clipping.

The separating-axis test runs over the 15 axes (3 + 3 face normals, 9 edge–edge
crosses) for all candidate environment boxes at once in numpy (Gottschalk's OBB
formulas, in each environment box's frame). The winning axis gives the normal and
depth: a face axis clips the incident face against the reference face
(Sutherland–Hodgman) and keeps the vertices inside the touch band; an edge axis
gives one point. python-fcl's box–box routine caps the manifold at 4 points (a box
yawed 45° on a block has 8), so this is written here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hidex.scene.bodies import FACE_CORNER_SIGNS
from hidex.scene.clipping import clip, closest_between_segments, simplify

EDGE_BIAS = 0.05  # an edge axis must beat the best face axis by 5 % of its depth (stable face normals)
PARALLEL_EDGES = 1e-6  # |e_i × a_j| below this: parallel edges, the face axes cover them

_I = np.repeat(np.arange(3), 3)  # edge-axis pairs (environment edge i, object edge j)
_J = np.tile(np.arange(3), 3)
_I1, _I2, _J1, _J2 = (_I + 1) % 3, (_I + 2) % 3, (_J + 1) % 3, (_J + 2) % 3


@dataclass(frozen=True)
class BoxParts:
    """The environment boxes, stacked for the vectorised test."""

    index: np.ndarray  # (M,) part index in the scene
    rotations: np.ndarray  # (M, 3, 3)
    centres: np.ndarray  # (M, 3)
    halves: np.ndarray  # (M, 3)


@dataclass(frozen=True)
class Separation:
    """Per candidate pair: the chosen axis and its signed separation (negative = depth)."""

    kind: np.ndarray  # 0 environment face, 1 object face, 2 edge pair
    axis: np.ndarray  # face axis 0..2, or edge pair 0..8 (i*3 + j)
    value: np.ndarray  # separation along the axis
    deepest: np.ndarray  # unbiased best separation over all 15 axes (-depth when penetrating)
    rel: np.ndarray  # (k, 3, 3) object axes in each environment-box frame
    t: np.ndarray  # (k, 3) object centre in each environment-box frame


def separation(R_o: np.ndarray, c_o: np.ndarray, a: np.ndarray, parts: BoxParts, rows: np.ndarray, tol: float) -> Separation:
    """Separating-axis test of the object box against the environment boxes ``rows``."""
    Re, b = parts.rotations[rows], parts.halves[rows]
    rel = np.einsum("nji,jk->nik", Re, R_o)
    t = np.einsum("nji,nj->ni", Re, c_o - parts.centres[rows])
    absr = np.abs(rel)
    sep_env = np.abs(t) - b - absr @ a
    t_obj = np.einsum("ni,nij->nj", t, rel)
    sep_obj = np.abs(t_obj) - np.einsum("ni,nij->nj", b, absr) - a
    r_ij = rel[:, _I, _J]
    cross = np.sqrt(np.maximum(0.0, 1.0 - r_ij * r_ij))
    dist = np.abs(t[:, _I2] * rel[:, _I1, _J] - t[:, _I1] * rel[:, _I2, _J])
    radius = b[:, _I1] * absr[:, _I2, _J] + b[:, _I2] * absr[:, _I1, _J]
    radius += a[_J1] * absr[:, _I, _J2] + a[_J2] * absr[:, _I, _J1]
    with np.errstate(divide="ignore", invalid="ignore"):
        sep_edge = np.where(cross > PARALLEL_EDGES, (dist - radius) / cross, -np.inf)

    n = len(rows)
    lanes = np.arange(n)
    env_axis, obj_axis, edge_axis = sep_env.argmax(axis=1), sep_obj.argmax(axis=1), sep_edge.argmax(axis=1)
    best_env, best_obj, best_edge = sep_env[lanes, env_axis], sep_obj[lanes, obj_axis], sep_edge[lanes, edge_axis]
    use_obj = best_obj > best_env + tol  # ties go to the environment face: normals are its face normals
    kind = np.where(use_obj, 1, 0)
    axis = np.where(use_obj, obj_axis, env_axis)
    value = np.where(use_obj, best_obj, best_env)
    use_edge = best_edge > value + EDGE_BIAS * np.abs(value) + tol
    return Separation(
        kind=np.where(use_edge, 2, kind),
        axis=np.where(use_edge, edge_axis, axis),
        value=np.where(use_edge, best_edge, value),
        deepest=np.maximum(np.maximum(best_env, best_obj), best_edge),
        rel=rel,
        t=t,
    )


def _rectangle(hu: float, hv: float) -> list[tuple[float, float, float]]:
    return [(1.0, 0.0, hu), (-1.0, 0.0, hu), (0.0, 1.0, hv), (0.0, -1.0, hv)]


def manifold(
    a: np.ndarray, b: np.ndarray, rel: np.ndarray, t: np.ndarray, kind: int, axis: int, touch: float, tol: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Object-frame (points, normals, distances) for one pair, from its separating axis."""
    if kind == 0:
        return _environment_face(a, b, rel, t, axis, touch, tol)
    if kind == 1:
        return _object_face(a, b, rel, t, axis, touch, tol)
    return _edge_pair(a, b, rel, t, axis // 3, axis % 3, touch)


def _environment_face(a, b, rel, t, i, touch, tol):
    """Reference: the environment face ±e_i (its frame); incident: the object's most opposed face."""
    s = 1.0 if t[i] >= 0.0 else -1.0
    j = int(np.argmax(np.abs(rel[i])))
    sigma = -1.0 if s * rel[i, j] > 0.0 else 1.0
    corners = t + (FACE_CORNER_SIGNS[(j, sigma)] * a) @ rel.T  # incident face in the environment frame
    i1, i2 = (i + 1) % 3, (i + 2) % 3
    subject = [(float(x[i1]), float(x[i2]), float(s * x[i] - b[i])) for x in corners]
    kept = [p for p in simplify(clip(subject, _rectangle(b[i1], b[i2]), tol), tol) if p[2] <= touch]
    if not kept:
        return _empty()
    pts = np.array(kept)
    x = np.empty((len(kept), 3))
    x[:, i1], x[:, i2], x[:, i] = pts[:, 0], pts[:, 1], s * (b[i] + pts[:, 2])
    normal = s * rel[i]
    return (x - t) @ rel, np.tile(normal, (len(kept), 1)), pts[:, 2]


def _object_face(a, b, rel, t, j, touch, tol):
    """Reference: the object face facing the environment box; incident: that box's most opposed face."""
    t_obj = t @ rel  # object centre relative to the box, object axes
    s = 1.0 if t_obj[j] >= 0.0 else -1.0  # the object's face -s·e_j faces the box
    i = int(np.argmax(np.abs(rel[:, j])))
    sigma = 1.0 if s * rel[i, j] > 0.0 else -1.0
    corners = (FACE_CORNER_SIGNS[(i, sigma)] * b - t) @ rel  # incident face in the object frame
    j1, j2 = (j + 1) % 3, (j + 2) % 3
    subject = [(float(y[j1]), float(y[j2]), float(-s * y[j] - a[j])) for y in corners]
    kept = [p for p in simplify(clip(subject, _rectangle(a[j1], a[j2]), tol), tol) if p[2] <= touch]
    if not kept:
        return _empty()
    pts = np.array(kept)
    y = np.empty((len(kept), 3))
    y[:, j1], y[:, j2], y[:, j] = pts[:, 0], pts[:, 1], -s * a[j]
    normal = np.zeros(3)
    normal[j] = s
    return y, np.tile(normal, (len(kept), 1)), pts[:, 2]


def _edge_pair(a, b, rel, t, i, j, touch):
    """Edge–edge: one point, the object's edge point closest to the environment edge."""
    n = np.cross(np.eye(3)[i], rel[:, j])
    n /= np.linalg.norm(n)
    if n @ t < 0.0:
        n = -n
    toward = -(n @ rel)  # direction to the environment box, object axes
    corner = np.where(toward < 0.0, -a, a)
    corner[j] = 0.0
    obj_mid = t + rel @ corner
    corner_env = np.where(n < 0.0, -b, b)
    corner_env[i] = 0.0
    env_dir = np.zeros(3)
    env_dir[i] = b[i]
    p_obj, p_env = closest_between_segments(
        obj_mid - a[j] * rel[:, j], obj_mid + a[j] * rel[:, j], corner_env - env_dir, corner_env + env_dir
    )
    d = float(n @ (p_obj - p_env))
    if d > touch:
        return _empty()
    return ((p_obj - t) @ rel)[None], (n @ rel)[None], np.array([d])


def _empty() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0)
