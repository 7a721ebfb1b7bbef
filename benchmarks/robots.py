"""Benchmark of the robot models: vectorised trajectory IK and the planner's hot-loop checks.

Run ``python benchmarks/robots.py [--samples 10000] [--repeats 21]``; prints one line per
measurement with the median and the interquartile range over the repeats. Inputs are random
but seeded, and drawn where each robot can reach so the IK does its full work.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np

from hidex.robots.factory import make_robot
from hidex.scenario.model import DDHand, DeltaArray, FreeSpheres

IDENTITY = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])


def measure(call: Callable[[], object], repeats: int) -> tuple[float, float, float]:
    """Median, 25th and 75th percentile wall time (s) of ``call`` over ``repeats`` runs after one warm-up."""
    call()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        call()
        times.append(time.perf_counter() - t0)
    q25, q50, q75 = np.percentile(times, [25, 50, 75])
    return float(q50), float(q25), float(q75)


def report(name: str, seconds: tuple[float, float, float], per: int, unit: str = "sample") -> None:
    median, q25, q75 = (1e6 * s / per for s in seconds)
    print(f"{name:<44} {median:9.3f} µs/{unit}  (IQR {q25:.3f}–{q75:.3f})")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=10_000)
    parser.add_argument("--repeats", type=int, default=21)
    args = parser.parse_args(argv)
    rng = np.random.default_rng(0)
    T, reps = args.samples, args.repeats

    spheres = make_robot(FreeSpheres(count=4, radius=0.1), metres_per_unit=0.01)
    tips = rng.uniform(-0.01, 0.01, size=(T, 4, 3))
    report(f"free spheres IK, 4 fingers, T={T}", measure(lambda: spheres.inverse_kinematics(tips), reps), T)

    hand = make_robot(DDHand(hand_pose=np.array([0.0, 0.0, 8.3, 0.0, 0.0, 0.0, 1.0])))
    joints = np.column_stack([rng.uniform(-2.0, -1.2, T), rng.uniform(-0.3, 1.0, T)] * 2)
    hand_tips = hand.forward_kinematics(joints)
    report(f"DDHand IK, 2 fingers, T={T}", measure(lambda: hand.inverse_kinematics(hand_tips), reps), T)
    report(f"DDHand FK, 2 fingers, T={T}", measure(lambda: hand.forward_kinematics(joints), reps), T)

    locations = np.array([[4.33 * i, 0.0, 0.0] for i in range(6)])
    delta = make_robot(DeltaArray(locations=locations, finger_radius=0.75, workspace_radius=2.4, workspace_height=6.0))
    angle, radius = rng.uniform(-np.pi, np.pi, (T, 6)), 2.4 * np.sqrt(rng.random((T, 6)))
    local = np.stack((radius * np.cos(angle), radius * np.sin(angle), rng.uniform(0, 6, (T, 6))), axis=-1)
    delta_tips = (locations + local) * 0.01
    report(f"delta array IK, 6 robots, T={T}", measure(lambda: delta.inverse_kinematics(delta_tips), reps), T)
    delta_joints = delta.inverse_kinematics(delta_tips).joints
    report(f"delta array FK, 6 robots, T={T}", measure(lambda: delta.forward_kinematics(delta_joints), reps), T)

    start = np.array([0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 1.0])
    B = 500
    p = rng.uniform([-1.7, -0.5, -0.5], [1.7, 0.5, 0.5], size=(B, 2, 3))
    n = np.tile([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]], (B, 1, 1))
    report("DDHand kinematic_feasibility (single)", measure(lambda: hand.kinematic_feasibility(start, p[0], n[0]), reps), 1, "call")
    report(f"DDHand kinematic_feasibility_many, B={B}", measure(lambda: hand.kinematic_feasibility_many(start, p, n), reps), B, "assignment")
    report("DDHand point_contacts (line, 2 fingers)", measure(lambda: hand.point_contacts(start, p[0], n[0]), reps), 1, "call")
    pd = rng.uniform([-1, -12, 0], [22, 1, 6], size=(B, 6, 3))
    nd = np.tile([1.0, 0.0, 0.0], (B, 6, 1))
    report("delta kinematic_feasibility (single)", measure(lambda: delta.kinematic_feasibility(IDENTITY, pd[0], nd[0]), reps), 1, "call")
    report(f"delta kinematic_feasibility_many, B={B}", measure(lambda: delta.kinematic_feasibility_many(IDENTITY, pd, nd), reps), B, "assignment")
    report("delta point_contacts (patch, 6 fingers)", measure(lambda: delta.point_contacts(IDENTITY, pd[0], nd[0]), reps), 1, "call")
    relocations(reps)


def relocations(reps: int) -> None:
    """``relocation_path`` as Level 2 calls it, on shipped tasks with their real scene."""
    from hidex.scenario import load
    from hidex.scene.scene import Scene

    for name in ("occluded_grasp", "passage_6"):
        scenario = load(name)
        robot, scene = make_robot(scenario), Scene.from_scenario(scenario)
        S, N = scenario.object.surface.points, scenario.object.surface.normals
        pose, finger = scenario.start, 0
        reach = robot.points_in_workspace(pose, S, finger, N)
        top = reach[np.isclose(N[reach] @ [0.0, 0.0, -1.0], 1.0)]
        a, b = (top[0], top[-1]) if len(top) > 1 else (reach[0], reach[-1])  # far apart, both reachable
        contacts = (S[a], N[a]), (S[b], N[b])
        for what, start, end in (("contact to contact", *contacts), ("release", contacts[0], None),
                                 ("arrival from the park", None, contacts[1])):
            seconds = measure(lambda: robot.relocation_path(pose, finger, start, end, scene), reps)
            report(f"{robot.kind} relocation_path, {what}", seconds, 1, "call")


if __name__ == "__main__":
    main()
