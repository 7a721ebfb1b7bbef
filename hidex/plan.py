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
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from hidex.files import MAX_PLAN_BYTES, UnreadableFile, read_text
from hidex.units import Length, conversion

SCHEMA = "hidex.plan/1"
MAX_DEPTH = 32  # JSON nesting a plan may have (its own is 6 deep; statistics and settings add a few)
MAX_STEPS = 100_000  # Level-1 steps
MAX_PATH_POSES = 1_000_000  # dense path poses over all steps
MAX_FINGERS = 1_000
MAX_MAGNITUDE = 1e9  # as in scenario files: larger numbers are no plan's, and overflow the checks


class PlanFormatError(ValueError):
    """A plan file that is not a valid ``hidex.plan/1`` document; names the field."""


@dataclass
class FingerContact:
    """One finger on the object: object-frame point and inward unit normal."""

    point: np.ndarray
    normal: np.ndarray


def contact_arrays(fingers: list[FingerContact | None]) -> tuple[np.ndarray, np.ndarray]:
    """(F, 3) points (NaN for a free finger) and normals (zero) of a step's fingers, object frame."""
    n = len(fingers)
    points, normals = np.full((n, 3), np.nan), np.zeros((n, 3))
    for k, f in enumerate(fingers):
        if f is not None:
            points[k], normals[k] = f.point, f.normal
    return points, normals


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
    # robustness of the step (hidex.search.margins): "friction", the friction margin of the motion
    # to the next step, and "holding_friction", of the hold while fingers relocate into it (None: no
    # relocation); None in plans written before margins were recorded
    margins: dict[str, float | None] | None = None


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
            text = read_text(path, MAX_PLAN_BYTES)
        except UnreadableFile as exc:
            raise PlanFormatError(f"{path}: {'no such plan file' if str(exc) == 'no such file' else exc}") from None
        try:
            doc = json.loads(text, parse_constant=_no_constant)
        except json.JSONDecodeError as exc:
            raise PlanFormatError(f"{path}: not JSON ({exc})") from None
        except RecursionError:
            raise PlanFormatError(f"{path}: nested deeper than {MAX_DEPTH} levels (a plan is 6 deep)") from None
        except ValueError as exc:  # a NaN or Infinity constant, which JSON does not have
            raise PlanFormatError(f"{path}: {exc}") from None
        return _plan_from_json(doc, str(path))


def _no_constant(name: str) -> float:
    raise ValueError(f"{name} is not a number JSON allows (a plan's numbers are finite)")


def _depth(doc: Any) -> int:
    """How deeply lists and objects nest in ``doc`` (iteratively: no recursion limit to hit)."""
    deepest, stack = 0, [(doc, 1)]
    while stack:
        node, depth = stack.pop()
        if isinstance(node, dict | list):
            deepest = max(deepest, depth)
            if depth > MAX_DEPTH:
                return depth
            stack.extend((child, depth + 1) for child in (node.values() if isinstance(node, dict) else node))
    return deepest


def _vec(v: np.ndarray | None) -> list[float] | None:
    return None if v is None else [_finite(x) for x in np.asarray(v, dtype=float).ravel()]


def _finite(x: float) -> float:
    x = float(x)
    return 0.0 if abs(x) < 1e-15 else x


def _step_to_json(s: PlanStep) -> dict[str, Any]:
    controls: dict[str, Any] = {"fingertips": [_vec(p) for p in s.fingertips], "forces": [_vec(f) for f in s.forces]}
    if s.holding_forces is not None:
        controls["holding_forces"] = [_vec(f) for f in s.holding_forces]
    out = {
        "pose": _vec(s.pose),
        "env_contacts": s.env_contacts,
        "env_mode": s.env_mode,
        "fingers": [None if f is None else {"point": _vec(f.point), "normal": _vec(f.normal)} for f in s.fingers],
        "controls": controls,
        "path": [_vec(p) for p in s.path],
    }
    if s.margins is not None:
        out["margins"] = {k: None if v is None else _finite(v) for k, v in s.margins.items()}
    return out


def _need(doc: Any, key: str, kind: type | tuple[type, ...], where: str) -> Any:
    if not isinstance(doc, dict) or key not in doc:
        raise PlanFormatError(f"{where}: missing field '{key}'")
    value = doc[key]
    if not isinstance(value, kind) or (isinstance(value, bool) and kind is int):
        raise PlanFormatError(f"{where}.{key}: expected {_TYPE_NAMES.get(kind, kind)}, got {_type_name(value)}")
    return value


_TYPE_NAMES = {dict: "an object", list: "a list", int: "a whole number", str: "text"}


def _type_name(value: Any) -> str:
    return {dict: "an object", list: "a list", int: "a whole number", str: "text", float: "a number",
            bool: "true/false", type(None): "null"}.get(type(value), type(value).__name__)


def _array(value: Any, shape: tuple[int, ...], where: str) -> np.ndarray:
    if not isinstance(value, list) or any(isinstance(v, bool) or not isinstance(v, int | float) for v in value):
        raise PlanFormatError(f"{where}: expected {shape} finite numbers, got {_type_name(value)}"
                              + ("" if not isinstance(value, list) else " that is not all numbers"))
    try:
        arr = np.asarray(value, dtype=float)
    except OverflowError:  # an integer beyond a float's range
        raise PlanFormatError(f"{where}: expected {shape} finite numbers, got a number too large for one") from None
    if arr.shape != shape:
        raise PlanFormatError(f"{where}: expected {shape} finite numbers, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise PlanFormatError(f"{where}: expected {shape} finite numbers, got {_non_finite(arr)}")
    if arr.size and np.abs(arr).max() > MAX_MAGNITUDE:
        raise PlanFormatError(f"{where}: numbers must lie within ±{MAX_MAGNITUDE:g}, got {np.abs(arr).max():g}")
    return arr


def _non_finite(arr: np.ndarray) -> str:
    return "a NaN (not a number)" if np.isnan(arr).any() else "an infinite number"


def _unit_pose(value: Any, where: str, tolerance: float | None) -> np.ndarray:
    """A 7-number pose; its quaternion must be non-zero, and unit length within ``tolerance`` when given."""
    pose = _array(value, (7,), where)
    norm = float(np.linalg.norm(pose[3:]))
    if norm < 1e-9:
        raise PlanFormatError(f"{where}: the quaternion [qx, qy, qz, qw] is zero; identity is [0, 0, 0, 1]")
    if tolerance is not None and not math.isclose(norm, 1.0, abs_tol=tolerance):
        raise PlanFormatError(f"{where}: quaternion is not unit length (length {norm:.6g})")
    return pose


MARGIN_KEYS = ("friction", "holding_friction")


def _margins(value: Any, where: str) -> dict[str, float | None] | None:
    """A step's optional margins: each of MARGIN_KEYS a fraction in [0, 1], or null."""
    if value is None:
        return None
    if not isinstance(value, dict):
        raise PlanFormatError(f"{where}: expected an object, got {_type_name(value)}")
    unknown = sorted(set(value) - set(MARGIN_KEYS))
    if unknown:
        raise PlanFormatError(f"{where}: unknown field '{unknown[0]}' (known: {', '.join(MARGIN_KEYS)})")
    out: dict[str, float | None] = {}
    for key in MARGIN_KEYS:
        v = value.get(key)
        if v is not None and (isinstance(v, bool) or not isinstance(v, int | float) or not 0.0 <= v <= 1.0):
            raise PlanFormatError(f"{where}.{key}: expected a fraction in [0, 1] or null, got {v!r}")
        out[key] = None if v is None else float(v)
    return out


def _optional_array(value: Any, shape: tuple[int, ...], where: str) -> np.ndarray | None:
    return None if value is None else _array(value, shape, where)


def _plan_from_json(doc: Any, where: str) -> Plan:
    if not isinstance(doc, dict):
        raise PlanFormatError(f"{where}: expected a JSON object, got {_type_name(doc)}")
    if _depth(doc) > MAX_DEPTH:
        raise PlanFormatError(f"{where}: nested deeper than {MAX_DEPTH} levels (a plan is 6 deep)")
    schema = doc.get("schema")
    if schema != SCHEMA:
        raise PlanFormatError(f"{where}.schema: expected '{SCHEMA}', got {_short(schema)}")
    scenario = _need(doc, "scenario", dict, where)
    robot = _need(doc, "robot", dict, where)
    n = _need(robot, "finger_count", int, f"{where}.robot")
    if not 1 <= n <= MAX_FINGERS:
        raise PlanFormatError(f"{where}.robot.finger_count: expected 1..{MAX_FINGERS}, got {n}")
    steps_doc = _need(doc, "steps", list, where)
    if not steps_doc:
        raise PlanFormatError(f"{where}.steps: a plan needs at least one step")
    if len(steps_doc) > MAX_STEPS:
        raise PlanFormatError(f"{where}.steps: {len(steps_doc)} steps; at most {MAX_STEPS:,} are read")
    for key in ("planner", "statistics"):
        if key in doc and not isinstance(doc[key], dict):
            raise PlanFormatError(f"{where}.{key}: expected an object, got {_type_name(doc[key])}")
    steps = []
    poses_read = 0
    for i, sd in enumerate(steps_doc):
        w = f"{where}.steps[{i}]"
        if not isinstance(sd, dict):
            raise PlanFormatError(f"{w}: expected an object, got {_type_name(sd)}")
        pose = _unit_pose(_need(sd, "pose", list, w), f"{w}.pose", 1e-6)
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
            if not isinstance(fd, dict):
                raise PlanFormatError(f"{fw}: expected an object {{point, normal}} or null, got {_type_name(fd)}")
            normal = _array(_need(fd, "normal", list, fw), (3,), f"{fw}.normal")
            if np.linalg.norm(normal) < 1e-9:
                raise PlanFormatError(f"{fw}.normal: the contact normal is zero")
            fingers.append(FingerContact(_array(_need(fd, "point", list, fw), (3,), f"{fw}.point"), normal))
        path_doc = _need(sd, "path", list, w)
        if not path_doc:
            raise PlanFormatError(f"{w}.path: expected at least one pose (the step's own)")
        poses_read += len(path_doc)
        if poses_read > MAX_PATH_POSES:
            raise PlanFormatError(f"{w}.path: more than {MAX_PATH_POSES:,} path poses in the plan; at most that many "
                                  "are read")
        path = np.array([_unit_pose(p, f"{w}.path[{j}]", None) for j, p in enumerate(path_doc)]).reshape(-1, 7)
        mode = sd.get("env_mode")
        if mode is not None and not (isinstance(mode, list)
                                     and all(not isinstance(m, bool) and m in (0, 1) for m in mode)):
            raise PlanFormatError(f"{w}.env_mode: expected a list of 0/1 or null")
        contacts = _need(sd, "env_contacts", list, w)
        for c, contact in enumerate(contacts):
            _env_contact(contact, f"{w}.env_contacts[{c}]")
        steps.append(
            PlanStep(
                pose=pose,
                env_contacts=contacts,
                env_mode=mode,
                fingers=fingers,
                fingertips=[_optional_array(t, (3,), f"{w}.controls.fingertips[{k}]") for k, t in enumerate(tips)],
                forces=[_optional_array(f, (3,), f"{w}.controls.forces[{k}]") for k, f in enumerate(forces)],
                path=path,
                holding_forces=None if holding is None else [
                    _optional_array(f, (3,), f"{w}.controls.holding_forces[{k}]") for k, f in enumerate(holding)],
                margins=_margins(sd.get("margins"), f"{w}.margins"),
            )
        )
    seed = _need(doc, "seed", int, where)
    if seed < 0 or seed >= 2**63:
        raise PlanFormatError(f"{where}.seed: expected a whole number 0 … 2^63 − 1, got {seed}")
    return Plan(
        scenario_name=_need(scenario, "name", str, f"{where}.scenario"),
        scenario_hash=_need(scenario, "content_hash", str, f"{where}.scenario"),
        robot=_need(robot, "kind", str, f"{where}.robot"),
        units=_need(scenario, "units", str, f"{where}.scenario"),
        finger_count=n,
        seed=seed,
        steps=steps,
        planner=doc.get("planner", {}),
        statistics=doc.get("statistics", {}),
    )


def _env_contact(contact: Any, where: str) -> None:
    """An ``env_contacts`` entry: ``{point, normal, distance}``, finite, with a non-zero normal."""
    if not isinstance(contact, dict):
        raise PlanFormatError(f"{where}: expected an object {{point, normal, distance}}, got {_type_name(contact)}")
    _array(_need(contact, "point", list, where), (3,), f"{where}.point")
    normal = _array(_need(contact, "normal", list, where), (3,), f"{where}.normal")
    if np.linalg.norm(normal) < 1e-9:
        raise PlanFormatError(f"{where}.normal: the contact normal is zero")
    distance = _need(contact, "distance", (int, float), where)
    if isinstance(distance, bool) or not math.isfinite(distance):
        raise PlanFormatError(f"{where}.distance: expected a finite number, got {_short(distance)}")


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def plan_in_units(plan: Plan, units: str) -> Plan:
    """``plan`` with its lengths in ``units``; itself when they already are (forces keep their unit)."""
    k = conversion(plan.units, units)
    if k is None:
        return plan
    statistics = dict(plan.statistics)
    if (statistics.get("grasp_centroid_distance") or -1.0) > 0:
        statistics["grasp_centroid_distance"] = k.scalar(statistics["grasp_centroid_distance"])
    return replace(plan, units=units, steps=[_step_in(s, k) for s in plan.steps], statistics=statistics)


def _step_in(step: PlanStep, k: Length) -> PlanStep:
    return replace(
        step,
        pose=k.pose(step.pose),
        env_contacts=k.contacts(step.env_contacts),
        fingers=[None if f is None else FingerContact(k(f.point), f.normal) for f in step.fingers],
        fingertips=[None if p is None else k(p) for p in step.fingertips],
        path=k.pose(step.path),
    )
