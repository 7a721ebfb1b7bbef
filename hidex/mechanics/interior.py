"""Contact forces with room: the most interior balance of a step, for the plan's controls.

The force checks only ask whether some balance exists; the minimum-norm balance sits on the
friction cones' edges, where an open-loop execution slips at the first disturbance. The
controls take instead the balance with the least finger forces that uses at most a fraction κ
of friction on every sticking contact: κ = ``UTILISATION`` (half of every cone) where the step allows it,
else the least fraction u* it needs (the u* the friction margin reports,
``hidex.mechanics.margins``) and a little more for numerical room. Fingers then squeeze, up to
the robot's bound (``finger_bound``), as much as that room needs and no more: the most squeeze
the bound allows measured worse on the delta array (passage_2: a 1.32 N pinch left the block
behind where 0.8 N carried it; docs/simulation.md).

This runs once per step of a finished plan, over the true (circular) cones, as one second-order
cone program posed for Clarabel directly (through cvxpy, building each problem cost several times
solving it: docs/mechanics.md, "Forces with room").
"""

from __future__ import annotations

import math

import clarabel
import numpy as np
from scipy import sparse

from hidex.contact.frames import contact_frames
from hidex.mechanics.constraints import Generators, cross_rows, environment_generators, sticking_generators
from hidex.mechanics.forces import ContactForces, ForceProblem
from hidex.mechanics.margins import friction_margin, quasistatic_holds
from hidex.tolerances import CONE_SIDES

UTILISATION = 0.5  # the fraction of every sticking cone the controls use where they can
ROOM = 0.05  # fraction of μ added to u* where a step needs more: off the shrunk cones' edges by rounding
# At most this fraction of μ: a force on the circular cone's edge lies outside the verifier's inscribed
# pyramids (block_flip seed 2's plan, its environment forces at the whole of μ, was refused by the
# final check); a step that needs more gets the search's own minimum-norm forces
MOST_OF_CONE = math.cos(math.pi / CONE_SIDES)
# The least norm is the fingers': the environment carries what it can, so a finger presses no harder
# than the step needs (weighing all contacts alike spread a resting box's weight onto a finger
# beside it, which then pushed it). The environment's share gets this small weight, which only
# makes its split unique.
ENVIRONMENT_WEIGHT = 1e-3
BALANCE_RESIDUAL = 1e-6  # relative: a solver answer balancing worse than this is no answer


def interior_forces(problem: ForceProblem, fingers_of_points: np.ndarray | None = None,
                    finger_bound: float = 0.0) -> ContactForces | None:
    """The least-norm balance inside κ = min(MOST_OF_CONE, max(UTILISATION, u* + ROOM)) of every sticking cone,
    within each finger's normal-force bound (> 0); None when the step balances in no way."""
    u = _utilisation(problem, fingers_of_points, finger_bound)
    if u is None:
        return None
    return _least_norm(problem, min(MOST_OF_CONE, max(UTILISATION, u + ROOM)), fingers_of_points, finger_bound)


def _sticking(problem: ForceProblem) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the environment contacts that stick, and of those that slide, in the mode."""
    k = len(problem.env)
    cs = np.asarray(problem.mode[:k], dtype=int)
    if len(problem.mode) == 3 * k:
        ss = np.asarray(problem.mode[k:], dtype=int).reshape(k, 2)
    else:
        ss = np.zeros((k, 2), dtype=int)
    slides = np.any(ss != 0, axis=1)
    return np.flatnonzero((cs == 0) & ~slides), np.flatnonzero((cs == 0) & slides)


def _finger_rows(problem: ForceProblem, fingers_of_points: np.ndarray | None) -> list[np.ndarray]:
    """The robot point contacts of each finger (indices into ``robot_points``)."""
    if fingers_of_points is None or not len(problem.robot_points):
        return []
    owner = np.asarray(fingers_of_points)
    return [np.flatnonzero(owner == f) for f in np.unique(owner)]


def _generators(problem: ForceProblem, kappa: float) -> Generators:
    """The step's generators with a fraction κ of friction on every sticking contact (sliding
    friction unchanged): environment contacts first, then the robot's point contacts."""
    env = environment_generators(problem.env, problem.mode, problem.mu_env, kappa * problem.mu_env, problem.twist)
    robot = sticking_generators(problem.robot_points, problem.robot_normals, kappa * problem.mu_robot)
    k = len(problem.env)
    return Generators(np.hstack((env.wrenches, robot.wrenches)), np.vstack((env.forces, robot.forces)),
                      np.concatenate((env.owner, robot.owner + k)))


def _utilisation(problem: ForceProblem, fingers_of_points, finger_bound: float) -> float | None:
    """The smallest fraction of μ on the (pyramid) cones with which the step balances; None if none."""
    full = _generators(problem, 1.0)
    groups = _groups(problem, full, fingers_of_points) if finger_bound > 0 and fingers_of_points is not None else []
    holds = quasistatic_holds(_generators(problem, 0.0).wrenches, full.wrenches, problem.external_wrench, groups,
                              finger_bound)
    if not holds(1.0):
        return None
    return 1.0 - friction_margin(holds)


def _groups(problem: ForceProblem, gens: Generators, fingers_of_points) -> list[np.ndarray]:
    """Each finger's generator columns (a finger's normal force is their sum: unit normal parts)."""
    k = len(problem.env)
    robot = gens.owner >= k
    finger = np.full(len(gens.owner), -1)
    finger[robot] = np.asarray(fingers_of_points)[gens.owner[robot] - k]
    return [np.flatnonzero(finger == f) for f in np.unique(finger[robot])]


def _least_norm(problem: ForceProblem, kappa: float, fingers_of_points, finger_bound: float) -> ContactForces | None:
    """min Σ‖f_robot‖² (+ ENVIRONMENT_WEIGHT Σ‖f_env‖²) over the balances inside κ of every circular
    sticking cone (sliding friction as in the checks' generators), each finger's normal force at most
    ``finger_bound`` (> 0).

    One second-order cone program in Clarabel's own form: the variables are each sticking contact's
    local force (t1, t2, n), then the sliding generators' weights.
    """
    k = len(problem.env)
    stick, slide = _sticking(problem)
    points = np.vstack((problem.env.points[stick], problem.robot_points))
    normals = np.vstack((problem.env.normals[stick], problem.robot_normals))
    mu = np.concatenate((np.full(len(stick), problem.mu_env), np.full(len(problem.robot_points), problem.mu_robot)))
    m = len(points)
    sliding = None
    if len(slide):
        sliding = environment_generators(problem.env, _only(problem.mode, k, slide), problem.mu_env,
                                         twist=problem.twist)
    s = len(sliding) if sliding is not None else 0
    n = 3 * m + s
    if n == 0:
        return None
    # objective ½xᵀPx: the robot's local forces weigh 1, the environment's ENVIRONMENT_WEIGHT; of the
    # sliding forces, their total
    P = np.zeros((n, n))
    weights = np.concatenate((np.full(3 * len(stick), ENVIRONMENT_WEIGHT), np.ones(3 * (m - len(stick)))))
    P[np.arange(3 * m), np.arange(3 * m)] = 2.0 * weights
    # the balance: the wrench of all contacts is linear in x
    A_eq = np.zeros((6, n))
    frames = contact_frames(normals) if m else np.zeros((0, 3, 3))  # columns t1, t2, n
    for i in range(m):
        A_eq[:3, 3 * i : 3 * i + 3] = frames[i]
        A_eq[3:, 3 * i : 3 * i + 3] = cross_rows(np.repeat(points[i : i + 1], 3, axis=0), frames[i].T).T
    if s:
        F = sliding.forces.T  # (3, s): the sliding force of unit weights
        P[3 * m :, 3 * m :] = 2.0 * ENVIRONMENT_WEIGHT * (F.T @ F)
        A_eq[:, 3 * m :] = sliding.wrenches
    # nonnegative: every normal force and sliding weight, and each finger's bound minus its normal forces
    normal_columns = 3 * np.arange(m) + 2
    nonneg = np.zeros((m + s, n))
    nonneg[np.arange(m), normal_columns] = -1.0
    nonneg[m + np.arange(s), 3 * m + np.arange(s)] = -1.0
    owned_rows = _finger_rows(problem, fingers_of_points) if finger_bound > 0 else []
    bounds = np.zeros((len(owned_rows), n))
    for r, owned in enumerate(owned_rows):
        bounds[r, normal_columns[len(stick) + owned]] = 1.0
    # the cones: (κ μ_i n_i, t1_i, t2_i) in the second-order cone
    cone = np.zeros((3 * m, n))
    cone[3 * np.arange(m), normal_columns] = -kappa * mu
    cone[3 * np.arange(m) + 1, 3 * np.arange(m)] = -1.0
    cone[3 * np.arange(m) + 2, 3 * np.arange(m) + 1] = -1.0
    A = np.vstack((A_eq, nonneg, bounds, cone))
    b = np.concatenate((-problem.external_wrench, np.zeros(m + s), np.full(len(owned_rows), finger_bound), np.zeros(3 * m)))
    cones = [clarabel.ZeroConeT(6), clarabel.NonnegativeConeT(m + s + len(owned_rows))]
    cones += [clarabel.SecondOrderConeT(3)] * m
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    solver = clarabel.DefaultSolver(sparse.csc_matrix(np.triu(P)), np.zeros(n), sparse.csc_matrix(A), b, cones, settings)
    solution = solver.solve()
    if str(solution.status) not in ("Solved", "AlmostSolved"):
        return None
    x = np.asarray(solution.x)
    env_forces, robot_forces = np.zeros((k, 3)), np.zeros((len(problem.robot_points), 3))
    total = np.zeros(6)
    if m:
        world = np.einsum("mij,mj->mi", frames, x[: 3 * m].reshape(m, 3))
        env_forces[stick] = world[: len(stick)]
        robot_forces[:] = world[len(stick):]
        total += np.concatenate((world.sum(axis=0), cross_rows(points, world).sum(axis=0)))
    if s:
        lam = np.maximum(x[3 * m :], 0.0)
        env_forces += sliding.contact_forces(lam, k)
        total += sliding.wrenches @ lam
    residual = float(np.linalg.norm(total + problem.external_wrench))
    if residual > BALANCE_RESIDUAL * (1.0 + float(np.linalg.norm(problem.external_wrench))):
        return None
    return ContactForces(env_forces, robot_forces, residual)


def _only(mode: tuple[int, ...], k: int, keep: np.ndarray) -> tuple[int, ...]:
    """``mode`` with every environment contact but ``keep`` separating (so only they carry load)."""
    cs = [1] * k
    for i in keep:
        cs[int(i)] = 0
    return tuple(cs) + tuple(mode[k:]) if len(mode) == 3 * k else tuple(cs)
