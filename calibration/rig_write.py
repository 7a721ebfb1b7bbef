"""Writing a rig file: the input rig's own sections kept, its calibration sections replaced.

The output is validated by loading it back (``hidex.hardware.config.load_rig``), so a rig
file this writes is always one ``hidex-run --hardware`` accepts.
"""

from __future__ import annotations

import datetime as dt
from pathlib import Path

import numpy as np
import yaml

from hidex.hardware.rig_model import ProcedureRecord, RigCalibration
from hidex.hardware.config import load_rig, read_rig_document

HEADER = "# Rig file written by hidex-calibrate (format: docs/calibration.md).\n"


def now_iso() -> str:
    return dt.datetime.now(dt.timezone.utc).replace(microsecond=0).isoformat().replace("+00:00", "Z")


def read_document(path: Path | str) -> dict:
    return read_rig_document(Path(path))


def _floats(values: np.ndarray, digits: int = 9) -> list:
    return [float(f"{v:.{digits}g}") for v in np.asarray(values, dtype=float).ravel()]


def _record(r: ProcedureRecord) -> dict:
    out = {"date": r.date, "method": r.method, "points": r.points, "rms_m": float(f"{r.rms_m:.4g}"),
           "max_m": float(f"{r.max_m:.4g}"), "tolerance_m": r.tolerance_m,
           "residuals_m": _floats(r.residuals_m, 4)}
    if r.outliers:
        out["outliers"] = list(r.outliers)
    return out


def calibration_sections(c: RigCalibration) -> dict:
    out: dict = {}
    if c.joints is not None:
        joints = {"sign": [int(s) for s in c.joints.sign], "zero_offset": _floats(c.joints.zero_offset)}
        for name in ("lower", "upper"):
            if getattr(c.joints, name) is not None:
                joints[name] = _floats(getattr(c.joints, name))
        out["joints"] = joints
    if c.hand is not None:
        tip = c.hand.fingertip
        out["hand"] = {"pose": _floats(c.hand.pose),
                       "fingertip": {k: float(getattr(tip, k)) for k in tip.__dataclass_fields__}}
    if c.deltas is not None:
        out["deltas"] = {"fingertip_length": float(c.deltas.fingertip_length),
                         "base_poses": [_floats(p) for p in c.deltas.base_poses]}
    if c.records:
        out["calibrated"] = {name: _record(r) for name, r in c.records.items()}
    return out


def write_rig(path: Path | str, document: dict, calibration: RigCalibration) -> None:
    """``document`` (the input rig's parsed YAML) with ``calibration``'s sections, written and re-validated."""
    doc = {k: v for k, v in document.items() if k not in ("joints", "hand", "deltas", "calibrated")}
    doc.update(calibration_sections(calibration))
    Path(path).write_text(HEADER + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=110))
    load_rig(path, calibration.kind)
