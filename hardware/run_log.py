"""The MCAP log of a run, readable by Foxglove: plan, 3D scene, joint targets, feedback, events.

Messages are JSON with JSON-Schema schemas. The log's clock is the run's wall-clock start
plus *device* time, so targets, feedback and the plan's 3D replay share one timeline.
Small chunks keep the file growing as the run goes; ``close`` (also on any exception
through the context manager) writes the summary so the file is always complete.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import numpy as np
from mcap.writer import Writer

from hidex.hardware import foxglove as fg
from hidex.hardware.listener import Event, Feedback, Listener, RunReport
from hidex.hardware.plan_scene import nominal_timeline, scene_messages
from hidex.plan import Plan
from hidex.scenario.model import Scenario

CHUNK_BYTES = 64 * 1024
_OBJECT = {"type": "object"}
_NUMBERS = {"type": "array", "items": {"type": "number"}}
HIDEX_SCHEMAS = {
    "hidex.Plan": {**_OBJECT, "title": "hidex.plan/1 document (docs/plan-format.md)"},
    "hidex.RunInfo": {**_OBJECT, "title": "run settings, retiming and pre-flight results"},
    "hidex.RunReport": {**_OBJECT, "title": "the run's JSON report"},
    "hidex.JointTargets": {**_OBJECT, "title": "joint set-points sent", "properties": {
        "index": {"type": "integer"}, "time": {"type": "number"}, "positions": _NUMBERS}},
    "hidex.JointFeedback": {**_OBJECT, "title": "device feedback", "properties": {
        "index": {"type": "integer"}, "time": {"type": "number"}, "positions": _NUMBERS, "targets": _NUMBERS,
        "tracking_error": {"type": "number"}, "queue_level": {"type": "integer"}}},
}
TOPICS = {
    "/plan": "hidex.Plan",
    "/run/info": "hidex.RunInfo",
    "/run/report": "hidex.RunReport",
    "/scene": "foxglove.SceneUpdate",
    "/tf": "foxglove.FrameTransform",
    "/joint_targets": "hidex.JointTargets",
    "/feedback": "hidex.JointFeedback",
    "/events": "foxglove.Log",
}


class McapLog:
    """A JSON-over-MCAP writer with one channel per topic of ``TOPICS``."""

    def __init__(self, path: Path | str, metadata: dict[str, str] | None = None):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = self.path.open("wb")
        self._writer = Writer(self._file, chunk_size=CHUNK_BYTES)
        self._writer.start(profile="", library="hidex")
        if metadata:
            self._writer.add_metadata("hidex", metadata)
        schemas = {**fg.SCHEMAS, **HIDEX_SCHEMAS}
        ids = {name: self._writer.register_schema(name, "jsonschema", json.dumps(schemas[name]).encode())
               for name in set(TOPICS.values())}
        self._channels = {topic: self._writer.register_channel(topic, "json", ids[schema])
                          for topic, schema in TOPICS.items()}
        self._sequence = 0
        self.base_ns = time.time_ns()
        self.closed = False

    def write(self, topic: str, log_ns: int, message: Any) -> None:
        self._sequence += 1
        data = json.dumps(message, separators=(",", ":"), allow_nan=False).encode()
        self._writer.add_message(self._channels[topic], log_ns, data, log_ns, self._sequence)

    def at(self, device_time_s: float) -> int:
        return self.base_ns + int(round(device_time_s * 1e9))

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            self._writer.finish()
            self._file.close()

    def __enter__(self) -> "McapLog":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class RunLog(McapLog, Listener):
    """What a run records, as one of its listeners; joint targets are decimated by ``decimation``."""

    def __init__(self, path: Path | str, rate_hz: float, decimation: int, joint_names: tuple[str, ...] = ()):
        super().__init__(path, {"rate_hz": f"{rate_hz:g}", "joint_names": ",".join(joint_names)})
        self.rate_hz = rate_hz
        self.decimation = max(1, int(decimation))

    def plan(self, plan: Plan, scenario: Scenario | None, timeline=None, step_times=None,
             fingertip_path: np.ndarray | None = None) -> None:
        """The plan, and its 3-D scene on the run's timeline (``timeline``/``step_times`` from the retiming)."""
        self.write("/plan", self.base_ns, plan.to_json())
        if scenario is not None:
            if timeline is None:
                timeline, step_times = nominal_timeline(plan, 0.05)
            for topic, ns, msg in scene_messages(plan, scenario, timeline, step_times, self.base_ns, fingertip_path):
                self.write(topic, ns, msg)

    def info(self, info: dict) -> None:
        self.write("/run/info", self.base_ns, info)

    def targets(self, first_index: int, positions: np.ndarray) -> None:
        start = (-first_index) % self.decimation
        for k in range(start, len(positions), self.decimation):
            i = first_index + k
            t = i / self.rate_hz
            self.write("/joint_targets", self.at(t), {"index": i, "time": t, "positions": positions[k].tolist()})

    def feedback(self, index: int, positions: np.ndarray, targets: np.ndarray, error: float, queue_level: int) -> None:
        t = index / self.rate_hz
        measured = [None if np.isnan(x) else x for x in positions.tolist()]  # joints not in this report
        self.write("/feedback", self.at(t), {"index": index, "time": t, "positions": measured,
                                             "targets": targets.tolist(), "tracking_error": error,
                                             "queue_level": queue_level})

    def event(self, device_time_s: float, level: str, name: str, message: str) -> None:
        ns = self.at(device_time_s)
        self.write("/events", ns, fg.log_message(ns, level, name, message))

    def report(self, device_time_s: float, report: dict) -> None:
        self.write("/run/report", self.at(device_time_s), report)

    # ---- as a listener of the run ------------------------------------------------------------
    def on_targets(self, first_index: int, positions: np.ndarray) -> None:
        self.targets(first_index, positions)

    def on_feedback(self, feedback: Feedback) -> None:
        self.feedback(feedback.index, feedback.positions, feedback.target, feedback.error, feedback.queue_level)

    def on_event(self, event: Event) -> None:
        self.event(event.time_s, event.level, event.name, event.message)

    def on_end(self, report: RunReport) -> None:
        self.report(report.duration_s, report.to_json())


def write_plan_scene(plan: Plan, scenario: Scenario, path: Path | str, seconds_per_pose: float = 0.05) -> None:
    """Write ``plan`` as an MCAP file Foxglove's 3D panel replays, without executing anything."""
    with McapLog(path, {"scenario": plan.scenario_name, "robot": plan.robot}) as log:
        log.base_ns = 0
        log.write("/plan", 0, plan.to_json())
        timeline, step_times = nominal_timeline(plan, seconds_per_pose)
        for topic, ns, msg in scene_messages(plan, scenario, timeline, step_times, 0):
            log.write(topic, ns, msg)
