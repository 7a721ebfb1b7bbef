"""The integration fast paths against the slow forms they replaced, on seeded inputs and on
contact sets of the peg_out_hole scene.

Discrete answers (``track``'s matches) must be the same. Floating-point results are compared to
rounding: a fast path computes the same products in another arrangement (``jacobian_normal_rows``
multiplies (1, 3) by (3, 3) where ``contact_jacobians`` multiplies (3, 3) by (3, 3)), and numpy
picks matmul kernels (SIMD width, fused multiply-adds) by CPU, so the two agree bit for bit on
some CPUs and differ in the last bit on others (AVX2 without AVX-512, numpy 2.4). What holds on
every CPU is same-machine determinism: one seed gives one plan, run twice (``test_search.py``),
and a memoised integration follows the fresh one exactly (compared exactly below).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import nnls

from hidex.contact.frames import ALIGNED, contact_frames, contact_jacobians, jacobian_normal_rows
from hidex.geometry.pose import PoseMetric, integrate_twist
from hidex.mechanics.constraints import velocity_constraints
from hidex.mechanics.integrate import Integrator, track
from hidex.mechanics.projection import cs_velocity_constraints, null_space_projector, project_velocity
from hidex.scenario import load
from hidex.scene import Scene
from hidex.scene.types import Contacts


def track_all_pairs(old: Contacts, new: Contacts, distance: float, cos: float) -> list[int] | None:
    """The numpy all-pairs ``track`` the plain-float one replaced (the slow path)."""
    if len(new) == 0:
        return []
    if len(old) == 0:
        return None
    close = np.linalg.norm(new.points[:, None, :] - old.points[None, :, :], axis=2) < distance
    aligned = new.normals @ old.normals.T > cos
    match = close & aligned & (new.parts[:, None] == old.parts[None, :])
    if not np.all(match.any(axis=1)):
        return None
    return [int(i) for i in np.argmax(match, axis=1)]


def frames_closed_form(normals: np.ndarray) -> np.ndarray:
    """``contact_frames`` as it was: the closed form on every row, then the ±z rows overwritten."""
    n = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    x, y, z = n[:, 0], n[:, 1], n[:, 2]
    s2 = x * x + y * y
    aligned = s2 < ALIGNED * ALIGNED
    one_plus_z = np.where(z >= 0.0, 1.0 + z, s2 / np.maximum(1.0 - z, 1e-300))
    inv = np.where(aligned, 0.0, 1.0 / np.where(aligned, 1.0, one_plus_z))
    R = np.empty((len(n), 3, 3))
    R[:, 0, 0], R[:, 1, 0], R[:, 2, 0] = 1.0 - x * x * inv, -x * y * inv, -x
    R[:, 0, 1], R[:, 1, 1], R[:, 2, 1] = -x * y * inv, 1.0 - y * y * inv, -y
    R[:, :, 2] = n
    if np.any(aligned):
        R[aligned] = np.where(z[aligned, None, None] > 0, np.eye(3), np.diag([-1.0, 1.0, -1.0]))
    return R


EPS = np.finfo(float).eps


def assert_equal_to_rounding(a, b, scale: float = 1.0) -> None:
    """Equal to within a few units in the last place of ``scale``, the largest term summed.

    The entries are sums of two or three products of a unit normal with points of size at most
    ``scale``: rearranged or fused, each sum changes by at most ~2 ulp of ``scale``; 16 ulp leaves
    room and is still 10⁻¹⁵ relative, far below any threshold the planner decides by.
    """
    np.testing.assert_allclose(a, b, rtol=0.0, atol=16 * EPS * max(1.0, scale))


def _scale(points: np.ndarray) -> float:
    return float(np.abs(points).max(initial=0.0))


def random_normals(rng: np.random.Generator, k: int) -> np.ndarray:
    """Unit-ish normals, a third of the sets near ±z (the frames' special case), some exactly on it."""
    n = rng.normal(size=(k, 3))
    if rng.random() < 0.35:
        n[:, :2] *= rng.choice([0.0, 1e-9, 1e-7, 1e-6, 1e-3])
    return n


@pytest.fixture(scope="module")
def peg_contact_sets() -> list[Contacts]:
    """Contact sets of the peg among the five boxes of peg_out_hole, at seeded poses around its start."""
    scenario = load("peg_out_hole")
    scene = Scene.from_scenario(scenario)
    rng = np.random.default_rng(5)
    out = []
    for _ in range(300):
        xi = np.concatenate((rng.normal(scale=0.01, size=3), rng.normal(scale=0.02, size=3)))
        c = scene.contacts(integrate_twist(scenario.start, xi))
        if len(c):
            out.append(c)
    assert len(out) > 200
    return out


def test_track_equals_the_all_pairs_form():
    rng = np.random.default_rng(0)
    for _ in range(3000):
        k_old, k_new = int(rng.integers(0, 9)), int(rng.integers(0, 9))
        old = Contacts(rng.normal(scale=0.1, size=(k_old, 3)), random_normals(rng, k_old), np.zeros(k_old),
                       rng.integers(0, 3, k_old))
        # New contacts: perturbed copies of old ones (matches, near the thresholds) and strangers.
        pick = rng.integers(0, max(k_old, 1), k_new)
        points = rng.normal(scale=0.1, size=(k_new, 3))
        normals = random_normals(rng, k_new)
        parts = rng.integers(0, 3, k_new)
        if k_old:
            copy = rng.random(k_new) < 0.8
            points[copy] = old.points[pick[copy]] + rng.normal(scale=0.05, size=(int(copy.sum()), 3))
            normals[copy] = old.normals[pick[copy]] + rng.normal(scale=0.3, size=(int(copy.sum()), 3))
            parts[copy] = old.parts[pick[copy]]
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        new = Contacts(points, normals, np.zeros(k_new), parts)
        assert track(old, new, 0.1, 0.85) == track_all_pairs(old, new, 0.1, 0.85)
        assert track(old, new, 0.25, 0.3) == track_all_pairs(old, new, 0.25, 0.3)


def test_track_on_scene_contacts(peg_contact_sets):
    for old, new in zip(peg_contact_sets, peg_contact_sets[1:]):
        for old_set, new_set in ((old, new), (old, old)):
            assert track(old_set, new_set, 0.1, 0.85) == track_all_pairs(old_set, new_set, 0.1, 0.85)


def test_frames_and_jacobian_normal_rows_equal_the_full_forms_to_rounding(peg_contact_sets):
    rng = np.random.default_rng(1)
    sets = [(c.points, c.normals) for c in peg_contact_sets]
    for _ in range(2000):
        k = int(rng.integers(0, 12))
        sets.append((rng.normal(scale=rng.choice([0.01, 1.0, 10.0]), size=(k, 3)), random_normals(rng, k)))
    for points, normals in sets:
        scale = _scale(points)
        assert_equal_to_rounding(contact_frames(normals), frames_closed_form(normals))
        assert_equal_to_rounding(jacobian_normal_rows(points, normals), contact_jacobians(points, normals)[:, 2], scale)
        fresh = Contacts(points, normals, np.zeros(len(points)), np.zeros(len(points), dtype=int))
        assert_equal_to_rounding(fresh.jacobian_normal_rows, fresh.jacobians[:, 2], scale)


def test_cs_constraints_and_projection_equal_the_general_path(peg_contact_sets):
    rng = np.random.default_rng(2)
    for c in peg_contact_sets:
        k = len(c)
        scale = _scale(c.points)
        mode = tuple(int(v) for v in rng.integers(0, 2, k))
        for a, b in zip(cs_velocity_constraints(c, mode), velocity_constraints(c, mode)):
            assert a.shape == b.shape  # the same rows kept
            assert_equal_to_rounding(a, b, scale)
        xi = rng.normal(size=6)
        A, G = velocity_constraints(c, mode)
        P = null_space_projector(A)
        z = P @ xi
        if len(G) and not np.all(G @ P @ z >= 0.0):
            lam, _ = nnls(-(G @ P).T, z)
            z = z + (G @ P).T @ lam
        # through an SVD and a least-squares solve, rounding in the rows grows with the conditioning
        # of these small (at most 12 × 6), well-scaled systems: 1e-12 of the twist's size allows it
        np.testing.assert_allclose(project_velocity(xi, c, mode), z, rtol=0.0, atol=1e-12 * np.linalg.norm(xi))
        np.testing.assert_array_equal(project_velocity(xi, c, list(mode)), project_velocity(xi, c, mode))


def test_the_contact_memo_asks_each_pose_once_and_changes_no_path():
    scenario = load("peg_out_hole")
    scene = Scene.from_scenario(scenario)
    asked: list[bytes] = []

    def source(pose):
        asked.append(pose.tobytes())
        return scene.contacts(pose)

    metric = PoseMetric(1.0, 1.0, 1.0)
    memoised = Integrator(source, metric)
    start = np.asarray(scenario.start, dtype=float)
    c0 = scene.contacts(start)
    rng = np.random.default_rng(3)
    for _ in range(5):
        target = start.copy()
        target[:3] += rng.uniform(-1.0, 1.0, 3)
        mode = tuple(int(v) for v in rng.integers(0, 2, len(c0)))
        first = memoised.run(start, target, c0, mode)
        calls = len(asked)
        again = memoised.run(start, target, c0, mode)
        assert len(asked) == calls  # every pose of the repeat came from the memo
        fresh = Integrator(scene.contacts, metric).run(start, target, c0, mode)
        for path in (first.path, again.path):
            assert len(path) == len(fresh.path)
            assert all(np.array_equal(a, b) for a, b in zip(path, fresh.path))
    assert len(asked) == len(set(asked))
    shared = memoised.contacts_at(start)
    with pytest.raises(ValueError):
        shared.distances[0] = 1.0  # shared sets are read-only
