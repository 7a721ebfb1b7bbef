"""The plan file ``hidex.plan/1``: what is written reads back the same; a bad field is named."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hidex.plan import FingerContact, Plan, PlanFormatError, PlanStep


def two_step_plan() -> Plan:
    """Finger 1 relocates at step 1 while finger 2 holds with 0.6."""
    a = FingerContact(np.array([-1.0, 0, 0]), np.array([1.0, 0, 0]))
    b = FingerContact(np.array([1.0, 0, 0]), np.array([-1.0, 0, 0]))
    c = FingerContact(np.array([0.0, 0, 1.0]), np.array([0, 0, -1.0]))
    pose = np.array([0, 0, 0.5, 0, 0, 0, 1.0])
    force = [np.array([0.1, 0, 0]), np.array([-0.1, 0, 0])]
    steps = [PlanStep(pose, [], [0], [a, b], [pose[:3], pose[:3]], force, pose[None]),
             PlanStep(pose, [], None, [c, b], [pose[:3], pose[:3]], force, pose[None],
                      holding_forces=[None, np.array([-0.6, 0, 0])])]
    return Plan("s", "0" * 64, "ddhand", "cm", 2, 3, steps)


def test_holding_forces_round_trip_and_stay_absent_where_no_finger_relocates(tmp_path):
    plan = two_step_plan()
    plan.write(tmp_path / "plan.json")
    doc = json.loads((tmp_path / "plan.json").read_text())
    assert "holding_forces" not in doc["steps"][0]["controls"]
    assert doc["steps"][1]["controls"]["holding_forces"] == [None, [-0.6, 0.0, 0.0]]
    back = Plan.read(tmp_path / "plan.json")
    assert back.steps[0].holding_forces is None
    assert back.steps[1].holding_forces[0] is None
    assert np.allclose(back.steps[1].holding_forces[1], [-0.6, 0, 0])
    assert back.to_json() == plan.to_json()


@pytest.mark.parametrize("holding, message", [
    ({"a": 1}, r"steps\[1\].controls.holding_forces: expected list"),
    ([None], r"steps\[1\].controls.holding_forces: expected 2 entries"),
    ([None, [1.0, 2.0]], r"steps\[1\].controls.holding_forces\[1\]: expected \(3,\)"),
    ([None, [1.0, float("nan"), 0.0]], r"steps\[1\].controls.holding_forces\[1\]: expected \(3,\) finite"),
])
def test_bad_holding_forces_are_refused_naming_the_field(holding, message):
    doc = two_step_plan().to_json()
    doc["steps"][1]["controls"]["holding_forces"] = holding
    with pytest.raises(PlanFormatError, match=message):
        Plan.from_json(doc)


def test_step_margins_are_fractions_or_null():
    doc = two_step_plan().to_json()
    doc["steps"][0]["margins"] = {"friction": 0.4, "holding_friction": None}
    assert Plan.from_json(json.loads(json.dumps(doc))).steps[0].margins == {"friction": 0.4, "holding_friction": None}
    for bad in ({"friction": 1.5}, {"friction": "a lot"}, {"slack": 0.1}, [0.4]):
        doc["steps"][0]["margins"] = bad
        with pytest.raises(PlanFormatError, match=r"steps\[0\]\.margins"):
            Plan.from_json(doc)
