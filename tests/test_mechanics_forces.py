"""Force checks and velocity projection: analytic cases and independent LP/QP oracles."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog, minimize

from hidex.contact.frames import contact_jacobians
from hidex.mechanics.forces import (
    ForceProblem,
    balances_within,
    force_closure,
    optimal_forces,
    quasidynamic,
    quasidynamic_with,
    quasistatic,
)
from hidex.mechanics.projection import project_velocity
from hidex.scene.types import Contacts

GRAVITY = np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])
NONE = np.zeros((0, 3))


def make_contacts(points, normals) -> Contacts:
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    normals = np.asarray(normals, dtype=float).reshape(-1, 3)
    normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    return Contacts(points, normals, np.zeros(len(points)), np.zeros(len(points), dtype=int))


def cube_on_plane() -> Contacts:
    return make_contacts([[x, y, -0.5] for x in (-0.5, 0.5) for y in (-0.5, 0.5)], [[0, 0, 1]] * 4)


def patch(point, normal, r=0.1):
    """Three points on a circle of radius r around ``point`` in the plane normal to ``normal``."""
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    t1 = np.cross(n, [0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.cross(n, [1.0, 0.0, 0.0])
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    pts = [np.asarray(point) + r * (np.cos(a) * t1 + np.sin(a) * t2) for a in (0.0, 2.0944, 4.1888)]
    return np.array(pts), np.tile(n, (3, 1))


def problem(env, mode, fingers=(NONE, NONE), wrench=GRAVITY, mu_env=0.5, mu_robot=0.8) -> ForceProblem:
    return ForceProblem(env, tuple(mode), fingers[0], fingers[1], np.asarray(wrench, float), mu_env, mu_robot)


SLIDE_X = (0, 0, 0, 0) + (1, 0) * 4


def test_block_at_rest_holds_without_fingers_and_cannot_slide_unpushed():
    c = cube_on_plane()
    assert quasistatic(problem(c, (0, 0, 0, 0)))
    assert quasistatic(problem(c, (0,) * 12))
    assert not quasistatic(problem(c, SLIDE_X))


def test_object_in_the_air_is_not_quasistatic():
    assert not quasistatic(problem(Contacts.empty(), ()))


def test_pushing_from_the_side_slides_the_block():
    c = cube_on_plane()
    finger = (np.array([[-0.5, 0, 0]]), np.array([[1.0, 0, 0]]))
    assert quasistatic(problem(c, SLIDE_X, finger))


def test_pushing_from_the_top_needs_more_finger_friction_than_table_friction():
    c = cube_on_plane()
    finger = (np.array([[0, 0, 0.5]]), np.array([[0, 0, -1.0]]))
    assert quasistatic(problem(c, SLIDE_X, finger, mu_env=0.5, mu_robot=0.8))
    assert not quasistatic(problem(c, SLIDE_X, finger, mu_env=0.5, mu_robot=0.3))


def test_pivoting_about_an_edge_with_one_finger():
    # Corners 2, 3 (x = +0.5) stay as the pivot edge, corners 0, 1 lift off; the finger
    # presses on the -x face near the top. Without any friction nothing resists the push.
    c = cube_on_plane()
    pivot = (1, 1, 0, 0) + (0,) * 8
    finger = (np.array([[-0.5, 0, 0.4]]), np.array([[1.0, 0, 0]]))
    assert quasistatic(problem(c, pivot, finger, mu_env=0.8, mu_robot=0.8))
    assert not quasistatic(problem(c, pivot, finger, mu_env=0.0, mu_robot=0.0))
    assert not quasistatic(problem(c, pivot))  # no finger: it falls back


def test_antipodal_patch_grasp_is_force_closure_only_with_friction():
    left = patch([-0.5, 0, 0], [1, 0, 0])
    right = patch([0.5, 0, 0], [-1, 0, 0])
    fingers = (np.vstack((left[0], right[0])), np.vstack((left[1], right[1])))
    assert force_closure(problem(Contacts.empty(), (), fingers, mu_robot=0.8))
    assert not force_closure(problem(Contacts.empty(), (), fingers, mu_robot=0.0))
    point_fingers = (np.array([[-0.5, 0, 0], [0.5, 0, 0]]), np.array([[1.0, 0, 0], [-1.0, 0, 0]]))
    assert not force_closure(problem(Contacts.empty(), (), point_fingers, mu_robot=0.8))  # torsion free


def oracle_quasistatic(env: Contacts, robot_pts, robot_nrm, wrench, mu_env, mu_robot) -> bool:
    """Independent LP: contact-frame forces f_i, |f_x|+|f_y| ≤ μ f_n as 4 inequalities, balance equalities."""
    pts = np.vstack((env.points, robot_pts))
    nrm = np.vstack((env.normals, robot_nrm))
    mus = [mu_env] * len(env) + [mu_robot] * len(robot_pts)
    m = len(pts)
    if m == 0:
        return False
    J = contact_jacobians(pts, nrm)
    A_eq = np.hstack([J[i].T for i in range(m)])
    rows = []
    for i in range(m):
        for sx in (1, -1):
            for sy in (1, -1):
                r = np.zeros(3 * m)
                r[3 * i : 3 * i + 3] = [sx, sy, -mus[i]]
                rows.append(r)
        r = np.zeros(3 * m)
        r[3 * i + 2] = -1.0
        rows.append(r)
    res = linprog(
        np.zeros(3 * m), A_ub=np.array(rows), b_ub=np.zeros(len(rows)), A_eq=A_eq, b_eq=-wrench,
        bounds=[(None, None)] * (3 * m), method="highs",
    )
    return res.status == 0


def test_quasistatic_agrees_with_an_independent_lp_on_random_cases():
    rng = np.random.default_rng(7)
    agree = feasible = 0
    for trial in range(300):
        k = int(rng.integers(0, 5))
        axis = rng.integers(0, 3, k)
        sign = rng.choice([-1.0, 1.0], k)
        pts = rng.uniform(-0.5, 0.5, (k, 3))
        pts[np.arange(k), axis] = 0.5 * sign
        nrm = np.zeros((k, 3))
        nrm[np.arange(k), axis] = -sign
        env = make_contacts(pts, nrm) if k else Contacts.empty()
        m = int(rng.integers(0, 3))
        rp = rng.uniform(-0.5, 0.5, (m, 3))
        rn = -rp / np.linalg.norm(rp, axis=1, keepdims=True) if m else NONE
        wrench = rng.normal(size=6) * np.array([1, 1, 1, 0.3, 0.3, 0.3])
        mu_env, mu_robot = rng.uniform(0, 1), rng.uniform(0, 1)
        ours = quasistatic(problem(env, (0,) * k, (rp, rn), wrench, mu_env, mu_robot))
        theirs = oracle_quasistatic(env, rp, rn, wrench, mu_env, mu_robot)
        agree += ours == theirs
        feasible += theirs
    assert agree == 300
    assert 20 < feasible < 280  # the cases exercise both answers


def test_optimal_forces_balance_and_respect_the_cones():
    c = cube_on_plane()
    left = patch([-0.5, 0, 0], [1, 0, 0])
    forces = optimal_forces(problem(c, (0, 0, 0, 0), left, mu_env=0.5, mu_robot=0.8))
    assert forces is not None
    total = forces.env.sum(axis=0) + forces.robot.sum(axis=0)
    assert np.allclose(total, -GRAVITY[:3], atol=1e-6)
    assert np.all(forces.env[:, 2] >= -1e-9)
    # resting: the fingers need not push at all, the table carries the weight
    assert np.linalg.norm(forces.robot) < np.linalg.norm(forces.env)
    assert optimal_forces(problem(c, SLIDE_X)) is None


def test_quasidynamic_accepts_motion_the_forces_can_drive():
    c = cube_on_plane()
    light = np.array([0, 0, -0.1, 0, 0, 0])
    finger = (np.array([[-0.5, 0, 0]]), np.array([[1.0, 0, 0]]))
    push = np.array([0.1, 0, 0, 0, 0, 0])
    assert quasidynamic(problem(c, SLIDE_X, finger, light, 0.3), push, np.eye(6), 1.0, 1.0)
    # unpushed, the block can only stay (the sliding mode has no force to drive it)
    assert not quasidynamic(problem(c, SLIDE_X, wrench=light, mu_env=0.3), push, np.eye(6), 1.0, 1.0)
    # an object in the air falls: downward motion is consistent with gravity alone, upward is not
    air = problem(Contacts.empty(), (), wrench=light)
    assert quasidynamic(air, np.array([0, 0, -0.1, 0, 0, 0]), np.eye(6), 1.0, 1.0)
    assert not quasidynamic(air, np.array([0, 0, 0.1, 0, 0, 0]), np.eye(6), 1.0, 1.0)


def test_projection_removes_penetrating_motion_and_keeps_planar_motion():
    c = cube_on_plane()
    xi = project_velocity(np.array([0.3, 0.1, -0.5, 0, 0, 0.2]), c, (0, 0, 0, 0))
    assert np.allclose(xi, [0.3, 0.1, 0, 0, 0, 0.2], atol=1e-12)
    up = np.array([0.3, 0, 0.5, 0, 0, 0])
    assert np.allclose(project_velocity(up, c, (1, 1, 1, 1)), up)
    assert np.allclose(project_velocity(up, c, (0,) * 12), 0.0)  # sticking: nothing moves


@pytest.mark.parametrize("seed", range(20))
def test_projection_is_the_euclidean_projection(seed):
    rng = np.random.default_rng(seed)
    c = cube_on_plane()
    mode = [(1, 1, 0, 0), (0, 1, 1, 1), (1, 1, 1, 1), (0, 0, 1, 1)][seed % 4]
    target = rng.normal(size=6)
    xi = project_velocity(target, c, mode)
    J = contact_jacobians(c.points, c.normals)
    N = J[:, 2, :]
    cons = [{"type": "eq" if mode[i] == 0 else "ineq", "fun": (lambda x, i=i: N[i] @ x)} for i in range(4)]
    ref = minimize(lambda x: 0.5 * np.sum((x - target) ** 2), np.zeros(6), constraints=cons, method="SLSQP",
                   options={"ftol": 1e-12, "maxiter": 500})
    assert np.allclose(xi, ref.x, atol=1e-6)


def test_quasidynamic_least_squares_agrees_with_the_reference_qp():
    """The NNLS form of stage 2 decides like the reference's banded QP on random contact problems."""
    rng = np.random.default_rng(11)
    c = cube_on_plane()
    modes = [(0,) * 12, (1, 1, 0, 0) + (0,) * 8, (0, 0, 0, 0) + (1, 0) * 4, (1, 1, 1, 1) + (0,) * 8, (0, 1, 1, 1)]
    agree = accepted = total = 0
    for trial in range(150):
        mode = modes[trial % len(modes)]
        p = rng.uniform(-0.5, 0.5, 3)
        axis = rng.integers(0, 3)
        p[axis] = 0.5 * rng.choice([-1, 1])
        n = np.zeros(3)
        n[axis] = -np.sign(p[axis])
        prob = problem(c, mode, (p[None, :], n[None, :]), np.array([0, 0, -0.1, 0, 0, 0]), 0.3, 0.8)
        xi_b = rng.normal(size=6) * 0.05
        ours = quasidynamic(prob, xi_b, np.diag([1, 1, 1, 0.167, 0.167, 0.167]), 1.0, 1.0)
        ref = quasidynamic(prob, xi_b, np.diag([1, 1, 1, 0.167, 0.167, 0.167]), 1.0, 1.0, exact_qp=True)
        agree += ours == ref
        accepted += ref
        total += 1
    assert agree >= total - 2  # borderline cosines (≈ 0.3) may fall either side of the band
    assert 10 < accepted < total - 10


def test_bounded_balance_agrees_with_an_lp_on_random_cases():
    rng = np.random.default_rng(11)
    agree = feasible = 0
    for trial in range(300):
        n = int(rng.integers(6, 24))
        W = rng.normal(size=(6, n))
        f_ext = rng.normal(size=6) * rng.uniform(0.1, 3.0)
        groups = [slice(0, n // 3), slice(n // 3, 2 * n // 3)]
        bound = float(rng.uniform(0.2, 5.0))
        S = np.zeros((2, n))
        for i, g in enumerate(groups):
            S[i, g] = 1.0
        lp = linprog(np.zeros(n), A_ub=S, b_ub=[bound, bound], A_eq=W, b_eq=-f_ext, bounds=(0, None), method="highs")
        theirs = lp.status == 0
        agree += balances_within(W, f_ext, groups, bound) == theirs
        feasible += theirs
    assert agree == 300
    assert 20 < feasible < 280


def test_a_pinch_that_needs_more_than_the_finger_bound_is_refused_and_forces_stay_within_it():
    # a cube in the air pinched from both sides: friction carries the weight, μ f_n ≥ 0.5 per finger
    left, right = patch([-0.5, 0, 0], [1, 0, 0]), patch([0.5, 0, 0], [-1, 0, 0])
    pinch = (np.vstack((left[0], right[0])), np.vstack((left[1], right[1])))
    held = problem(Contacts.empty(), (), pinch, mu_robot=0.8)
    gens = held.generators()
    per_finger = [slice(0, 12), slice(12, 24)]  # three points × four pyramid edges each
    assert balances_within(gens.wrenches, held.external_wrench, per_finger, 1.0)
    assert not balances_within(gens.wrenches, held.external_wrench, per_finger, 0.5)
    fingers = np.repeat([0, 1], 3)
    forces = optimal_forces(held, fingers, 1.0)
    normal = [forces.robot[:3, 0].sum(), -forces.robot[3:, 0].sum()]
    assert all(0.0 < f <= 1.0 + 1e-6 for f in normal)
    assert optimal_forces(held, fingers, 0.5) is None


def _pinched_in_the_air():
    left, right = patch([-0.5, 0, 0], [1, 0, 0]), patch([0.5, 0, 0], [-1, 0, 0])
    pinch = (np.vstack((left[0], right[0])), np.vstack((left[1], right[1])))
    return problem(Contacts.empty(), (), pinch, mu_robot=0.8), [slice(0, 12), slice(12, 24)]


@pytest.mark.parametrize("exact_qp", [False, True])
def test_quasidynamic_check_keeps_to_the_finger_bound(exact_qp):
    """Each finger presses at most ``finger_bound``: a pinch that must squeeze 0.625 N per finger
    to carry the weight holds within 1 N, not within 0.5 N, where the cube falls out of it."""
    held, per_finger = _pinched_in_the_air()
    args = (held.generators(), held.env, held.mode, held.external_wrench)
    still, lift, drop = np.zeros(6), np.array([0, 0, 0.05, 0, 0, 0]), np.array([0, 0, -0.05, 0, 0, 0])
    inertia = np.eye(6)

    def check(twist, bound):
        return quasidynamic_with(*args, twist, inertia, 1.0, 1.0, 1.0, exact_qp, per_finger, bound)

    assert check(still, 1.0) and check(lift, 1.0)
    assert check(still, 0.0)  # 0: unbounded, as the reference
    assert not check(still, 0.5) and not check(lift, 0.5)
    assert check(drop, 0.5)  # falling out of a weak pinch is what gravity does


def test_bounded_quasidynamic_least_squares_agrees_with_the_bounded_qp():
    """With the finger bound binding, the LSI form of stage 2 decides like the reference QP with
    the bound's rows added."""
    rng = np.random.default_rng(5)
    c = cube_on_plane()
    modes = [(0,) * 12, (1, 1, 0, 0) + (0,) * 8, (0, 0, 0, 0) + (1, 0) * 4, (1, 1, 1, 1) + (0,) * 8]
    inertia = np.diag([1, 1, 1, 0.167, 0.167, 0.167])
    agree = accepted = total = bound_decides = 0
    for trial in range(120):
        mode = modes[trial % len(modes)]
        pts, nrm = [], []
        for _ in range(2):
            p = rng.uniform(-0.5, 0.5, 3)
            axis = rng.integers(0, 3)
            p[axis] = 0.5 * rng.choice([-1, 1])
            n = np.zeros(3)
            n[axis] = -np.sign(p[axis])
            pts.append(p)
            nrm.append(n)
        prob = problem(c, mode, (np.array(pts), np.array(nrm)), np.array([0, 0, -0.1, 0, 0, 0]), 0.3, 0.8)
        gens = prob.generators()
        k = gens.wrenches.shape[1] - 8
        groups = [slice(k, k + 4), slice(k + 4, k + 8)]
        xi_b = rng.normal(size=6) * 0.5
        bound = float(rng.uniform(0.01, 0.2))
        args = (gens, prob.env, prob.mode, prob.external_wrench, xi_b, inertia, 1.0, 1.0, 1.0)
        ours = quasidynamic_with(*args, False, groups, bound)
        ref = quasidynamic_with(*args, True, groups, bound)
        agree += ours == ref
        accepted += ref
        bound_decides += ref != quasidynamic_with(*args, True)
        total += 1
    assert agree >= total - 2  # borderline cosines (≈ 0.3) may fall either side of the band
    assert 10 < accepted < total - 10
    assert bound_decides > 10  # the cases exercise the bound, not just the unbounded check
