"""``hidex-bench mechanics``: the cost of the mechanics hot paths on this machine (issue 3 §7).

Each figure is the per-call wall time over ``samples`` calls after a warm-up, median and
interquartile range, beside its target. Inputs are seeded. cs-mode enumeration runs on
fresh geometry per call (random box sizes and a small random tilt, so no two calls share
a contact configuration and ``cs_modes``' cache cannot help); the cached figure asks
``cs_modes`` again for one configuration it has seen.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from hidex.contact.frames import normal_rows
from hidex.contact.modes import cs_modes, cs_modes_of_rows
from hidex.geometry.pose import PoseMetric
from hidex.mechanics.forces import ForceProblem, quasidynamic, quasidynamic_with, quasistatic
from hidex.mechanics.integrate import IntegrationSettings, Integrator
from hidex.robots import make_robot
from hidex.scenario import load
from hidex.scene import Scene
from hidex.scene.types import Contacts

UP = np.array([0.0, 0.0, 1.0])
INERTIA = np.diag([1, 1, 1, 0.167, 0.167, 0.167])
WEIGHT = np.array([0, 0, -0.1, 0, 0, 0.0])


@dataclass(frozen=True)
class Measurement:
    name: str
    median_ms: float
    q25_ms: float
    q75_ms: float
    target_ms: float | None

    def line(self) -> str:
        target = f"target ≤ {self.target_ms:g} ms" if self.target_ms is not None else ""
        verdict = "" if self.target_ms is None else ("  ok" if self.median_ms <= self.target_ms else "  MISSED")
        return (f"{self.name:<58} {self.median_ms:9.4f} ms  [IQR {self.q25_ms:.4f}-{self.q75_ms:.4f}]  "
                f"{target}{verdict}")


def per_call(name: str, fn: Callable, inputs: list, target_ms: float | None) -> Measurement:
    """Time ``fn(*x)`` once per input (after warming up on the first few)."""
    for x in inputs[:5]:
        fn(*x)
    times = np.empty(len(inputs))
    clock = time.perf_counter_ns
    for i, x in enumerate(inputs):
        t0 = clock()
        fn(*x)
        times[i] = clock() - t0
    q25, med, q75 = np.percentile(times / 1e6, [25, 50, 75])
    return Measurement(name, float(med), float(q25), float(q75), target_ms)


def _tilted(points: np.ndarray, normals: np.ndarray, rng: np.random.Generator, degrees: float = 2.0):
    R = Rotation.from_rotvec(rng.normal(size=3) * np.radians(degrees) / np.sqrt(3)).as_matrix()
    return points @ R.T, normals @ R.T


def box_on_table(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """The 4 bottom corners of a random box resting on a plane (object frame)."""
    a, b, c = rng.uniform(0.5, 2.0, 3) / 2
    pts = np.array([[sx * a, sy * b, -c] for sx in (-1, 1) for sy in (-1, 1)])
    return _tilted(pts, np.tile(UP, (4, 1)), rng)


def box_in_corner(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """8 contacts: a random box's 4 bottom corners on the floor and 4 corners of its −x face on a wall."""
    a, b, c = rng.uniform(0.5, 2.0, 3) / 2
    floor = np.array([[sx * a, sy * b, -c] for sx in (-1, 1) for sy in (-1, 1)])
    wall = np.array([[-a, sy * b, sz * c] for sy in (-1, 1) for sz in (-1, 1)])
    normals = np.vstack((np.tile(UP, (4, 1)), np.tile([1.0, 0, 0], (4, 1))))
    return _tilted(np.vstack((floor, wall)), normals, rng)


def as_contacts(points: np.ndarray, normals: np.ndarray) -> Contacts:
    k = len(points)
    return Contacts(points, normals, np.zeros(k), np.zeros(k, dtype=int))


def _enumeration(samples: int, rng: np.random.Generator) -> list[Measurement]:
    out = []
    for k, make, target in ((4, box_on_table, 1.0), (8, box_in_corner, 5.0)):
        rows = [(normal_rows(*make(rng)),) for _ in range(samples)]
        out.append(per_call(f"cs-mode enumeration, {k} contacts (fresh geometry)", cs_modes_of_rows, rows, target))
        seen = as_contacts(*make(rng))
        out.append(per_call(f"cs-mode enumeration, {k} contacts (cached)", cs_modes, [(seen,)] * samples, None))
    return out


def _force_problems(samples: int, rng: np.random.Generator) -> tuple[list, list]:
    """Box on a table held by 2 patch fingertips on its ±x faces (4 env + 2×3 robot point contacts)."""
    scenario = load("pick_card")
    robot = make_robot(scenario)
    pose = np.array([0, 0, 0.5, 0, 0, 0, 1.0])
    static, sliding = [], []
    for _ in range(samples):
        env = as_contacts(*box_on_table(rng))
        y, z = rng.uniform(-0.3, 0.3, 2)
        fingers = np.array([[0.5, y, z], [-0.5, -y, z]])
        pts, nrm, _ = robot.point_contacts(pose, fingers, np.array([[-1.0, 0, 0], [1.0, 0, 0]]))
        static.append((ForceProblem(env, (0,) * 12, pts, nrm, WEIGHT, 0.3, 0.8),))
        # Sliding along +x with no finger: friction is unbalanced, so the relaxed balance
        # fails and the check solves its QP (the expensive branch).
        slide = (0,) * 4 + (1, 0) * 4
        free = ForceProblem(env, slide, np.zeros((0, 3)), np.zeros((0, 3)), WEIGHT, 0.3, 0.8)
        sliding.append((free, np.array([0.1, 0, 0, 0, 0, 0.0]), INERTIA, 1.0, 1.0))
    return static, sliding


def _pivot_problems(samples: int, rng: np.random.Generator) -> list[tuple]:
    """The planner's pattern: one pivoting context, many one-finger candidates (as Level 2 asks them).

    A box tips over its +x bottom edge (the −x corners separate, the +x ones stick) while a
    finger pushes on a random point of the upper half of its −x face; the separating rows make
    stage 2 solve its inequality-constrained least squares. Generators are built beforehand,
    as the planner caches them.
    """
    env = as_contacts(*box_on_table(rng))
    a, c = float(env.points[2, 0]), float(-env.points[2, 2])
    edge = env.points[3] - env.points[2]
    omega = 0.1 * edge / np.linalg.norm(edge)  # about the +x bottom edge, lifting the −x side
    twist = np.concatenate((-np.cross(omega, env.points[2]), omega))
    mode = (1, 1, 0, 0) + (0,) * 8
    out = []
    for _ in range(samples):
        point = np.array([[-a, rng.uniform(-0.9, 0.9) * a, rng.uniform(0.0, 0.9) * c]])
        gens = ForceProblem(env, mode, point, np.array([[1.0, 0, 0]]), WEIGHT, 0.8, 0.8).generators()
        out.append((gens, env, mode, WEIGHT, twist, INERTIA, 1.0, 1.0))
    return out


def _integration(samples: int, rng: np.random.Generator) -> list[Measurement]:
    """One integration step (project, step, contacts, track) of the peg sliding on the floor of its hole."""
    scenario = load("peg_out_hole")
    scene = Scene.from_scenario(scenario)
    metric = PoseMetric(1.0, 1.0, 1.0)
    one_step = Integrator(scene.contacts, metric, 1.0, IntegrationSettings(max_steps=1))
    inputs, queries = [], []
    for _ in range(samples):
        start = np.array([*rng.uniform(-0.2, 0.2, 2), 2.0, 0, 0, 0, 1.0])
        contacts = scene.contacts(start)
        target = start.copy()
        target[:2] += rng.uniform(-1.0, 1.0, 2)
        inputs.append((start, target, contacts, (0,) * len(contacts)))
        queries.append((start,))
    return [
        per_call("forward-integration step, peg among 5 boxes", one_step.run, inputs, 0.3),
        per_call("contact manifold, peg among 5 boxes (Scene.contacts)", scene.contacts, queries, None),
    ]


def run(samples: int = 2000, seed: int = 0) -> list[Measurement]:
    rng = np.random.default_rng(seed)
    out = _enumeration(samples, rng)
    static, sliding = _force_problems(samples, rng)
    out.append(per_call("quasistatic check, 4 env + 2 patch fingers (6 points)", quasistatic, static, 0.2))
    held = [(p, np.zeros(6), INERTIA, 1.0, 1.0) for (p,) in static]
    out.append(per_call("quasidynamic check, held box (relaxed balance passes)", quasidynamic, held, None))
    out.append(per_call("quasidynamic check, box sliding, no finger (QP stage)", quasidynamic, sliding, None))
    pivots = _pivot_problems(samples, rng)
    out.append(per_call("quasidynamic check, box pivoting, 1 finger, shared context", quasidynamic_with, pivots, None))
    out += _integration(samples, rng)
    return out


def report(samples: int = 2000, seed: int = 0) -> str:
    load_before = os.getloadavg()[0]
    lines = [m.line() for m in run(samples, seed)]
    load_after = os.getloadavg()[0]
    head = (f"mechanics hot paths: per call, median [IQR] over {samples} calls; "
            f"load average {load_before:.2f} before, {load_after:.2f} after, {os.cpu_count()} cores")
    return "\n".join([head, *lines])
