"""Contact-manifold and robot-query throughput of ``hidex.scene.Scene``.

Run: ``python benchmarks/contacts.py [--queries N] [--seed S]``. Every figure is per
call over random poses near contact (seeded), reported as median with p10/p90 in µs.
Targets (the integrator's whole step budget is 0.3 ms): (a) box on a table ≤ 50 µs,
(b) box among 5 boxes ≤ 150 µs.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from hidex.geometry import Box, Mesh
from hidex.scenario.model import EnvironmentPart
from hidex.scenario.shipped import shipped_assets
from hidex.scene import Scene

YCB = shipped_assets()  # the YCB meshes shipped with the in-hand scenarios
IDENTITY = [0.0, 0.0, 0.0, 1.0]


def block(name: str, size, centre) -> EnvironmentPart:
    return EnvironmentPart(name, Box(tuple(size)), np.array(list(centre) + IDENTITY, dtype=float))


def small_rotations(rng: np.random.Generator, n: int, tilt_deg: float) -> np.ndarray:
    """Quaternions: a free yaw, then a tilt of at most ``tilt_deg`` about a random horizontal axis."""
    yaw = rng.uniform(-math.pi, math.pi, n)
    tilt = np.radians(rng.uniform(0.0, tilt_deg, n))
    heading = rng.uniform(-math.pi, math.pi, n)
    qz = np.column_stack((np.zeros(n), np.zeros(n), np.sin(yaw / 2), np.cos(yaw / 2)))
    axis = np.column_stack((np.cos(heading), np.sin(heading), np.zeros(n)))
    qt = np.column_stack((axis * np.sin(tilt / 2)[:, None], np.cos(tilt / 2)))
    x1, y1, z1, w1 = qt.T
    x2, y2, z2, w2 = qz.T
    return np.column_stack(
        (w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2, w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
         w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2, w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2)
    )


def lowest_offset(scene: Scene, quats: np.ndarray) -> np.ndarray:
    """Height of the object origin above its lowest point, per orientation."""
    from hidex.geometry.rotation import quats_to_rots

    R = quats_to_rots(quats)
    down = np.array([0.0, 0.0, -1.0])
    body = scene.object_body
    if hasattr(body, "half"):
        return np.abs(np.einsum("j,njk->nk", down, R)) @ body.half
    return -np.einsum("vk,nk->nv", body.vertices, R[:, 2, :]).min(axis=1)


def near_contact_poses(scene: Scene, rng: np.random.Generator, n: int, xy: float, tilt_deg: float) -> np.ndarray:
    quats = small_rotations(rng, n, tilt_deg)
    z = lowest_offset(scene, quats) + rng.uniform(-0.005, 0.01, n)
    return np.column_stack((rng.uniform(-xy, xy, (n, 2)), z, quats))


def time_calls(fn, args: list) -> np.ndarray:
    """Per-call wall time in µs."""
    for a in args[:20]:
        fn(*a)
    out = np.empty(len(args))
    clock = time.perf_counter_ns
    for i, a in enumerate(args):
        t0 = clock()
        fn(*a)
        out[i] = clock() - t0
    return out / 1e3


def report(label: str, us: np.ndarray, extra: str = "") -> None:
    p10, med, p90 = np.percentile(us, [10, 50, 90])
    print(f"{label:<44} median {med:8.1f} µs   p10 {p10:8.1f}   p90 {p90:8.1f}   ({1e6 / med:9.0f} /s){extra}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--queries", type=int, default=3000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    n = args.queries

    table = Scene([block("table", (10, 10, 1), (0, 0, -0.5))], Box((1, 1, 1)))
    poses = near_contact_poses(table, rng, n, 4.0, 3.0)
    counts = [len(table.contacts(p)) for p in poses]
    report("(a) box on a table: contacts", time_calls(table.contacts, [(p,) for p in poses]),
           f"   mean {np.mean(counts):.2f} contacts")
    report("(a) box on a table: max_penetration", time_calls(table.max_penetration, [(p,) for p in poses]))

    hole = [
        block("left", (1, 4, 4), (-1.8, 0, 2)), block("right", (1, 4, 4), (1.8, 0, 2)),
        block("back", (4, 1, 4), (0, 1.8, 2)), block("front", (4, 1, 4), (0, -1.8, 2)),
        block("floor", (10, 10, 1), (0, 0, -0.4999)),
    ]
    peg = Scene(hole, Box((2, 2, 4)))
    poses = near_contact_poses(peg, rng, n, 0.32, 2.0)
    poses[: n // 2, 2] += rng.uniform(0.0, 3.0, n // 2)  # half of them lifted along the walls
    counts = [len(peg.contacts(p)) for p in poses]
    report("(b) box among 5 boxes: contacts", time_calls(peg.contacts, [(p,) for p in poses]),
           f"   mean {np.mean(counts):.2f} contacts")

    banana = Scene([block("table", (10, 10, 1), (0, 0, -0.5))], Mesh(YCB / "banana.stl", 0.75))
    poses = near_contact_poses(banana, rng, max(n // 3, 100), 3.0, 3.0)
    counts = [len(banana.contacts(p)) for p in poses]
    report("(c) YCB banana on a table: contacts", time_calls(banana.contacts, [(p,) for p in poses]),
           f"   mean {np.mean(counts):.2f} contacts")

    pose = np.array([0, 0, 0.5] + IDENTITY)
    spheres = [(pose, rng.uniform([-1, -1, -0.1], [1, 1, 1.2], (3, 3)), 0.15) for _ in range(n)]
    report("spheres_collide, 3 spheres, env + box", time_calls(table.spheres_collide, spheres))
    report("spheres_collide, 3 spheres, env only",
           time_calls(lambda *a: table.spheres_collide(*a, check_object=False), spheres))
    report("spheres_collide, 3 spheres, 5-box world", time_calls(peg.spheres_collide, spheres))
    axes = rng.normal(size=(n, 2, 3))
    rods = [(pose, rng.uniform([-1, -1, -0.05], [1, 1, 1.2], (2, 3)), axes[i], 0.2, 2.0) for i in range(n)]
    report("cylinders_collide, 2 rods, env + box", time_calls(table.cylinders_collide, rods))
    banana_pose = np.array([0, 0, 1.0] + IDENTITY)
    tips = [(banana_pose, rng.uniform([-1.5, -1.2, 0.6], [1.5, 1.2, 1.5], (4, 3)), 0.1) for _ in range(max(n // 3, 100))]
    report("spheres_collide, 4 spheres, env + banana", time_calls(banana.spheres_collide, tips))


if __name__ == "__main__":
    main()
