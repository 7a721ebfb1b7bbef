"""Paper Fig. 5: robot-contact planning time vs search-space size on a straight cube slide.

The experiment of docs/algorithm.md §9.7, built directly as a fixed object trajectory: a
unit cube slides along +y through T poses y_k = −T·0.5/2 + 0.5·k, pushed by one point
finger (radius 0.2) that may touch N candidate surface points, quasistatic, μ_env 0.4,
μ_mnp 0.8, weight (0, 0, −0.1). The search space is N^T finger choices.

Our choice for the ground (the reference's "ground" box sits at (30, 30), away from the
path, so its finger carried the full weight from below): a 0.5-thick ground box *under
the whole path*, top at 1e-4 like every shipped table, so the finger pushes a cube that
slides on the ground — the physical version of the experiment. The candidate points
are N uniform samples of the cube surface (seed 0, the same for every planner seed).

Both variants run on identical trajectories and predicates: "relocation" is HiDex's
``Level2`` (budgets 20/10, η 0.1), "per_timestep" is ``Level2Baseline`` (budgets 50/10,
η 0.2). Each records when its first complete contact sequence appeared, the total
search time, and the total finger change of the best complete sequence.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from hidex.geometry import Box
from hidex.scenario import Scenario, load
from hidex.scenario.model import EnvironmentPart, FreeSpheres, Friction, SurfacePoints
from hidex.search.level2 import L2Node, Level2
from hidex.search.level2_baseline import Level2Baseline, baseline_settings
from hidex.search.planner import best_complete_path
from hidex.search.problem import Problem
from hidex.search.states import Clock, ObjectState, SearchSettings
from hidex.search.task import Task

STEP = 0.5  # distance between consecutive poses along +y
HALF = 0.5  # the unit cube's half side
GROUND_TOP = 1e-4
BUDGETS = {"relocation": (20, 10), "per_timestep": (50, 10)}
VARIANTS = tuple(BUDGETS)
POINT_SEED = 0


@dataclass(frozen=True)
class Fig5Result:
    solved: bool
    solution_found_time_s: float | None
    planning_time_s: float
    finger_change: float | None
    level2_nodes: int
    time_limit_hit: bool


def search_space_log10(steps: int, points: int) -> float:
    return steps * math.log10(points)


def slide_poses(steps: int) -> np.ndarray:
    y = -steps * STEP / 2 + STEP * np.arange(steps)
    poses = np.zeros((steps, 7))
    poses[:, 1] = y
    poses[:, 2] = HALF
    poses[:, 6] = 1.0
    return poses


@lru_cache(maxsize=32)
def sliding_cube_scenario(steps: int, points: int) -> Scenario:
    """The cube, its N candidate points, the ground under the path, one point finger."""
    base = load("block_flip")
    cube = Box((1.0, 1.0, 1.0))
    pts, nrm = cube.sample_surface(points, np.random.default_rng(POINT_SEED))
    length = steps * STEP + 10.0
    ground = EnvironmentPart("ground", Box((10.0, length, 0.5)), np.array([0, 0, GROUND_TOP - 0.25, 0, 0, 0, 1.0]))
    poses = slide_poses(steps)
    return replace(
        base,
        name=f"fig5_slide_T{steps}_N{points}",
        object=replace(base.object, shape=cube, surface=SurfacePoints(pts, nrm), weight=np.array([0, 0, -0.1, 0, 0, 0.0])),
        environment=(ground,),
        friction=Friction(environment=0.4, robot=0.8),
        dynamics="quasistatic",
        robot=FreeSpheres(count=1, radius=0.2, patch_contact=False),
        start=poses[0],
        goal=replace(base.goal, pose=poses[-1]),
    )


def sliding_trajectory(task: Task, steps: int) -> list[ObjectState]:
    """The T object states; each moves toward the next along its all-contacting mode."""
    poses = slide_poses(steps)
    out = []
    for k, pose in enumerate(poses):
        contacts = task.contacts(pose)
        modes = task.modes(contacts)
        path = pose[None, :] if k == 0 else np.linspace(poses[k - 1], pose, 3)
        out.append(ObjectState(pose, contacts, modes, 0 if k < steps - 1 else -1, path))
    return out


class _FirstSolution:
    """Mixin: remember when the search first scored a complete contact sequence."""

    found_at: float | None = None

    def evaluate(self, n: L2Node) -> float:
        r = super().evaluate(n)
        if r > 0 and self.found_at is None:
            self.found_at = self.task.clock.elapsed()
        return r


class _TimedLevel2(_FirstSolution, Level2):
    pass


class _TimedBaseline(_FirstSolution, Level2Baseline):
    pass


def run_fig5(variant: str, steps: int, points: int, seed: int, time_limit: float) -> Fig5Result:
    """One Level-2 search of ``variant`` on the T-step slide with N candidate points."""
    scenario = sliding_cube_scenario(steps, points)
    clock = Clock(limit=time_limit)
    task = Problem.of(scenario).task(np.random.default_rng(seed), clock)
    traj = sliding_trajectory(task, steps)
    first, then = BUDGETS[variant]
    clock.start = time.perf_counter()  # the search only: the trajectory is the experiment's input
    if variant == "relocation":
        l2: Level2 = _TimedLevel2(task, traj, SearchSettings())
    else:
        l2 = _TimedBaseline(task, traj, baseline_settings())
    l2.search(first, then)
    elapsed = clock.elapsed()
    best = best_complete_path(l2)
    return Fig5Result(
        solved=best is not None,
        solution_found_time_s=l2.found_at,
        planning_time_s=elapsed,
        finger_change=None if best is None else l2.total_finger_change(best),
        level2_nodes=l2.nodes,
        time_limit_hit=elapsed > time_limit,
    )
