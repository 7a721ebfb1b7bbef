"""Regenerate ``plans/*.csv``: fingertip paths of plans our planner made for shipped scenarios.

The execution-stack tests (retiming, pre-flight, streaming, faults, simulation determinism) and
the robot/scene tests need realistic joint and fingertip paths. These files hold them, from
plans of our own planner (``hidex-plan NAME --seed 0``), so the tests need no other data:

* ``ddhand_<name>.csv`` — the DDHand linkage end points [E1x, E1z, E2x, E2z] (metres, hand
  frame) of every fingertip waypoint ``hidex.hardware.fingertips.fingertip_path`` makes of the
  plan (no grip: the fingers on the planned contact points), one row per waypoint. The layout
  of the first four columns of the reference planner's DDHand ``output.csv``.
* ``delta_<name>.csv`` — per row the object-frame contact point and inward normal of each finger
  (6 columns a finger; NaN point and zero normal for a finger off the object) and the object
  pose (7 columns): every plan step's pose with its fingers, and every pose of a step's object
  path with the fingers that carry it (the previous step's).

The files are data, not an oracle: the tests check properties of these paths (limits, rates,
deviation bounds, collision-free contacts), so a newer planner need not reproduce them. Run
from the checkout::

    .venv/bin/python tests/data/record_plan_paths.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hidex.hardware.fingertips import fingertip_path
from hidex.robots import make_robot
from hidex.scenario import load
from hidex.scene.scene import Scene
from hidex.search.planner import plan_scenario

DDHAND = ("peg_in_hole_side", "flip_pinch")
DELTA = ("passage_6",)
SEED = 0
OUT = Path(__file__).with_name("plans")


def planned(name: str):
    scenario = load(name)
    result = plan_scenario(scenario, seed=SEED)
    if not result.solved:
        raise SystemExit(f"{name} seed {SEED}: {result.failure}")
    return scenario, make_robot(scenario), result.plan


def ddhand_end_points(name: str) -> np.ndarray:
    scenario, robot, plan = planned(name)
    path = fingertip_path(plan, robot, Scene.from_scenario(scenario), grip=None)
    ends = robot.linkage_end_points(path.points)
    assert robot.joints_from_end_points(ends).ok.all(), name
    return ends


def delta_rows(name: str) -> np.ndarray:
    scenario, robot, plan = planned(name)
    scene = Scene.from_scenario(scenario)

    def row(pose, fingers) -> np.ndarray:
        points = np.array([f.point if f is not None else [np.nan] * 3 for f in fingers], dtype=float)
        normals = np.array([f.normal if f is not None else [0.0] * 3 for f in fingers], dtype=float)
        assert robot.collision_feasibility(pose, points, normals, scene), name
        return np.concatenate((np.hstack((points, normals)).ravel(), pose))

    rows = [row(plan.steps[0].pose, plan.steps[0].fingers)]
    for before, step in zip(plan.steps, plan.steps[1:]):
        rows += [row(pose, before.fingers) for pose in step.path[1:]]
        rows.append(row(step.pose, step.fingers))
    return np.array(rows)


def write(path: Path, rows: np.ndarray, header: str) -> None:
    np.savetxt(path, rows, fmt="%.10g", delimiter=",", header=header)
    print(f"{path}: {len(rows)} rows")


def main() -> None:
    OUT.mkdir(exist_ok=True)
    for name in DDHAND:
        write(OUT / f"ddhand_{name}.csv", ddhand_end_points(name),
              f"hidex-plan {name} --seed {SEED}: DDHand linkage end points E1x,E1z,E2x,E2z (m, hand frame) "
              "of each fingertip waypoint")
    for name in DELTA:
        write(OUT / f"delta_{name}.csv", delta_rows(name),
              f"hidex-plan {name} --seed {SEED}: per finger x,y,z,nx,ny,nz (object frame; NaN: off the object), "
              "then the object pose x,y,z,qx,qy,qz,qw")


if __name__ == "__main__":
    main()
