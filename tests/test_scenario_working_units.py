"""The planner plans in its working unit: the same task written in m, cm or mm plans the same."""

from dataclasses import fields, is_dataclass
from pathlib import Path

import numpy as np
import pytest

from hidex.errors import ScenarioError
from hidex.scenario import load
from hidex.plan import plan_in_units
from hidex.scenario.working_units import in_working_units, length_in
from hidex.search import plan_scenario
from hidex.search.verify import verify_plan

UNITS = Path(__file__).parent / "data" / "units"
IN_MM, IN_M = UNITS / "passage_2_mm.yaml", UNITS / "passage_2_m.yaml"
TO_CM = {"mm": 0.1, "m": 100.0}


def test_cm_and_unitless_scenarios_are_planned_as_they_are():
    for name in ("passage_2", "pick_card"):
        scenario = load(name)
        assert in_working_units(scenario) is scenario


@pytest.mark.parametrize("path", [IN_MM, IN_M])
def test_a_scenario_in_m_or_mm_becomes_exactly_the_one_in_cm(path):
    cm, converted = load("passage_2"), in_working_units(load(path))
    assert converted.units == "cm"
    assert converted.object.shape == cm.object.shape
    # points from a unit-shape file were multiplied by the size on loading, rounded there already
    assert np.allclose(converted.object.surface.points, cm.object.surface.points, rtol=1e-15, atol=0)
    assert np.array_equal(converted.object.surface.normals, cm.object.surface.normals)
    assert np.array_equal(converted.object.inertia, cm.object.inertia)
    assert np.array_equal(converted.start, cm.start)
    assert np.array_equal(converted.goal.pose, cm.goal.pose) and converted.goal.tolerance == cm.goal.tolerance
    assert [p.shape for p in converted.environment] == [p.shape for p in cm.environment]
    assert np.array_equal(converted.environment[0].pose, cm.environment[0].pose)
    assert np.array_equal(converted.robot.locations, cm.robot.locations)
    assert (converted.robot.finger_radius, converted.robot.workspace_radius, converted.robot.workspace_height) == (
        cm.robot.finger_radius, cm.robot.workspace_radius, cm.robot.workspace_height)
    # characteristic length, sampling box, extension step, grasp length; the rest as written
    assert _same(converted.planner, cm.planner)


def _same(a, b) -> bool:
    """Dataclasses equal field by field, arrays exactly."""
    if is_dataclass(a):
        return type(a) is type(b) and all(_same(getattr(a, f.name), getattr(b, f.name)) for f in fields(a))
    if isinstance(a, np.ndarray):
        return np.array_equal(a, b)
    return a == b


def test_torques_take_one_length_and_inertia_two():
    scenario = load(IN_MM, overrides={"object.weight": [0, 0, -1, 10, 0, 0]})
    converted = in_working_units(scenario)
    assert converted.object.weight.tolist() == [0, 0, -1, 1, 0, 0]
    assert converted.object.inertia[0, 0] == 1 and converted.object.inertia[3, 3] == pytest.approx(0.167)


def test_the_same_task_in_m_cm_and_mm_gives_the_same_plan():
    plans = {}
    for path in ("passage_2", IN_MM, IN_M):
        scenario = load(path)
        result = plan_scenario(scenario, seed=0)
        assert result.solved, f"{path}: {result.failure}"
        assert result.plan.units == scenario.units
        assert verify_plan(result.plan, scenario) == []
        plans[scenario.units] = result.plan
    cm = plans.pop("cm")
    for units, plan in plans.items():
        k = TO_CM[units]
        assert len(plan.steps) == len(cm.steps)
        for a, b in zip(cm.steps, plan.steps):
            assert np.allclose(a.pose[:3], b.pose[:3] * k, rtol=1e-12, atol=1e-12)
            assert np.allclose(a.path[:, :3], b.path[:, :3] * k, rtol=1e-12, atol=1e-12)
            assert [f is None for f in a.fingers] == [f is None for f in b.fingers]
            for fa, fb, ta, tb, ga, gb in zip(a.fingers, b.fingers, a.fingertips, b.fingertips, a.forces, b.forces):
                if fa is not None:
                    assert np.allclose(fa.point, fb.point * k, atol=1e-12)
                    assert np.allclose(ta, tb * k, atol=1e-12)
                    assert np.allclose(ga, gb, atol=1e-9)  # forces keep their unit


def test_a_plan_converts_there_and_back():
    plan = plan_scenario(load(IN_MM), seed=0).plan
    back = plan_in_units(plan_in_units(plan, "cm"), "mm")
    assert back.units == "mm"
    for a, b in zip(plan.steps, back.steps):
        assert np.allclose(a.path, b.path, rtol=1e-14, atol=1e-14)
        assert [c["distance"] for c in a.env_contacts] == pytest.approx([c["distance"] for c in b.env_contacts])
    assert plan_in_units(plan, "mm") is plan


def test_verify_names_a_plan_in_other_units():
    scenario = load(IN_MM)
    plan = plan_scenario(scenario, seed=0).plan
    assert any("plan lengths are in 'cm'" in p for p in verify_plan(plan_in_units(plan, "cm"), scenario))


def test_the_start_penetration_limit_is_a_length_in_the_scenarios_unit():
    # 0.1 mm into the table is 0.01 cm, well inside the planner's 0.05 cm: it loads
    load(IN_MM, overrides={"start": [43.301, -68.349, 14.9, 0, 0, 0, 1]})
    with pytest.raises(ScenarioError, match=r"starts 1 mm deep inside environment part 'table' "
                                            r"\(the planner allows at most 0.5 mm\)"):
        load(IN_MM, overrides={"start": [43.301, -68.349, 14.0, 0, 0, 0, 1]})


def test_length_in():
    assert length_in(0.034, "m", "cm") == 3.4
    assert length_in(34, "mm", "cm") == 3.4
    assert length_in(3.4, "cm", "mm") == 34
    assert length_in(0.7, "unitless", "cm") == 0.7


def test_verify_measures_penetration_in_the_scenarios_unit():
    scenario = load(IN_MM)
    plan = plan_scenario(scenario, seed=0).plan
    sunk = plan.steps[1]
    sunk.path = sunk.path.copy()
    sunk.path[:, 2] -= 1.0  # 1 mm further into the table (it rests 1 µm in): twice the planner's 0.05 cm
    assert any("step 1: the object penetrates the environment by 1.001 mm" in p for p in verify_plan(plan, scenario))
