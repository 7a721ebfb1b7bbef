"""The plan data model and its JSON file, schema ``hidex.plan/1`` (docs/plan-format.md).

A plan is what the planner hands to the execution stack: per Level-1 step the object
pose, the environment contacts and mode, each finger's contact (object frame) and the
controls (fingertip world positions and contact forces), plus the dense object path
from the previous step. It names the scenario it was made for by content hash, so a
plan is never executed against another scenario or robot.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

SCHEMA = "hidex.plan/1"


class PlanFormatError(ValueError):
    """A plan file that is not a valid ``hidex.plan/1`` document; names the field."""


@dataclass
class FingerContact:
    """One finger on the object: object-frame point and inward unit normal."""

    point: np.ndarray
    normal: np.ndarray


@dataclass
class PlanStep:
    """One Level-1 state and the robot contacts held while moving to the next state."""

    pose: np.ndarray  # (7,) object pose, world frame
    env_contacts: list[dict]  # [{"point", "normal", "distance"}], object frame
    env_mode: list[int] | None  # cs mode the object follows to the next step (0 contacting, 1 separating)
    fingers: list[FingerContact | None]  # per finger, None = free
    fingertips: list[np.ndarray | None]  # controls: fingertip reference point, world frame
    forces: list[np.ndarray | None]  # controls: net contact force of each finger on the object, world frame
    path: np.ndarray  # (M, 7) dense object poses from the previous step to this one (first step: [pose])
    # controls while fingers relocate into this step: the force of each finger that stays (None: it
    # moves or is free), world frame; None when no finger relocates here
    holding_forces: list[np.ndarray | None] | None = None


@dataclass
class Plan:
    scenario_name: str
    scenario_hash: str
    robot: str  # "free_spheres", "ddhand" or "delta_array"
    units: str
    finger_count: int
    seed: int
    steps: list[PlanStep]
    planner: dict[str, Any] = field(default_factory=dict)  # settings the plan was made with
    statistics: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return {
            "schema": SCHEMA,
            "scenario": {"name": self.scenario_name, "content_hash": self.scenario_hash, "units": self.units},
            "robot": {"kind": self.robot, "finger_count": self.finger_count},
            "seed": self.seed,
            "planner": self.planner,
            "statistics": self.statistics,
            "steps": [_step_to_json(s) for s in self.steps],
        }

    def write(self, path: Path | str) -> None:
        Path(path).write_text(json.dumps(self.to_json(), indent=1, allow_nan=False) + "\n")

    @staticmethod
    def from_json(doc: dict[str, Any], where: str = "plan") -> "Plan":
        return _plan_from_json(doc, where)

    @staticmethod
    def read(path: Path | str) -> "Plan":
        path = Path(path)
        try:
            doc = json.loads(path.read_text())
        except FileNotFoundError:
            raise PlanFormatError(f"{path}: no such plan file") from None
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise PlanFormatError(f"{path}: not JSON ({exc})") from None
        return _plan_from_json(doc, str(path))


def _vec(v: np.ndarray | None) -> list[float] | None:
    return None if v is None else [_finite(x) for x in np.asarray(v, dtype=float).ravel()]


def _finite(x: float) -> float:
    x = float(x)
    return 0.0 if abs(x) < 1e-15 else x


def _step_to_json(s: PlanStep) -> dict[str, Any]:
    controls: dict[str, Any] = {"fingertips": [_vec(p) for p in s.fingertips], "forces": [_vec(f) for f in s.forces]}
    if s.holding_forces is not None:
        controls["holding_forces"] = [_vec(f) for f in s.holding_forces]
    return {
        "pose": _vec(s.pose),
        "env_contacts": s.env_contacts,
        "env_mode": s.env_mode,
        "fingers": [None if f is None else {"point": _vec(f.point), "normal": _vec(f.normal)} for f in s.fingers],
        "controls": controls,
        "path": [_vec(p) for p in s.path],
    }


def _need(doc: Any, key: str, kind: type | tuple[type, ...], where: str) -> Any:
    if not isinstance(doc, dict) or key not in doc:
        raise PlanFormatError(f"{where}: missing field '{key}'")
    value = doc[key]
    if not isinstance(value, kind):
        raise PlanFormatError(f"{where}.{key}: expected {getattr(kind, '__name__', kind)}, got {type(value).__name__}")
    return value


def _array(value: Any, shape: tuple[int, ...], where: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise PlanFormatError(f"{where}: expected numbers") from None
    if arr.shape != shape or not np.all(np.isfinite(arr)):
        raise PlanFormatError(f"{where}: expected {shape} finite numbers, got shape {arr.shape}")
    return arr


def _optional_array(value: Any, shape: tuple[int, ...], where: str) -> np.ndarray | None:
    return None if value is None else _array(value, shape, where)


def _plan_from_json(doc: Any, where: str) -> Plan:
    if not isinstance(doc, dict):
        raise PlanFormatError(f"{where}: expected a JSON object")
    schema = doc.get("schema")
    if schema != SCHEMA:
        raise PlanFormatError(f"{where}.schema: expected '{SCHEMA}', got {schema!r}")
    scenario = _need(doc, "scenario", dict, where)
    robot = _need(doc, "robot", dict, where)
    n = _need(robot, "finger_count", int, f"{where}.robot")
    steps_doc = _need(doc, "steps", list, where)
    if not steps_doc:
        raise PlanFormatError(f"{where}.steps: a plan needs at least one step")
    steps = []
    for i, sd in enumerate(steps_doc):
        w = f"{where}.steps[{i}]"
        pose = _array(_need(sd, "pose", list, w), (7,), f"{w}.pose")
        if not math.isclose(float(np.linalg.norm(pose[3:])), 1.0, abs_tol=1e-6):
            raise PlanFormatError(f"{w}.pose: quaternion is not unit length")
        fingers_doc = _need(sd, "fingers", list, w)
        controls = _need(sd, "controls", dict, w)
        tips = _need(controls, "fingertips", list, f"{w}.controls")
        forces = _need(controls, "forces", list, f"{w}.controls")
        holding = controls.get("holding_forces")
        if holding is not None and not isinstance(holding, list):
            raise PlanFormatError(f"{w}.controls.holding_forces: expected list, got {type(holding).__name__}")
        lists = [("fingers", fingers_doc), ("controls.fingertips", tips), ("controls.forces", forces)]
        if holding is not None:
            lists.append(("controls.holding_forces", holding))
        for name, lst in lists:
            if len(lst) != n:
                raise PlanFormatError(f"{w}.{name}: expected {n} entries (one per finger), got {len(lst)}")
        fingers = []
        for k, fd in enumerate(fingers_doc):
            if fd is None:
                fingers.append(None)
                continue
            fw = f"{w}.fingers[{k}]"
            fingers.append(
                FingerContact(
                    _array(_need(fd, "point", list, fw), (3,), f"{fw}.point"),
                    _array(_need(fd, "normal", list, fw), (3,), f"{fw}.normal"),
                )
            )
        path_doc = _need(sd, "path", list, w)
        path = np.array([_array(p, (7,), f"{w}.path[{j}]") for j, p in enumerate(path_doc)]).reshape(-1, 7)
        mode = sd.get("env_mode")
        if mode is not None and not (isinstance(mode, list) and all(m in (0, 1) for m in mode)):
            raise PlanFormatError(f"{w}.env_mode: expected a list of 0/1 or null")
        steps.append(
            PlanStep(
                pose=pose,
                env_contacts=_need(sd, "env_contacts", list, w),
                env_mode=mode,
                fingers=fingers,
                fingertips=[_optional_array(t, (3,), f"{w}.controls.fingertips[{k}]") for k, t in enumerate(tips)],
                forces=[_optional_array(f, (3,), f"{w}.controls.forces[{k}]") for k, f in enumerate(forces)],
                path=path,
                holding_forces=None if holding is None else [
                    _optional_array(f, (3,), f"{w}.controls.holding_forces[{k}]") for k, f in enumerate(holding)],
            )
        )
    return Plan(
        scenario_name=_need(scenario, "name", str, f"{where}.scenario"),
        scenario_hash=_need(scenario, "content_hash", str, f"{where}.scenario"),
        robot=_need(robot, "kind", str, f"{where}.robot"),
        units=_need(scenario, "units", str, f"{where}.scenario"),
        finger_count=n,
        seed=_need(doc, "seed", int, where),
        steps=steps,
        planner=doc.get("planner", {}),
        statistics=doc.get("statistics", {}),
    )
