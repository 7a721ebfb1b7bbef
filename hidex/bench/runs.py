"""One benchmark run: a pure function of its ``Run`` description, returning one CSV row.

Everything random in a run comes from its seed: the planner's generator is seeded with
it, and the randomised start/goal orientations and reference fingertips come from a
second stream of the same seed (``numpy.random.default_rng([seed, POSE_STREAM])``), so the
variants of one seed (Table III with and without references) share start and goal. A
``Run`` is plain data, so it pickles to a local worker process or a Ray worker alike.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from hidex.bench.fig5 import run_fig5, search_space_log10
from hidex.plan import Plan
from hidex.scenario import Scenario, load
from hidex.search import SearchSettings, plan_scenario
from hidex.search.cmgmp import plan_cmgmp

POSE_STREAM = 1  # the second random stream of a seed: start, goal, reference fingertips

# The CSV columns, in order. Timing columns vary between machines and runs; the others
# are a pure function of the run (as long as no wall-clock limit cut the search short).
TIMING_FIELDS = ("solution_found_time_s", "planning_time_s", "wall_time_s", "time_limit_hit")
FIELDS = (
    "key", "experiment", "group", "variant", "scenario", "seed", "time_limit_s",
    "solved", "failure", "solution_found_time_s", "planning_time_s", "wall_time_s", "time_limit_hit",
    "nodes_in_tree", "rrt_nodes", "solution_length", "travel_distance_ratio", "finger_relocations",
    "finger_change", "env_contact_changes", "grasp_centroid_distance", "reward",
    "final_fingertip_distance", "steps", "points", "search_space_log10",
)
PLANNER_FIELDS = (
    "solution_found_time_s", "planning_time_s", "time_limit_hit", "nodes_in_tree", "rrt_nodes",
    "solution_length", "travel_distance_ratio", "finger_relocations", "finger_change",
    "env_contact_changes", "grasp_centroid_distance", "reward",
)


@dataclass(frozen=True)
class Run:
    experiment: str  # table1 | table2 | table3 | fig5
    group: str  # the table column: task, object or fig5 grid point
    variant: str  # hidex | cmgmp | with_fingertips | without_fingertips | relocation | per_timestep
    scenario: str  # shipped scenario name ("" for fig5)
    seed: int
    time_limit: float
    assets: str | None = None
    overrides: str = "{}"  # JSON of scenario overrides (hashable, picklable)
    steps: int = 0  # fig5: trajectory length T
    points: int = 0  # fig5: candidate contact points N

    @property
    def key(self) -> str:
        return f"{self.experiment}/{self.group}/{self.variant}/{self.seed}"


@lru_cache(maxsize=64)
def load_cached(name: str, assets: str | None, overrides: str) -> Scenario:
    """Scenarios are loaded once per worker process (meshes are the slow part)."""
    return load(name, assets=None if assets is None else Path(assets), overrides=json.loads(overrides) or None)


def random_orientation(rng: np.random.Generator) -> np.ndarray:
    return Rotation.random(random_state=rng).as_quat()  # uniform on SO(3), [x, y, z, w]


def randomise_start_goal(scenario: Scenario, rng: np.random.Generator) -> Scenario:
    """Uniform random start and goal orientations, positions as in the scenario."""
    start = np.concatenate((scenario.start[:3], random_orientation(rng)))
    goal = np.concatenate((scenario.goal.pose[:3], random_orientation(rng)))
    return replace(scenario, start=start, goal=replace(scenario.goal, pose=goal))


def reference_fingertips(scenario: Scenario, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    """One object-frame reference location per finger: distinct random candidate surface points."""
    surface = scenario.object.surface.points
    chosen = rng.choice(len(surface), size=scenario.robot.finger_count, replace=False)
    return tuple(surface[i].copy() for i in chosen)


def final_fingertip_distance(plan: Plan, references: tuple[np.ndarray, ...]) -> float:
    """Mean over fingers of the distance from the finger's last contact point in the plan to its reference.

    A finger free at the end counts with the last point it touched; a finger that never
    touched is left out (it has no contact to compare).
    """
    dists = []
    for k, ref in enumerate(references):
        last = next((s.fingers[k] for s in reversed(plan.steps) if s.fingers[k] is not None), None)
        if last is not None:
            dists.append(float(np.linalg.norm(np.asarray(last.point) - ref)))
    return float(np.mean(dists)) if dists else float("nan")


def _planner_row(result) -> dict:
    st = result.statistics
    row = {k: st.get(k) for k in PLANNER_FIELDS}
    row.update(solved=result.solved, failure=result.failure)
    return row


def _table_run(run: Run) -> dict:
    scenario = load_cached(run.scenario, run.assets, run.overrides)
    if run.experiment == "table1":
        if run.variant == "cmgmp":
            return _planner_row(plan_cmgmp(scenario, seed=run.seed, time_limit=run.time_limit))
        # the paper's protocol: improve until max_time seconds (the time limit)
        paper = SearchSettings(reference_improve_by_time=True)
        return _planner_row(plan_scenario(scenario, seed=run.seed, time_limit=run.time_limit, settings=paper))
    rng = np.random.default_rng([run.seed, POSE_STREAM])
    scenario = randomise_start_goal(scenario, rng)
    if run.experiment == "table2":
        return _planner_row(plan_scenario(scenario, seed=run.seed, time_limit=run.time_limit))
    refs = reference_fingertips(scenario, rng)
    if run.variant == "with_fingertips":
        scenario = replace(scenario, goal=replace(scenario.goal, fingertips=refs))
    result = plan_scenario(scenario, seed=run.seed, time_limit=run.time_limit)
    row = _planner_row(result)
    row["final_fingertip_distance"] = final_fingertip_distance(result.plan, refs) if result.solved else None
    return row


def _fig5_run(run: Run) -> dict:
    r = run_fig5(run.variant, run.steps, run.points, run.seed, run.time_limit)
    return {
        "solved": r.solved,
        "failure": "" if r.solved else f"no complete contact sequence within {run.time_limit:g} s",
        "solution_found_time_s": r.solution_found_time_s,
        "planning_time_s": r.planning_time_s,
        "time_limit_hit": r.time_limit_hit,
        "nodes_in_tree": r.level2_nodes,
        "finger_change": r.finger_change,
        "search_space_log10": search_space_log10(run.steps, run.points),
    }


def execute(run: Run) -> dict:
    """Do ``run``; its CSV row (every field of ``FIELDS``, None where it does not apply)."""
    t0 = time.perf_counter()
    measured = _fig5_run(run) if run.experiment == "fig5" else _table_run(run)
    row = dict.fromkeys(FIELDS)
    row.update(
        key=run.key, experiment=run.experiment, group=run.group, variant=run.variant, scenario=run.scenario,
        seed=run.seed, time_limit_s=run.time_limit, steps=run.steps or None, points=run.points or None,
    )
    row.update(measured)
    row["wall_time_s"] = time.perf_counter() - t0
    return row
