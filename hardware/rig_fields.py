"""Reading the calibration sections of a rig file; every mistake names the file and the field.

Sections (all optional; docs/calibration.md has the full format)::

    joints:     {sign: [...], zero_offset: [...], lower: [...], upper: [...]}   # per joint
    hand:       {pose: [x, y, z, qx, qy, qz, qw], fingertip: {end_offset_x: ..., ...}}   # DDHand
    deltas:     {fingertip_length: 0.0, base_poses: [[x, y, z, qx, qy, qz, qw], ...]}  # delta array
    calibrated: {joint_zeros: {...}, frames: {...}, verification: {...}}     # when and how

Checks reuse the scenario loader's ``Field`` (types, finite numbers, lengths) and add the
rig's own: signs are ±1, limits are ordered, quaternions have unit length.
"""

from __future__ import annotations

import datetime as dt
from dataclasses import fields
from pathlib import Path

import numpy as np

from hidex.hardware.rig_model import (
    PROCEDURES,
    DeltaFrames,
    FingertipGeometry,
    HandFrame,
    JointMap,
    ProcedureRecord,
    RigCalibration,
)
from hidex.errors import HidexError, ScenarioError
from hidex.scenario.fields import Field, LoadContext

DDHAND_JOINTS = 4
QUATERNION_TOLERANCE = 1e-3  # |‖q‖ − 1| allowed before normalising: catches typos, keeps rounding
CALIBRATION_KEYS = {"ddhand": ("joints", "hand", "calibrated"), "delta_array": ("joints", "deltas", "calibrated")}
_RECORD_KEYS = ("date", "method", "points", "rms_m", "max_m", "tolerance_m", "residuals_m", "outliers")
_FINGERTIP_KEYS = tuple(f.name for f in fields(FingertipGeometry))


class RigError(HidexError):
    """A rig file that cannot be used; names the file and the field."""

    def __init__(self, file: str, field_name: str, message: str):
        self.file, self.field, self.message = file, field_name, message
        super().__init__(f"{file}: {field_name}: {message}" if field_name else f"{file}: {message}")


def parse_calibration(doc: dict, where: str, kind: str) -> RigCalibration:
    """The calibration sections of a parsed rig document (``kind``: the rig's robot)."""
    root = Field(doc, "", where, Path(where).parent, LoadContext())
    try:
        return _calibration(root, kind)
    except ScenarioError as exc:
        raise RigError(exc.file, exc.field, exc.message) from None


def _calibration(root: Field, kind: str) -> RigCalibration:
    deltas = _deltas(root.get("deltas")) if kind == "delta_array" and root.get("deltas") else None
    hand = _hand(root.get("hand")) if kind == "ddhand" and root.get("hand") else None
    joints = _joints(root.get("joints"), kind, deltas) if root.get("joints") else None
    records = {}
    section = root.get("calibrated")
    if section is not None:
        section.check_keys(PROCEDURES)
        records = {name: _record(section.require(name)) for name in PROCEDURES if section.get(name)}
    return RigCalibration(kind, joints, hand, deltas, records, root.file)


def _joints(node: Field, kind: str, deltas: DeltaFrames | None) -> JointMap:
    node.check_keys(("sign", "zero_offset", "lower", "upper"))
    sign_field, offset_field = node.require("sign"), node.require("zero_offset")
    sign, offset = sign_field.vector(), offset_field.vector()
    count = len(sign)
    if kind == "ddhand" and count != DDHAND_JOINTS:
        raise sign_field.error(f"must have {DDHAND_JOINTS} entries (one per DDHand joint), got {count}")
    if kind == "delta_array":
        expected = 3 * deltas.count if deltas is not None else None
        if count == 0 or count % 3 or (expected is not None and count != expected):
            what = f"{expected} (3 per robot in deltas.base_poses)" if expected else "3 per robot"
            raise sign_field.error(f"must have {what} entries, got {count}")
    for item, value in zip(sign_field.items(), sign):
        if value not in (-1.0, 1.0):
            raise item.error(f"a joint sign is 1 or -1, got {value:g}")
    if len(offset) != count:
        raise offset_field.error(f"must have {count} entries (as many as sign), got {len(offset)}")
    limits = {}
    for name in ("lower", "upper"):
        child = node.get(name)
        if child is not None:
            limits[name] = child.vector(count)
    if "lower" in limits and "upper" in limits and np.any(limits["lower"] >= limits["upper"]):
        j = int(np.argmax(limits["lower"] >= limits["upper"]))
        raise node.require("lower").items()[j].error(f"must be below upper[{j}] = {limits['upper'][j]:g}")
    return JointMap(sign, offset, limits.get("lower"), limits.get("upper"))


def _unit_pose(node: Field) -> np.ndarray:
    raw = node.vector(7)
    norm = float(np.linalg.norm(raw[3:]))
    if abs(norm - 1.0) > QUATERNION_TOLERANCE:
        raise node.error(f"quaternion [qx, qy, qz, qw] has length {norm:.4g}; it must be a unit quaternion "
                         "(identity is [0, 0, 0, 1])")
    return node.pose()


def _hand(node: Field) -> HandFrame:
    node.check_keys(("pose", "fingertip"))
    geometry = FingertipGeometry()
    tip = node.get("fingertip")
    if tip is not None:
        tip.check_keys(_FINGERTIP_KEYS)
        values = {k: tip.require(k).number(gt=0) for k in _FINGERTIP_KEYS if tip.get(k) is not None}
        geometry = FingertipGeometry(**values)
    return HandFrame(_unit_pose(node.require("pose")), geometry)


def _deltas(node: Field) -> DeltaFrames:
    node.check_keys(("base_poses", "fingertip_length"))
    poses = node.require("base_poses").items()
    if not poses:
        raise node.require("base_poses").error("must list one pose per delta robot, got none")
    length = node.get("fingertip_length")
    return DeltaFrames(np.array([_unit_pose(p) for p in poses]), length.number(ge=0) if length is not None else 0.0)


def _date(node: Field) -> str:
    value = node.value
    if isinstance(value, dt.date):  # YAML reads an unquoted ISO date/time as a date
        return value.isoformat()
    text = node.string()
    try:
        dt.datetime.fromisoformat(text.replace("Z", "+00:00"))
    except ValueError:
        raise node.error(f"must be an ISO 8601 date or time (e.g. 2024-05-01T14:30:00Z), got {text!r}") from None
    return text


def _record(node: Field) -> ProcedureRecord:
    node.check_keys(_RECORD_KEYS)
    residuals = node.get("residuals_m")
    outliers = node.get("outliers")
    return ProcedureRecord(
        date=_date(node.require("date")),
        method=node.require("method").string(),
        points=node.require("points").integer(ge=1),
        rms_m=node.require("rms_m").number(ge=0),
        max_m=node.require("max_m").number(ge=0),
        tolerance_m=node.require("tolerance_m").number(gt=0),
        residuals_m=tuple(float(r.number(ge=0)) for r in residuals.items()) if residuals else (),
        outliers=tuple(int(i.integer(ge=0)) for i in outliers.items()) if outliers else (),
    )
