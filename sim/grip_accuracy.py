"""How faithfully the simulated robots press what they are commanded: the judge's own honesty.

    python -m hidex.sim.grip_accuracy PLAN.json ... [--rod-spheres N] [--hold 0.25] [--json]

For each plan, the first frame of its prepared trajectory (every held finger commanded its
grip, ``hardware.fingertips.grip_depths``) is held in physics, with no wire, for ``--hold``
seconds, the object fixed where the plan has it (``--free-object``: left to move); each held
finger's normal force on the object, averaged over the last fifth of the hold, is compared
with its commanded grip min(max(f·n, floor), max_force). A rig presses what its servo and
cover make of the command; a mock robot that presses much more (or less) would judge plans
by a grip no rig has. With the object free the forces also carry its response (a pushed block
slides until its pushers press what its friction takes), which is the plan's business, not the
robot model's.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

MIN_COMMANDED_N = 0.1  # fingers commanded less than this are left out: their ratio is noise


def commanded_grips(plan, scenario, robot, grip) -> np.ndarray:
    """(F,) N: the grip each finger held at step 0 is commanded to press with (NaN: free)."""
    from hidex.hardware.fingertips import grip_depths
    from hidex.units import METRES_PER_UNIT

    depths = grip_depths(plan, robot, grip, scenario.friction.robot)[0]
    overlap = float(getattr(robot, "contact_overlap", 0.0))
    held = np.array([f is not None for f in plan.steps[0].fingers])
    return np.where(held, (depths + overlap) * METRES_PER_UNIT[plan.units] * grip.stiffness, np.nan)


def pressed(plan_path: Path, hold_s: float, rod_spheres: int, fixed: bool = True) -> list[dict]:
    """One row per held finger of the plan's first step: commanded and pressed normal force (N)."""
    from hidex.hardware.config import default_config
    from hidex.hardware.prepare import prepare_plan
    from hidex.plan import Plan
    from hidex.robots import make_robot
    from hidex.scenario import load
    from hidex.scene.scene import Scene
    from hidex.sim.simulation import SimSettings, Simulation

    plan = Plan.read(plan_path)
    scenario = load(plan.scenario_name)
    robot = make_robot(scenario)
    config = default_config(scenario.robot.kind)
    prepared = prepare_plan(plan, scenario, robot, config, Scene.from_scenario(scenario), config.grip)
    commanded = commanded_grips(plan, scenario, robot, config.grip)
    settings = SimSettings()
    settings = dataclasses.replace(settings, hand=dataclasses.replace(settings.hand, rod_spheres=rod_spheres))
    row = prepared.trajectory.positions[0]  # step 0's fingertips, each held finger pressed in by its grip
    with Simulation(scenario, robot, config.control_rate_hz, settings) as sim:
        sim.dynamics.reset(row)
        if fixed:
            from hidex.sim._pybullet import pb

            c, body = sim.world.client, sim.world.object
            position, orientation = pb.getBasePositionAndOrientation(body, physicsClientId=c)
            pb.createConstraint(body, -1, -1, -1, pb.JOINT_FIXED, [0, 0, 0], [0, 0, 0], position,
                                childFrameOrientation=orientation, physicsClientId=c)
        ticks = int(round(hold_s * config.control_rate_hz))
        tail = max(1, ticks // 5)
        sim.dynamics.step(np.repeat(row[None], ticks - tail, axis=0))
        forces = []
        for _ in range(tail):
            sim.dynamics.step(row[None])
            forces.append(sim.body.normal_forces(sim.world.object))
    mean = np.mean(forces, axis=0)
    out = []
    for k, c in enumerate(commanded):
        if np.isfinite(c) and c >= MIN_COMMANDED_N:
            normal = plan.steps[0].fingers[k].normal
            out.append({"plan": plan_path.name, "task": scenario.name, "finger": k, "commanded_n": float(c),
                        "pressed_n": float(mean[k]), "ratio": float(mean[k] / c),
                        "face": "top" if abs(normal[2]) > 0.9 else "side"})
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m hidex.sim.grip_accuracy", description=__doc__.splitlines()[0])
    p.add_argument("plans", nargs="+", type=Path)
    p.add_argument("--rod-spheres", type=int, default=None, metavar="N",
                   help="DDHand rods as N spheres (default: the simulation's default)")
    p.add_argument("--hold", type=float, default=0.25, metavar="S", help="seconds the first frame is held")
    p.add_argument("--free-object", action="store_true", help="leave the object free to move while it is pressed")
    p.add_argument("--json", action="store_true", help="one JSON row per finger instead of the summary")
    args = p.parse_args(argv)
    from hidex.sim.ddhand_body import ServoGains

    spheres = ServoGains().rod_spheres if args.rod_spheres is None else args.rod_spheres
    rows = [r for path in args.plans for r in pressed(path, args.hold, spheres, not args.free_object)]
    if args.json:
        for r in rows:
            print(json.dumps(r))
        return 0
    for task in dict.fromkeys(r["task"] for r in rows):
        ratios = np.array([r["ratio"] for r in rows if r["task"] == task])
        within = int(np.sum(np.abs(ratios - 1.0) <= 0.1))
        print(f"{task}: {len(ratios)} fingers, pressed/commanded median {np.median(ratios):.2f} "
              f"({ratios.min():.2f}–{ratios.max():.2f}), within ±10 %: {within}/{len(ratios)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
