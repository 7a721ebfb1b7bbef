"""The verifier follows a kept environment contact as it slides, as the planner's integrator does.

The plan is the planner's own for the reference's peg_out_hole folder, seed 3 (tests/data/folders):
the peg turns while an edge of it slides along a wall, so the point it touches on the peg moves. A
check that held that object point fixed refused the plan (and the two next solutions of the same
search), so the seed had no plan at all.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from hidex.geometry.pose import rotate_vectors, transform_points
from hidex.plan import Plan, plan_in_units
from hidex.scenario import load
from hidex.search.problem import Problem
from hidex.search.verify import PROJECTION, verify_plan

FOLDERS = Path(__file__).resolve().parent / "data" / "folders"
PLAN = FOLDERS / "peg_out_hole_plan-3.json"


@pytest.fixture(scope="module")
def folder_plan():
    scenario = load(FOLDERS / "peg_out_hole")
    return scenario, Plan.from_json(json.loads(PLAN.read_text()))


def _fixed_point_lifts(scenario, plan) -> list[float]:
    """For every contact a step's mode keeps: how far its object point, held fixed, moves off along the
    contact normal over the motion to the next step."""
    problem = Problem.of(scenario)
    task = problem.task(np.random.default_rng(0))
    plan = plan_in_units(plan, problem.scenario.units)
    out = []
    for step, nxt in zip(plan.steps, plan.steps[1:]):
        if not step.env_mode:
            continue
        c = task.contacts(step.pose)
        start, normals = transform_points(step.pose, c.points), rotate_vectors(step.pose, c.normals)
        lift = np.max([np.einsum("ij,ij->i", transform_points(q, c.points) - start, normals) for q in nxt.path], axis=0)
        out += [float(lift[i]) for i, m in enumerate(step.env_mode) if m == 0]
    return out


def test_a_contact_sliding_while_the_object_turns_is_kept(folder_plan):
    scenario, plan = folder_plan
    assert max(_fixed_point_lifts(scenario, plan)) > 10 * PROJECTION  # a fixed object point does leave
    assert verify_plan(plan, scenario) == []


def test_a_kept_contact_the_motion_lifts_is_still_refused(folder_plan):
    scenario, plan = folder_plan
    doc = json.loads(PLAN.read_text())
    # the last motion lifts the peg clear of the hole: claim its first step kept every contact
    t = max(i for i, s in enumerate(doc["steps"][:-1]) if s["env_mode"])
    doc["steps"][t]["env_mode"] = [0] * len(doc["steps"][t]["env_mode"])
    problems = verify_plan(Plan.from_json(doc), scenario)
    assert any(f"step {t}: environment contact" in p and "lifts it" in p for p in problems), problems
