"""Mode constraints: the velocity rows and the friction-cone generators of a contact mode (docs/algorithm.md §4.4).

Velocities: a mode turns each contact into equality rows A ξ = 0 and inequality rows
G ξ ≥ 0 on the body twist. Forces: each contact that carries load contributes a cone of
contact forces; we write every such cone by its generators, so a wrench is W λ with
λ ≥ 0. That form is exactly the reference's constraint set (inscribed 4-facet pyramid for
sticking, the [0.99, 1.01]·μ band for sliding) and turns every force check into a small
non-negative least-squares or LP problem with no modelling-layer overhead.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hidex.contact.frames import contact_frames
from hidex.scene.types import Contacts

SLIDING_BAND = (0.99, 1.01)  # sliding friction magnitude band, × μ f_n (reference)


def velocity_constraints(contacts: Contacts, mode: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """(A, G) with A ξ = 0 and G ξ ≥ 0 for a cs-only (k) or full (3k) mode. All-zero rows dropped."""
    k = len(contacts)
    if k == 0:
        return np.zeros((0, 6)), np.zeros((0, 6))
    J = contacts.jacobians
    eq: list[np.ndarray] = []
    ineq: list[np.ndarray] = []
    full = len(mode) == 3 * k
    for i in range(k):
        normal = J[i, 2]
        if mode[i] == 1:
            ineq.append(normal)
            continue
        if not full:
            eq.append(normal)
            continue
        s = mode[k + 2 * i : k + 2 * i + 2]
        eq.append(normal)
        for axis in range(2):
            if s[axis] == 0:
                eq.append(J[i, axis])
            else:
                ineq.append(s[axis] * J[i, axis])
    A = np.array(eq).reshape(-1, 6)
    G = np.array(ineq).reshape(-1, 6)
    return A[np.any(A != 0, axis=1)], G[np.any(G != 0, axis=1)]


@dataclass(frozen=True)
class Generators:
    """Generators of the contact-force cones: the object wrench is ``wrenches @ λ`` with λ ≥ 0.

    Column j is a force ``forces[j]`` (object frame) applied at the contact ``owner[j]``;
    keeping the forces and owners lets Level 3 read the contact forces off the same λ.
    """

    wrenches: np.ndarray  # (6, n)
    forces: np.ndarray  # (n, 3)
    owner: np.ndarray  # (n,) contact index

    @staticmethod
    def empty() -> "Generators":
        return Generators(np.zeros((6, 0)), np.zeros((0, 3)), np.zeros(0, dtype=int))

    def __len__(self) -> int:
        return len(self.owner)

    def contact_forces(self, lam: np.ndarray, count: int) -> np.ndarray:
        """Net force (count, 3) on each contact for generator weights λ."""
        out = np.zeros((count, 3))
        np.add.at(out, self.owner, self.forces * lam[:, None])
        return out


def cross_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (n, 3) arrays; ~5× faster than ``np.cross`` for small n."""
    i, j = [1, 2, 0], [2, 0, 1]
    return a[:, i] * b[:, j] - a[:, j] * b[:, i]


def _from_forces(points: np.ndarray, forces: np.ndarray, owner: np.ndarray) -> Generators:
    return Generators(np.vstack((forces.T, cross_rows(points[owner], forces).T)), forces, owner)


def sticking_generators(points: np.ndarray, normals: np.ndarray, mu: float | np.ndarray) -> Generators:
    """Edges of the inscribed pyramids |f_x| + |f_y| ≤ μ f_n (n ± μ t1, n ± μ t2) of m sticking contacts.

    ``mu`` may be one coefficient or one per contact.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    m = len(points)
    if m == 0:
        return Generators.empty()
    R = contact_frames(normals)
    mu_col = np.broadcast_to(np.asarray(mu, dtype=float), (m,))[:, None]
    t1, t2, n = R[:, :, 0] * mu_col, R[:, :, 1] * mu_col, R[:, :, 2]
    edges = np.stack((n + t1, n - t1, n + t2, n - t2), axis=1).reshape(4 * m, 3)
    owner = np.repeat(np.arange(m), 4)
    return Generators(np.vstack((edges.T, cross_rows(points[owner], edges).T)), edges, owner)


def _sliding_forces(frame: np.ndarray, s: tuple[int, int], mu: float, velocity: np.ndarray | None = None) -> np.ndarray:
    """Object-frame force generators (g, 3) of a contact sliding with tangential velocity signs ``s``.

    Friction opposes the sliding direction: f = f_n n - f1 g1 - f2 g2 with the unit
    generators g of the sliding direction and 0.99 μ f_n ≤ f1 + f2 ≤ 1.01 μ f_n; the
    cone is spanned by f_n = 1 with (f1, f2) at the corners of that band. That is the
    reference's quadrant: friction anywhere between the two axes the signs name. With the
    contact's tangential ``velocity`` (2,) Coulomb's law is exact instead: friction lies
    along -velocity, so a contact sliding mostly along one axis cannot push along the other.
    """
    if velocity is not None:
        speed = float(np.hypot(velocity[0], velocity[1]))
        if speed > 0.0:
            d = (velocity[0] * frame[:, 0] + velocity[1] * frame[:, 1]) / speed
            return np.array([frame[:, 2] - b * mu * d for b in SLIDING_BAND])
    dirs = [s[axis] * frame[:, axis] for axis in range(2) if s[axis]]
    return np.array([frame[:, 2] - b * mu * d for d in dirs for b in SLIDING_BAND])


def environment_generators(contacts: Contacts, full_mode: tuple[int, ...], mu: float,
                           sticking_mu: float | None = None, twist: np.ndarray | None = None) -> Generators:
    """Force-cone generators of the loaded environment contacts in a full (3k) or cs-only (k) mode.

    A cs-only mode loads every contacting contact as sticking; separating contacts carry nothing.
    ``sticking_mu`` (default ``mu``) is the cone sticking contacts may use: a planner keeping a
    margin from slipping asks for less than μ there, while sliding friction is μ itself.
    With the body ``twist``, sliding friction opposes each contact's own velocity (Coulomb)
    rather than filling the quadrant of its signs (the reference).
    """
    stick_mu = mu if sticking_mu is None else sticking_mu
    k = len(contacts)
    if k == 0:
        return Generators.empty()
    cs = np.asarray(full_mode[:k])
    ss = np.asarray(full_mode[k:], dtype=int).reshape(k, 2) if len(full_mode) == 3 * k else np.zeros((k, 2), int)
    sticking = np.flatnonzero((cs == 0) & ~np.any(ss != 0, axis=1))
    sliding = np.flatnonzero((cs == 0) & np.any(ss != 0, axis=1))
    if len(sliding) == 0:
        g = sticking_generators(contacts.points[sticking], contacts.normals[sticking], stick_mu)
        return Generators(g.wrenches, g.forces, sticking[g.owner])
    frames = contacts.frames
    mu_edges = sticking_generators(contacts.points[sticking], contacts.normals[sticking], stick_mu)
    velocity = None if twist is None else contacts.jacobians[sliding, :2] @ np.asarray(twist, dtype=float)
    forces = [mu_edges.forces] + [
        _sliding_forces(frames[i], tuple(ss[i]), mu, None if velocity is None else velocity[j])
        for j, i in enumerate(sliding)
    ]
    owner = [sticking[mu_edges.owner]] + [np.full(len(f), i) for i, f in zip(sliding, forces[1:])]
    return _from_forces(contacts.points, np.vstack(forces), np.concatenate(owner))
