"""cs-mode and sliding-mode enumeration: analytic cases and a brute-force LP oracle."""

from __future__ import annotations

import itertools

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from hidex.contact.frames import contact_frames, contact_jacobians, normal_rows
from hidex.contact.modes import (
    conservative_cs,
    cs_modes,
    cs_modes_of_rows,
    full_modes,
    mode_from_velocity,
    sliding_modes_of,
)
from hidex.scene.types import Contacts


def make_contacts(points, normals) -> Contacts:
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    normals = np.asarray(normals, dtype=float).reshape(-1, 3)
    normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    k = len(points)
    return Contacts(points, normals, np.zeros(k), np.zeros(k, dtype=int))


def cube_on_plane() -> Contacts:
    return make_contacts([[x, y, -0.5] for x in (-0.5, 0.5) for y in (-0.5, 0.5)], [[0, 0, 1]] * 4)


def brute_force_cs_modes(N: np.ndarray) -> set[tuple[int, ...]]:
    """Every m with ∃ξ: N_i ξ = 0 (m_i = 0), N_i ξ ≥ 1 (m_i = 1); one LP per subset (the cone scales)."""
    k = len(N)
    out = set()
    for mode in itertools.product((0, 1), repeat=k):
        eq = [N[i] for i in range(k) if mode[i] == 0]
        ge = [N[i] for i in range(k) if mode[i] == 1]
        res = linprog(
            np.zeros(6),
            A_ub=-np.array(ge) if ge else None,
            b_ub=-np.ones(len(ge)) if ge else None,
            A_eq=np.array(eq) if eq else None,
            b_eq=np.zeros(len(eq)) if eq else None,
            bounds=[(None, None)] * 6,
            method="highs",
        )
        if res.status == 0:
            out.add(mode)
    return out


def test_cube_on_plane_has_ten_modes_all_contacting_first():
    modes = cs_modes(cube_on_plane())
    assert len(modes) == 10
    assert modes[0] == (0, 0, 0, 0)
    assert modes[-1] == (1, 1, 1, 1)
    # 4 edge pivots keep two adjacent corners (corners 0..3 are (-,-), (-,+), (+,-), (+,+)).
    pivots = {m for m in modes if sum(m) == 2}
    assert pivots == {(0, 0, 1, 1), (1, 1, 0, 0), (0, 1, 0, 1), (1, 0, 1, 0)}


def test_no_contacts_and_one_contact():
    assert cs_modes(Contacts.empty()) == [()]
    assert cs_modes(make_contacts([[0, 0, 0]], [[0, 0, 1]])) == [(0,), (1,)]


def test_opposing_normals_on_one_line_are_always_contacting():
    # A peg squeezed between two walls along x: the two wall contacts cannot separate.
    c = make_contacts([[-1, 0, 0], [1, 0, 0]], [[1, 0, 0], [-1, 0, 0]])
    assert cs_modes(c) == [(0, 0)]


def test_peg_in_tight_hole_matches_brute_force():
    pts = [[-1, 0, -1], [1, 0, -1], [0, -1, -1], [0, 1, -1], [0, 0, -2]]
    nrm = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]]
    c = make_contacts(pts, nrm)
    assert set(cs_modes(c)) == brute_force_cs_modes(normal_rows(c.points, c.normals))


def _random_contacts(draw_seed: int, k: int, kind: str) -> Contacts:
    rng = np.random.default_rng(draw_seed)
    if kind == "random":
        pts = rng.uniform(-1, 1, (k, 3))
        nrm = rng.normal(size=(k, 3))
    elif kind == "coplanar":  # all on one face, one normal
        pts = np.column_stack((rng.uniform(-1, 1, (k, 2)), -np.ones(k)))
        nrm = np.tile([0.0, 0.0, 1.0], (k, 1))
    elif kind == "box":  # contacts on the faces of a unit box, inward normals
        axis = rng.integers(0, 3, k)
        sign = rng.choice([-1.0, 1.0], k)
        pts = rng.uniform(-0.5, 0.5, (k, 3))
        pts[np.arange(k), axis] = 0.5 * sign
        nrm = np.zeros((k, 3))
        nrm[np.arange(k), axis] = -sign
    else:  # "duplicates": a few contacts repeated
        base = rng.uniform(-1, 1, (max(1, k // 2), 3))
        bn = rng.normal(size=(len(base), 3))
        idx = rng.integers(0, len(base), k)
        pts, nrm = base[idx], bn[idx]
    return make_contacts(pts, nrm)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 10_000),
    k=st.integers(1, 6),
    kind=st.sampled_from(["random", "coplanar", "box", "duplicates"]),
)
def test_cs_modes_equal_brute_force(seed, k, kind):
    c = _random_contacts(seed, k, kind)
    modes = cs_modes_of_rows(normal_rows(c.points, c.normals))
    assert len(set(modes)) == len(modes)
    assert modes[0] == (0,) * k
    assert set(modes) == brute_force_cs_modes(normal_rows(c.points, c.normals))


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 10_000),
    k=st.integers(7, 10),
    kind=st.sampled_from(["random", "coplanar", "box", "duplicates"]),
)
def test_cs_modes_equal_brute_force_large(seed, k, kind):
    c = _random_contacts(seed, k, kind)
    N = normal_rows(c.points, c.normals)
    assert set(cs_modes_of_rows(N)) == brute_force_cs_modes(N)


def test_normal_rows_are_jacobian_normal_rows_and_frames_align_z():
    rng = np.random.default_rng(3)
    n = rng.normal(size=(50, 3))
    n = np.vstack((n, [[0, 0, 1], [0, 0, -1]]))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    p = rng.uniform(-1, 1, (len(n), 3))
    R = contact_frames(n)
    assert np.allclose(R[:, :, 2], n)
    assert np.allclose(R @ np.transpose(R, (0, 2, 1)), np.eye(3))
    J = contact_jacobians(p, n)
    assert np.allclose(J[:, 2, :], normal_rows(p, n))
    xi = rng.normal(size=6)
    velocity = xi[:3] + np.cross(xi[3:], p)
    assert np.allclose(J @ xi, np.einsum("kji,kj->ki", R, velocity))


def sliding_brute_force(c: Contacts, cs: tuple[int, ...]) -> set[tuple[int, ...]]:
    """All sign patterns of the contacting tangential velocities, one LP each (scaled strictness)."""
    k = len(c)
    J = contact_jacobians(c.points, c.normals)
    contacting = [i for i in range(k) if cs[i] == 0]
    out = set()
    for signs in itertools.product((-1, 0, 1), repeat=2 * len(contacting)):
        eq = [J[i, 2] for i in contacting]
        ge = [J[i, 2] for i in range(k) if cs[i] == 1]
        for j, i in enumerate(contacting):
            for axis in range(2):
                s = signs[2 * j + axis]
                (eq if s == 0 else ge).append(s * J[i, axis] if s else J[i, axis])
        res = linprog(
            np.zeros(6),
            A_ub=-np.array(ge) if ge else None,
            b_ub=-np.ones(len(ge)) if ge else None,
            A_eq=np.array(eq) if eq else None,
            b_eq=np.zeros(len(eq)) if eq else None,
            bounds=[(None, None)] * 6,
            method="highs",
        )
        if res.status == 0:
            ss = [0] * (2 * k)
            for j, i in enumerate(contacting):
                ss[2 * i], ss[2 * i + 1] = signs[2 * j], signs[2 * j + 1]
            out.add(tuple(cs) + tuple(ss))
    return out


def test_sliding_modes_of_a_block_match_brute_force():
    c = make_contacts([[x, 0, -0.5] for x in (-0.5, 0.5)], [[0, 0, 1]] * 2)  # an edge-on block
    for cs in cs_modes(c):
        assert set(sliding_modes_of(c.points, c.normals, cs)) == sliding_brute_force(c, cs)


def test_full_enumeration_contains_the_reference_modes():
    c = cube_on_plane()
    full = full_modes(c, enumerate_sliding=True)
    assert (0,) * 12 in full  # all sticking
    # translating in +x slides every corner along +x of its contact frame
    assert (0, 0, 0, 0) + (1, 0) * 4 in full
    assert set(full_modes(c)) == {m + (0,) * 8 for m in cs_modes(c)}


def test_mode_from_velocity_and_conservative_variants():
    c = cube_on_plane()
    assert mode_from_velocity(c, np.zeros(6)) == (0,) * 12
    assert mode_from_velocity(c, np.array([0, 0, 1.0, 0, 0, 0]))[:4] == (1, 1, 1, 1)
    assert mode_from_velocity(c, np.array([0.5, 0, 0, 0, 0, 0])) == (0, 0, 0, 0) + (1, 0) * 4
    assert conservative_cs((1, 1, 0), (1, 0, 1)) == (1, 0, 0)
