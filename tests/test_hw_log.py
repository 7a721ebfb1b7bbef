"""MCAP logs: the plan scene Foxglove replays, schemas that describe every message, closed on faults."""

import json

import numpy as np
import pytest
from mcap.reader import make_reader

from hidex.hardware.foxglove import SCHEMAS
from hidex.hardware.plan_scene import nominal_timeline
from hidex.hardware.run_log import RunLog, write_plan_scene
from hidex.plan import FingerContact, Plan
from hidex.robots import make_robot
from hidex.scenario import load
from test_hw_support import ddhand_plan, plan_step, read_log


def conforms(value, schema, where="message"):
    """A strict check of our JSON against our JSON Schema subset: every declared property present."""
    kind = schema.get("type")
    if "oneOf" in schema:
        assert value in [c["const"] for c in schema["oneOf"]], where
    if kind == "object":
        assert isinstance(value, dict), where
        for key, sub in schema.get("properties", {}).items():
            assert key in value, f"{where}.{key} missing"
            conforms(value[key], sub, f"{where}.{key}")
    elif kind == "array":
        assert isinstance(value, list), where
        for i, item in enumerate(value):
            conforms(item, schema["items"], f"{where}[{i}]")
    elif kind in ("number", "integer"):
        assert isinstance(value, (int, float)) and not isinstance(value, bool), where
        if kind == "integer":
            assert isinstance(value, int), where
        assert value >= schema.get("minimum", -np.inf) and value <= schema.get("maximum", np.inf), where
    elif kind == "string":
        assert isinstance(value, str), where
    elif kind == "boolean":
        assert isinstance(value, bool), where


def messages_by_schema(path):
    with open(path, "rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages():
            yield schema, channel, json.loads(message.data)


def test_plan_scene_is_foxglove_content_in_metres(tmp_path):
    scenario, robot, plan = ddhand_plan()
    path = tmp_path / "plan.mcap"
    write_plan_scene(plan, scenario, path)
    summary, topics = read_log(path)
    assert {s.name for s in summary.schemas.values()} >= {"foxglove.SceneUpdate", "foxglove.FrameTransform"}
    assert all(s.encoding == "jsonschema" for s in summary.schemas.values())
    assert all(c.message_encoding == "json" for c in summary.channels.values())
    counted = 0
    for schema, channel, msg in messages_by_schema(path):
        if schema.name in SCHEMAS:
            conforms(msg, json.loads(schema.data), channel.topic)
            counted += 1
    assert counted > 0
    static = topics["/scene"][0]["entities"]
    ids = {e["id"] for e in static}
    assert {"object", "object_path"} <= ids and len([i for i in ids if i.startswith("environment/")]) == len(
        scenario.environment)
    obj = next(e for e in static if e["id"] == "object")
    assert obj["frame_id"] == "object" and obj["frame_locked"]
    size = obj["cubes"][0]["size"]
    assert [size["x"], size["y"], size["z"]] == pytest.approx(np.asarray(scenario.object.shape.size) * 0.01)
    transforms = topics["/tf"]
    timeline, _ = nominal_timeline(plan, 0.05)
    assert len(transforms) == len(timeline)
    last = transforms[-1]["translation"]
    assert [last["x"], last["y"], last["z"]] == pytest.approx(plan.steps[-1].pose[:3] * 0.01)
    fingertip_updates = [u for u in topics["/scene"][1:] if u["entities"][0]["id"] == "fingertips"]
    assert len(fingertip_updates) == len(plan.steps)
    assert len(fingertip_updates[0]["entities"][0]["spheres"]) == 2


def test_a_mesh_object_is_drawn_as_triangles(tmp_path, ycb_assets):
    scenario = load("inhand_4_apple", assets=ycb_assets)
    robot = make_robot(scenario)
    surface = scenario.object.surface
    fingers = [FingerContact(surface.points[i], surface.normals[i]) for i in range(robot.finger_count)]
    plan = Plan(scenario.name, scenario.content_hash, robot.kind, scenario.units, robot.finger_count, 0,
                [plan_step(robot, scenario.start, fingers)])
    write_plan_scene(plan, scenario, tmp_path / "apple.mcap")
    _, topics = read_log(tmp_path / "apple.mcap")
    obj = next(e for e in topics["/scene"][0]["entities"] if e["id"] == "object")
    points = obj["triangles"][0]["points"]
    assert len(points) == 3 * len(scenario.object.shape.mesh.faces)


def test_run_log_is_complete_even_when_the_run_raises(tmp_path):
    path = tmp_path / "run.mcap"
    with pytest.raises(RuntimeError):
        with RunLog(path, 12_000, 12, ("a", "b")) as log:
            log.targets(0, np.zeros((100, 2)))
            log.event(0.001, "error", "boom", "something broke")
            raise RuntimeError("crash mid-run")
    summary, topics = read_log(path)
    assert summary.statistics.message_count == len(topics["/joint_targets"]) + 1
    assert [m["index"] for m in topics["/joint_targets"]] == list(range(0, 100, 12))  # decimated
    for schema, channel, msg in messages_by_schema(path):
        if schema.name in SCHEMAS:
            conforms(msg, json.loads(schema.data), channel.topic)


def test_feedback_with_unreported_joints_is_valid_json(tmp_path):
    with RunLog(tmp_path / "fb.mcap", 500, 1) as log:
        log.feedback(3, np.array([0.01, np.nan]), np.array([0.01, 0.02]), 0.0, 4)
    _, topics = read_log(tmp_path / "fb.mcap")
    assert topics["/feedback"][0]["positions"] == [0.01, None]
