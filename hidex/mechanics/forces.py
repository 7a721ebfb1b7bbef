"""Force checks: quasistatic, quasidynamic, force closure, none (docs/algorithm.md §6.2–§6.4).

Every contact force lives in a cone written by its generators (``constraints``), so the
object wrench is W λ with λ ≥ 0. Then

- quasistatic  ⇔ ∃ λ ≥ 0 : W λ = -f_ext            (NNLS residual zero, ~30 µs)
- force closure ⇔ rank W = 6 and ∃ λ ≥ 1 : W λ = 0 (the generators positively span R⁶)
- quasidynamic: the reference's two stages — a relaxed balance |W λ + f_ext|∞ ≤ 1e-4,
  else a QP over [ξ; λ] whose optimal twist must point within acos 0.3 of the desired one.

Robot contacts enter as sticking contacts (μ_mnp); their velocity rows do not matter
because the fingers move with the object. ``optimal_forces`` gives Level 3 the
minimum-norm contact forces that satisfy the task mechanics.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import clarabel
import numpy as np
from scipy import sparse

from hidex.contact.modes import has_sliding
from hidex.mechanics.constraints import (
    Generators,
    environment_generators,
    sticking_generators,
    velocity_constraints,
)
from hidex.mechanics.nnls import nnls
from hidex.scene.types import Contacts

BALANCE_TOL = 1e-7  # NNLS residual (relative to 1 + |f_ext|) that counts as exact balance
RELAXED_BALANCE = 1e-4  # quasidynamic relaxed balance, elementwise (reference)
QUASIDYNAMIC_COS = 0.3  # accept when cos∠(ξ_sol, ξ_desired) ≥ this (reference QUASIDYNAMIC_RANGE)
FORCE_REGULARISER = 0.005  # ½·0.01‖f‖² in the quasidynamic QP (reference)
H_TIME = 10.0  # the quasidynamic time parameter in feasibility checks (relocation uses 1.0)


@dataclass(frozen=True)
class ForceProblem:
    """Everything a force check needs at one pose, object frame."""

    env: Contacts
    mode: tuple[int, ...]  # full mode (3k) of the environment contacts; cs-only means all sticking
    robot_points: np.ndarray  # (m, 3) robot point contacts (from the robot's contact model)
    robot_normals: np.ndarray  # (m, 3)
    external_wrench: np.ndarray  # (6,) object frame
    mu_env: float
    mu_robot: float
    twist: np.ndarray | None = None  # the body twist: sliding friction opposes each contact's velocity (Coulomb)

    def generators(self) -> Generators:
        """Force-cone generators of all contacts; owners index env contacts first, then robot points.

        Sticking env contacts and robot contacts share one vectorised pass (the hot path);
        only sliding env contacts, which are rare, take their own.
        """
        k = len(self.env)
        if has_sliding(self.mode, k):
            env = environment_generators(self.env, self.mode, self.mu_env, twist=self.twist)
            robot = sticking_generators(self.robot_points, self.robot_normals, self.mu_robot)
            return Generators(
                np.hstack((env.wrenches, robot.wrenches)),
                np.vstack((env.forces, robot.forces)),
                np.concatenate((env.owner, robot.owner + k)),
            )
        loaded = [i for i in range(k) if self.mode[i] == 0]
        m = len(self.robot_points)
        points = np.vstack((self.env.points[loaded], self.robot_points)) if loaded else self.robot_points
        normals = np.vstack((self.env.normals[loaded], self.robot_normals)) if loaded else self.robot_normals
        mu = np.concatenate((np.full(len(loaded), self.mu_env), np.full(m, self.mu_robot)))
        g = sticking_generators(points, normals, mu)
        index = np.concatenate((np.asarray(loaded, dtype=int), k + np.arange(m)))
        return Generators(g.wrenches, g.forces, index[g.owner] if len(index) else g.owner)

    @property
    def contact_count(self) -> int:
        loaded = sum(1 for i in range(len(self.env)) if self.mode[i] == 0)
        return loaded + len(self.robot_points)


def balances(wrenches: np.ndarray, external_wrench: np.ndarray) -> bool:
    """∃ λ ≥ 0 with ``wrenches @ λ = -external_wrench`` (NNLS residual zero up to BALANCE_TOL)."""
    if wrenches.shape[1] == 0:
        return False
    _, res = nnls(wrenches, -external_wrench)
    return res <= BALANCE_TOL * (1.0 + float(np.linalg.norm(external_wrench)))


def balances_within(wrenches: np.ndarray, external_wrench: np.ndarray, groups: Sequence[slice], bound: float) -> bool:
    """``balances`` with each group of columns summing to at most ``bound``: a robot finger's
    normal force, since its pyramid edges have unit normal components.

    One NNLS on the system augmented with a slack per group ([W 0; S I] [λ; s] = [-f; bound]):
    it has a non-negative solution exactly when the bounded balance does.
    """
    n = wrenches.shape[1]
    if n == 0:
        return False
    if not groups:
        return balances(wrenches, external_wrench)
    A, b = _with_group_slacks(wrenches, -external_wrench, _group_rows(groups, n), bound)
    _, res = nnls(A, b)
    return res <= BALANCE_TOL * (1.0 + float(np.linalg.norm(b)))


def _group_rows(groups: Sequence[slice], n: int) -> np.ndarray:
    """(g, n) S with S λ = each group's column sum (a finger's normal force)."""
    S = np.zeros((len(groups), n))
    for i, g in enumerate(groups):
        S[i, g] = 1.0
    return S


def _with_group_slacks(A: np.ndarray, b: np.ndarray, S: np.ndarray, bound: float) -> tuple[np.ndarray, np.ndarray]:
    """[A 0; S I], [b; bound]: A λ = b with S λ ≤ bound as equalities in λ, s ≥ 0."""
    g = len(S)
    top = np.hstack((A, np.zeros((A.shape[0], g))))
    return np.vstack((top, np.hstack((S, np.eye(g))))), np.concatenate((b, np.full(g, bound)))


def quasistatic(problem: ForceProblem) -> bool:
    """Can the contacts balance the external wrench with the object at rest in this mode?"""
    if problem.contact_count == 0:
        return False
    return balances(problem.generators().wrenches, problem.external_wrench)


def force_closure(problem: ForceProblem) -> bool:
    """Do the robot contacts and the sticking env contacts positively span all wrenches?"""
    env_sticking = environment_generators(problem.env, tuple(problem.mode[: len(problem.env)]), problem.mu_env)
    robot = sticking_generators(problem.robot_points, problem.robot_normals, problem.mu_robot)
    W = np.hstack((env_sticking.wrenches, robot.wrenches))
    if W.shape[1] < 7 or np.linalg.matrix_rank(W) < 6:
        return False
    scale = float(np.abs(W).max())
    # λ = 1 + μ, μ ≥ 0:  W μ = -W·1
    _, res = nnls(W / scale, -W.sum(axis=1) / scale)
    return res <= BALANCE_TOL * np.sqrt(W.shape[1])


def _csc(M: np.ndarray) -> sparse.csc_matrix:
    """Dense → CSC without scipy's generic conversion (≈10× cheaper for these small matrices)."""
    M = np.asarray(M, dtype=float)
    cols, rows = np.nonzero(M.T)
    indptr = np.zeros(M.shape[1] + 1, dtype=np.int64)
    np.cumsum(np.bincount(cols, minlength=M.shape[1]), out=indptr[1:])
    return sparse.csc_matrix((M.T[cols, rows], rows.astype(np.int64), indptr), shape=M.shape)


def _solve_clarabel(P, q, A_eq, b_eq, A_ineq, b_ineq, n: int):
    """min ½zᵀPz + qᵀz s.t. A_eq z = b_eq, A_ineq z ≤ b_ineq, via Clarabel's direct API."""
    blocks = [m for m in (A_eq, A_ineq) if m.shape[0]]
    A = _csc(np.vstack(blocks)) if blocks else sparse.csc_matrix((0, n))
    b = np.concatenate([v for v in (b_eq, b_ineq) if len(v)]) if blocks else np.zeros(0)
    cones = []
    if A_eq.shape[0]:
        cones.append(clarabel.ZeroConeT(A_eq.shape[0]))
    if A_ineq.shape[0]:
        cones.append(clarabel.NonnegativeConeT(A_ineq.shape[0]))
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    solver = clarabel.DefaultSolver(_csc(np.triu(P)), q, A, b, cones, settings)
    sol = solver.solve()
    ok = str(sol.status) in ("Solved", "AlmostSolved")
    return (np.array(sol.x) if ok else None), ok


def _relaxed_balance_feasible(W: np.ndarray, f_ext: np.ndarray, S: np.ndarray | None = None,
                              bound: float = 0.0) -> bool:
    """∃ λ ≥ 0 : |W λ + f_ext|∞ ≤ 1e-4 (and S λ ≤ bound: the fingers' force limit) — NNLS decides
    the clear cases, an LP the rest."""
    n = W.shape[1]
    bounded = S is not None and len(S) > 0
    if bounded:
        A, b = _with_group_slacks(W, -f_ext, S, bound)
        z, res = nnls(A, b)
        lam = z[:n]
    else:
        lam, res = nnls(W, -f_ext)
    if np.max(np.abs(W @ lam + f_ext)) <= RELAXED_BALANCE and (not bounded or np.all(S @ lam <= bound * (1 + 1e-9))):
        return True
    if res > np.sqrt(6.0) * RELAXED_BALANCE:  # any feasible point has a residual below this
        return False
    eye = np.eye(n)
    A_ineq = np.vstack((W, -W, -eye) + ((S,) if bounded else ()))
    b_ineq = np.concatenate((RELAXED_BALANCE - f_ext, RELAXED_BALANCE + f_ext, np.zeros(n))
                            + ((np.full(len(S), bound),) if bounded else ()))
    _, ok = _solve_clarabel(np.zeros((n, n)), np.zeros(n), np.zeros((0, n)), np.zeros(0), A_ineq, b_ineq, n)
    return ok


def quasidynamic(
    problem: ForceProblem,
    desired_twist: np.ndarray,
    inertia: np.ndarray,
    weight_translation: float,
    weight_rotation: float,
    h_time: float = H_TIME,
    exact_qp: bool = False,
) -> bool:
    """The reference's quasidynamic check (§6.3): relaxed static balance, else a dynamics QP.

    Stage 2 asks whether the contact forces can accelerate the object roughly along the
    desired twist: ξ = h M⁻¹ (W λ + f_ext) minimising ½‖ξ - ξ_b‖²_W + 0.005‖f‖² under the
    mode's velocity constraints, accepted when cos∠(ξ, ξ_b) ≥ 0.3. With ξ eliminated this
    is a least-squares problem in λ ≥ 0 (one NNLS, or Lawson-Hanson's LSI when a separating
    contact's inequality binds), tens of microseconds. ``exact_qp`` solves the reference's
    banded QP over [ξ; λ] with Clarabel instead (the oracle in the tests).
    """
    return quasidynamic_with(problem.generators(), problem.env, problem.mode, problem.external_wrench,
                             desired_twist, inertia, weight_translation, weight_rotation, h_time, exact_qp)


def quasidynamic_with(
    gens: Generators,
    env: Contacts,
    mode: tuple[int, ...],
    f_ext: np.ndarray,
    desired_twist: np.ndarray,
    inertia: np.ndarray,
    weight_translation: float,
    weight_rotation: float,
    h_time: float = H_TIME,
    exact_qp: bool = False,
    finger_groups: Sequence[slice] = (),
    finger_bound: float = 0.0,
) -> bool:
    """``quasidynamic`` from precomputed force-cone generators (the planner caches them per contact).

    With ``finger_bound`` > 0 each group of columns in ``finger_groups`` (one robot finger's
    generators) sums to at most that normal force in both stages, as ``balances_within`` bounds
    the quasistatic check: a motion that needs a finger to press harder than the robot can is
    not one it can make (the relaxed balance would otherwise accept any internal squeeze).
    """
    W = gens.wrenches
    S = _group_rows(finger_groups, W.shape[1]) if finger_bound > 0 and len(finger_groups) else None
    if W.shape[1] and _relaxed_balance_feasible(W, f_ext, S, finger_bound):
        return True
    xi_b = np.asarray(desired_twist, dtype=float)
    if exact_qp:
        A_v, G_v = velocity_constraints(env, mode)
        xi = _dynamics_qp(gens, f_ext, A_v, G_v, xi_b, inertia, weight_translation, weight_rotation, h_time,
                          S, finger_bound)
        return xi is not None and _follows(xi, xi_b)
    ctx = _stage2_context(env, mode, f_ext, xi_b, inertia, weight_translation, weight_rotation, h_time)
    xi = _dynamics_twist(gens, ctx, S, finger_bound)
    return xi is not None and _follows(xi, xi_b, ctx.xi_b_norm)


VELOCITY_TOL = 1e-6
EQUALITY_PENALTY = 1e4  # weight of the mode's velocity equalities in the least-squares form
QP_TOLERANCE = 1e-3  # the reference's constraint-violation bound for its QPs
EQUALITY_BAND = 1e-5  # |A_v ξ| allowed when the equalities are written as inequalities
LSI_RIDGE = 1e-3  # relative ridge (unit columns): the generators of one cone are dependent, so A is rank-deficient
FORCE_ROW_WEIGHT = float(np.sqrt(2.0 * FORCE_REGULARISER))  # the force regulariser as least-squares rows
STAGE2_CACHE_SIZE = 4096  # contexts kept; a block_flip search asks a few hundred before its first solution


def _follows(xi: np.ndarray, xi_b: np.ndarray, nb: float | None = None) -> bool:
    nb = float(np.linalg.norm(xi_b)) if nb is None else nb
    ns = float(np.linalg.norm(xi))
    if nb < 1e-6:
        return ns < 1e-3
    if ns < 1e-12:
        return False
    return float(xi @ xi_b) / (nb * ns) >= QUASIDYNAMIC_COS


@dataclass(frozen=True)
class _Stage2Context:
    """What stage 2 needs that does not depend on the finger set: the mode's velocity rows, h M⁻¹,
    the twist under the external wrench alone and the right-hand sides built from them.

    The planner asks many finger sets under one (contacts, mode, wrench, twist) — Level 2 every
    candidate at a timestep, the pruning check up to a hundred draws — so this is built once per
    context (``_stage2_context``) and a check only builds the rows of its own generators.
    """

    raw: tuple  # (f_ext, A_v, G_v, xi_b, inertia, wt, wa, h): the reference QP's arguments
    A_v: np.ndarray
    G_v: np.ndarray
    Minv: np.ndarray  # h M⁻¹
    base: np.ndarray  # h M⁻¹ f_ext: the twist with no contact force
    sw: np.ndarray  # (6, 1) square roots of the twist weights
    rhs_twist: np.ndarray  # sw (ξ_b - base)
    rhs_equalities: np.ndarray  # -penalty A_v base
    lsi_bounds: np.ndarray  # G_v ξ ≥ 0 and the equality band as bounds on the generator rows
    xi_b_norm: float
    base_feasible: bool  # base satisfies G_v ξ ≥ 0 (the answer when there are no generators)


_STAGE2_CACHE: dict[tuple, _Stage2Context] = {}


def _stage2_context(env: Contacts, mode, f_ext, xi_b, inertia, wt, wa, h) -> _Stage2Context:
    """The cached ``_Stage2Context`` of these arguments (keyed by their exact bytes; cleared when full)."""
    f_ext = np.asarray(f_ext, dtype=float)
    inertia = np.asarray(inertia, dtype=float)
    key = (env.key, tuple(mode), f_ext.tobytes(), xi_b.tobytes(), inertia.tobytes(), float(wt), float(wa), float(h))
    hit = _STAGE2_CACHE.get(key)
    if hit is not None:
        return hit
    if len(_STAGE2_CACHE) >= STAGE2_CACHE_SIZE:
        _STAGE2_CACHE.clear()
    A_v, G_v = velocity_constraints(env, mode)
    Minv = h * np.linalg.inv(inertia)
    base = Minv @ f_ext
    sw = np.sqrt(np.array([wt, wt, wt, wa, wa, wa], dtype=float))
    Av_base, Gv_base = A_v @ base, G_v @ base
    hit = _Stage2Context(
        raw=(f_ext, A_v, G_v, xi_b, inertia, wt, wa, h),
        A_v=A_v,
        G_v=G_v,
        Minv=Minv,
        base=base,
        sw=sw[:, None],
        rhs_twist=sw * (xi_b - base),
        rhs_equalities=-EQUALITY_PENALTY * Av_base,
        lsi_bounds=np.concatenate((-Gv_base, -Av_base - EQUALITY_BAND, Av_base - EQUALITY_BAND)),
        xi_b_norm=float(np.linalg.norm(xi_b)),
        base_feasible=not len(G_v) or bool(np.all(Gv_base >= -VELOCITY_TOL)),
    )
    _STAGE2_CACHE[key] = hit
    return hit


def _dynamics_twist(gens: Generators, ctx: _Stage2Context, S: np.ndarray | None = None,
                    bound: float = 0.0) -> np.ndarray | None:
    """Stage 2 with ξ(λ) = h M⁻¹ (Wλ + f) eliminated: a least-squares problem in λ ≥ 0.

    Without binding inequalities it is one NNLS; otherwise the separating inequalities
    G_v ξ(λ) ≥ 0 and the fingers' force limit S λ ≤ bound join λ ≥ 0 in a least-squares
    problem with inequality constraints, solved exactly by ``_least_squares_inequalities``.
    None when no λ satisfies them. The rows are written into preallocated arrays (the same
    numbers the stacked blocks would hold).
    """
    n = gens.wrenches.shape[1]
    if n == 0:
        return ctx.base if ctx.base_feasible else None
    A_v, G_v, base = ctx.A_v, ctx.G_v, ctx.base
    B = ctx.Minv @ gens.wrenches
    m = int(gens.owner.max()) + 1
    top = 6 + 3 * m  # twist rows, then three force rows per contact
    A = np.zeros((top + len(A_v), n))
    b = np.zeros(top + len(A_v))
    np.multiply(ctx.sw, B, out=A[:6])
    A[6:top].reshape(m, 3, n)[gens.owner, :, np.arange(n)] = FORCE_ROW_WEIGHT * gens.forces
    b[:6] = ctx.rhs_twist
    if len(A_v):
        AvB = A_v @ B
        np.multiply(EQUALITY_PENALTY, AvB, out=A[top:])
        b[top:] = ctx.rhs_equalities
    lam, _ = nnls(A, b)
    xi = base + B @ lam
    separating_binds = len(G_v) and (G_v @ xi).min() < -VELOCITY_TOL
    bound_binds = S is not None and (S @ lam).max() > bound * (1 + 1e-9)
    if separating_binds or bound_binds:
        # Solve exactly, with the mode's equalities as a thin two-sided band instead of penalty
        # rows (which would spoil the conditioning).
        g = 0 if S is None else len(S)
        G = np.empty((n + len(G_v) + 2 * len(A_v) + g, n))
        G[:n] = np.eye(n)
        G[n : n + len(G_v)] = G_v @ B
        if len(A_v):
            G[n + len(G_v) : n + len(G_v) + len(A_v)] = AvB
            np.negative(AvB, out=G[n + len(G_v) + len(A_v) : n + len(G_v) + 2 * len(A_v)])
        if g:
            np.negative(S, out=G[n + len(G_v) + 2 * len(A_v) :])
        h_ = np.concatenate((np.zeros(n), ctx.lsi_bounds, np.full(g, -bound)))
        lam = _least_squares_inequalities(A[:top], b[:top], G, h_)
        if lam is None:
            return None
        if np.any(G @ lam < h_ - QP_TOLERANCE):
            # too ill-conditioned to trust: the reference's QP decides
            return _dynamics_qp(gens, *ctx.raw, S, bound)
        xi = base + B @ lam
    # A stiff penalty that still leaves the mode's equalities violated means they cannot hold.
    if len(A_v) and np.abs(A_v @ xi).max() > QP_TOLERANCE:
        return None
    return xi


def _least_squares_inequalities(A: np.ndarray, b: np.ndarray, G: np.ndarray, h: np.ndarray) -> np.ndarray | None:
    """min ‖A x - b‖ s.t. G x ≥ h (Lawson & Hanson's LSI → LDP → NNLS), or None if infeasible.

    A gets a tiny ridge so it has full column rank; with A = QR and z = R x - Qᵀb the problem
    is the least-distance problem min ‖z‖ s.t. (G R⁻¹) z ≥ h - G R⁻¹ Qᵀ b, whose dual is one NNLS.
    """
    rows, n = A.shape
    scale = np.sqrt(np.add.reduce(A * A, axis=0))  # column norms, as np.linalg.norm computes them
    scale[scale == 0] = 1.0
    A_ridge = np.zeros((rows + n, n))
    np.divide(A, scale, out=A_ridge[:rows])  # unit columns: x = y / scale
    A_ridge[rows:][np.diag_indices(n)] = LSI_RIDGE
    b_ridge = np.zeros(rows + n)
    b_ridge[:rows] = b
    Q, R = np.linalg.qr(A_ridge)
    c = Q.T @ b_ridge
    Et = np.linalg.solve(R.T, (G / scale).T)  # (G R⁻¹)ᵀ
    M = np.empty((n + 1, len(h)))
    M[:n] = Et
    M[n] = h - Et.T @ c
    target = np.zeros(n + 1)
    target[-1] = 1.0
    u, _ = nnls(M, target)
    r = M @ u - target
    if abs(r[-1]) < 1e-12:
        return None
    z = -r[:-1] / r[-1]
    return np.linalg.solve(R, z + c) / scale


def _dynamics_qp(gens: Generators, f_ext, A_v, G_v, xi_b, inertia, wt, wa, h,
                 S: np.ndarray | None = None, bound: float = 0.0) -> np.ndarray | None:
    """The reference's stage-2 QP over z = [ξ; λ] (with S λ ≤ bound if given); returns ξ, or None
    when infeasible."""
    W = gens.wrenches
    n = W.shape[1]
    nz = 6 + n
    Wt = np.diag([wt] * 3 + [wa] * 3)
    P = np.zeros((nz, nz))
    P[:6, :6] = Wt
    P[6:, 6:] = 2.0 * FORCE_REGULARISER * _force_gram(gens) + 1e-9 * np.eye(n)
    q = np.concatenate((-Wt @ xi_b, np.zeros(n)))
    Mh = np.asarray(inertia, dtype=float) / h
    dyn = np.hstack((-Mh, W))  # W λ - (M/h) ξ
    A_eq = np.hstack((A_v, np.zeros((len(A_v), n))))
    S = np.zeros((0, n)) if S is None else S
    A_ineq = np.vstack(
        (
            np.hstack((-G_v, np.zeros((len(G_v), n)))),
            dyn,
            -dyn,
            np.hstack((np.zeros((n, 6)), -np.eye(n))),
            np.hstack((np.zeros((len(S), 6)), S)),
        )
    )
    b_ineq = np.concatenate((np.zeros(len(G_v)), RELAXED_BALANCE - f_ext, RELAXED_BALANCE + f_ext, np.zeros(n),
                             np.full(len(S), bound)))
    z, ok = _solve_clarabel(P, q, A_eq, np.zeros(len(A_eq)), A_ineq, b_ineq, nz)
    return z[:6] if ok else None


@dataclass(frozen=True)
class ContactForces:
    """Minimum-norm contact forces that balance the object, object frame."""

    env: np.ndarray  # (k, 3) per environment contact (zero for separating ones)
    robot: np.ndarray  # (m, 3) per robot point contact
    residual: float  # |Σ wrench + f_ext| at the solution


def optimal_forces(problem: ForceProblem, fingers_of_points: np.ndarray | None = None,
                   finger_bound: float = 0.0) -> ContactForces | None:
    """Minimum-norm contact forces balancing the external wrench (quasistatic), or None if none exist.

    Minimum norm (min Σ‖f_i‖²) rather than maximum margin: it is the force the robot must
    at least apply; the execution stack adds its own grip margin. With ``finger_bound`` > 0
    each robot finger (``fingers_of_points``: the finger of each robot point contact) presses
    with at most that normal force, as the planner's bounded check asked.
    """
    gens = problem.generators()
    W = gens.wrenches
    n = W.shape[1]
    if n == 0:
        return None
    f_ext = problem.external_wrench
    k = len(problem.env)
    P = _force_gram(gens) + 1e-9 * np.eye(n)
    G, h = -np.eye(n), np.zeros(n)
    if finger_bound > 0 and fingers_of_points is not None and len(problem.robot_points):
        robot = gens.owner >= k
        finger = np.full(n, -1)
        finger[robot] = np.asarray(fingers_of_points)[gens.owner[robot] - k]
        normals = np.asarray(problem.robot_normals)[np.maximum(gens.owner - k, 0)]
        fingers = np.unique(finger[robot])
        S = np.where(finger[None, :] == fingers[:, None], np.einsum("ij,ij->i", gens.forces, normals)[None, :], 0.0)
        G, h = np.vstack((G, S)), np.concatenate((h, np.full(len(fingers), finger_bound)))
    z, ok = _solve_clarabel(P, np.zeros(n), W, -f_ext, G, h, n)
    if not ok:
        return None
    lam = np.maximum(z, 0.0)
    residual = float(np.linalg.norm(W @ lam + f_ext))
    if residual > 1e-5 * (1.0 + float(np.linalg.norm(f_ext))):
        return None
    forces = gens.contact_forces(lam, k + len(problem.robot_points))
    return ContactForces(forces[:k], forces[k:], residual)


def _force_gram(gens: Generators) -> np.ndarray:
    """FᵀF for the map λ ↦ stacked per-contact forces, so that λᵀ(FᵀF)λ = Σ_i ‖f_i‖²."""
    same = gens.owner[:, None] == gens.owner[None, :]
    return np.where(same, gens.forces @ gens.forces.T, 0.0)
