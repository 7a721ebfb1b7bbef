"""The calibration's two file formats: measured points and recorded joint sessions (CSV).

Measured points (``hidex.points``) come from outside — a tracker export or touch-probe log —
one fingertip per row, in the planner's world frame (or, for a jig, in the robot's frame)::

    # optional comment lines
    point,finger,x_mm,y_mm,z_mm      # the unit is in the column names: x_m, x_mm or x_cm
    0,1,-12.31,0.02,51.20

``point`` is the pose index of the session it belongs to, ``finger`` the DDHand finger or
delta robot (1-based). A session (written by ``hidex-calibrate record``) is one row per pose:
``point`` then the drive-frame joint readings under the robot's joint names.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hidex.errors import HidexError
from hidex.files import UnreadableFile, read_text
from hidex.units import LENGTH_UNITS, METRES_PER_UNIT

UNITS = {u: METRES_PER_UNIT[u] for u in LENGTH_UNITS}  # metres per unit of a measured point (hidex.units)


class PointsFileError(HidexError):
    """A points or session file that cannot be read; names the file, the line and the column."""

    def __init__(self, file: Path | str, where: str, message: str):
        super().__init__(f"{file}: {where}: {message}" if where else f"{file}: {message}")


@dataclass(frozen=True)
class MeasuredPoints:
    point: np.ndarray  # (n,) pose index
    finger: np.ndarray  # (n,) 1-based
    xyz: np.ndarray  # (n, 3) metres
    source: str = ""

    def lookup(self, point: int, finger: int) -> np.ndarray | None:
        hit = np.flatnonzero((self.point == point) & (self.finger == finger))
        return self.xyz[hit[0]] if hit.size else None


@dataclass(frozen=True)
class Session:
    point: np.ndarray  # (K,)
    readings: np.ndarray  # (K, J) drive frame
    joint_names: tuple[str, ...]
    source: str = ""


def _rows(path: Path) -> tuple[list[str], list[tuple[int, list[str]]]]:
    try:
        text = read_text(path)
    except UnreadableFile as exc:
        raise PointsFileError(path, "", str(exc)) from None
    lines = [(i + 1, line) for i, line in enumerate(text.splitlines()) if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise PointsFileError(path, "", "empty: expected a header line and one row per point")
    parsed = list(csv.reader(line for _, line in lines))
    header = [h.strip() for h in parsed[0]]
    return header, [(n, [c.strip() for c in row]) for (n, _), row in zip(lines[1:], parsed[1:])]


def _number(path: Path, line: int, column: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise PointsFileError(path, f"line {line}: {column}", f"not a number: {text!r}") from None
    if not math.isfinite(value):
        raise PointsFileError(path, f"line {line}: {column}", f"must be finite, got {text}")
    return value


def _index(path: Path, line: int, column: str, text: str, minimum: int) -> int:
    value = _number(path, line, column, text)
    if not value.is_integer() or value < minimum:
        raise PointsFileError(path, f"line {line}: {column}", f"must be a whole number ≥ {minimum}, got {text}")
    return int(value)


def read_points(path: Path | str) -> MeasuredPoints:
    path = Path(path)
    header, rows = _rows(path)
    unit = next((u for u in UNITS if header[2:] == [f"x_{u}", f"y_{u}", f"z_{u}"]), None)
    if header[:2] != ["point", "finger"] or len(header) != 5 or unit is None:
        raise PointsFileError(path, "header", f"expected 'point,finger,x_m,y_m,z_m' (or x_mm/x_cm …), got {','.join(header)!r}")
    points, fingers, xyz, seen = [], [], [], set()
    for line, row in rows:
        if len(row) != 5:
            raise PointsFileError(path, f"line {line}", f"expected 5 values, got {len(row)}")
        key = (_index(path, line, "point", row[0], 0), _index(path, line, "finger", row[1], 1))
        if key in seen:
            raise PointsFileError(path, f"line {line}", f"point {key[0]} finger {key[1]} is measured twice")
        seen.add(key)
        points.append(key[0])
        fingers.append(key[1])
        xyz.append([_number(path, line, header[2 + k], row[2 + k]) * UNITS[unit] for k in range(3)])
    return MeasuredPoints(np.array(points, int), np.array(fingers, int), np.array(xyz, float).reshape(-1, 3), str(path))


def write_points(path: Path | str, points: np.ndarray, fingers: np.ndarray, xyz_m: np.ndarray, comment: str = "") -> None:
    lines = [f"# {comment}"] if comment else []
    lines.append("point,finger,x_mm,y_mm,z_mm")
    for p, f, (x, y, z) in zip(points, fingers, np.asarray(xyz_m) * 1e3):
        lines.append(f"{int(p)},{int(f)},{x:.4f},{y:.4f},{z:.4f}")
    Path(path).write_text("\n".join(lines) + "\n")


def read_session(path: Path | str, joint_names: tuple[str, ...]) -> Session:
    path = Path(path)
    header, rows = _rows(path)
    expected = ["point", *joint_names]
    if header != expected:
        raise PointsFileError(path, "header", f"expected {','.join(expected)!r} for this rig, got {','.join(header)!r}")
    if not rows:
        raise PointsFileError(path, "", "no poses recorded")
    points, readings = [], []
    for line, row in rows:
        if len(row) != len(header):
            raise PointsFileError(path, f"line {line}", f"expected {len(header)} values, got {len(row)}")
        points.append(_index(path, line, "point", row[0], 0))
        readings.append([_number(path, line, name, text) for name, text in zip(joint_names, row[1:])])
    if len(set(points)) != len(points):
        raise PointsFileError(path, "point", "a pose index appears twice")
    return Session(np.array(points, int), np.array(readings, float), tuple(joint_names), str(path))


def write_session(path: Path | str, session: Session, comment: str = "") -> None:
    lines = [f"# {comment}"] if comment else []
    lines.append(",".join(["point", *session.joint_names]))
    for p, row in zip(session.point, session.readings):
        lines.append(",".join([str(int(p)), *(f"{v:.9g}" for v in row)]))
    Path(path).write_text("\n".join(lines) + "\n")
