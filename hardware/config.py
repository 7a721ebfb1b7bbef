"""Execution settings per robot: control rate, motion limits, safety bounds, link and stream.

Defaults are the robot configuration the stack ships with; a rig file (``--rig RIG.yaml``)
overrides any of them and names the real link. Position limits are not here: they come
from the robot model (``RobotModel.joint_limits``), the single source shared with the
planner. Velocity, acceleration and jerk limits of the real motors are not published
(docs/robots.md, Still unknown); the defaults are conservative guesses for quasi-static manipulation and
are meant to be measured and set per rig. A rig file also carries the rig's calibration
(joint zeros, hand pose or delta frames, fingertip geometry, when and how it was measured):
``hidex.calibration`` reads it into ``RobotConfig.calibration`` and writes it.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hidex.hardware.rig_fields import CALIBRATION_KEYS, RigError, parse_calibration
from hidex.hardware.rig_model import RigCalibration
from hidex.errors import HidexError, ScenarioError
from hidex.files import UnreadableFile, read_text
from hidex.hardware.protocol_serial import ACTUATORS as P_SERIAL_ACTUATORS
from hidex.hardware.protocol_serial import MAX_WAYPOINTS as P_SERIAL_MAX_WAYPOINTS
from hidex.scenario.fields import describe
from hidex.scenario.yamldoc import parse_yaml

ROBOT_KINDS = ("ddhand", "delta_array")
P_CAN_QUEUE_MAX = 0xFFFF  # STATUS.queue_capacity and FEEDBACK.queue_level are u16 (wire-protocol.md 1.3)


@dataclass(frozen=True)
class MotionLimits:
    """Per-joint velocity, acceleration and jerk limits (SI: rad or m per s, s², s³)."""

    velocity: float | tuple[float, ...]
    acceleration: float | tuple[float, ...]
    jerk: float | tuple[float, ...]
    source: str = field(default="", compare=False, repr=False)  # the rig file, for messages

    def per_joint(self, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        out = []
        for name in ("velocity", "acceleration", "jerk"):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.ndim and value.shape != (n,):
                raise HidexError(f"{self.source + ': ' if self.source else ''}limits.{name}: {value.size} values "
                                 f"for a robot of {n} joints "
                                 "(give one per joint, or one for all)")
            out.append(np.broadcast_to(value, (n,)).copy())
        return out[0], out[1], out[2]


JOINT_UNITS = {"ddhand": "rad", "delta_array": "m"}  # revolute finger joints; prismatic delta carriages


@dataclass(frozen=True)
class Safety:
    tracking_error_bound: float  # host aborts when |measured - target| exceeds this (rad or m)
    path_deviation_bound_m: float  # retimed fingertip path vs planned path
    feedback_timeout_s: float  # host watchdog: no feedback for this long (wall clock) -> abort
    device_watchdog_s: float  # device watchdog: no host frame for this long (device time) -> brake
    max_approach: float = 0.0  # rad or m: farthest the robot may start from the trajectory's first sample
    done_timeout_s: float = 5.0  # wall time allowed for the device to report the end of a stream


@dataclass(frozen=True)
class Grip:
    """How hard held fingertips press (docs/simulation.md: grip).

    A position-controlled finger placed exactly on the surface presses with no force, so each
    held fingertip is commanded ``min(max(planned normal force, min_force), max_force) /
    stiffness`` into the object along the contact's inward normal, after taking out the robot
    model's ``contact_overlap`` (``hidex.hardware.fingertips.grip_depths``; the floor only for
    a finger that squeezes the object against another finger or a staying environment
    contact). The plan's forces are read as newtons (the simulation's convention: the
    scenario's weight is in newtons).
    """

    stiffness: float  # N/m: the fingertip along the contact normal, its servo in series with its cover
    min_force: float  # N: the least each finger of a grasp presses with (a friction margin)
    max_force: float  # N: the most any held finger is commanded to press with
    # N: the fingers that stay while others relocate press this much above the plan's holding force
    # (within max_force): they carry the object alone then, and its drift from the plan takes
    # their press first
    hold_margin: float = 0.0


@dataclass(frozen=True)
class CanLink:
    """python-can bus settings; ``options`` are passed through to ``can.Bus`` unchanged."""

    interface: str = "virtual"
    channel: str = "hidex-sim"
    fd: bool = True
    nominal_bitrate: int = 1_000_000
    data_bitrate: int = 5_000_000
    node_id: int = 0
    options: dict = field(default_factory=dict)


@dataclass(frozen=True)
class SerialLink:
    port: str = ""
    baudrate: int = 57_600


@dataclass(frozen=True)
class CanStream:
    """How the host feeds the DDHand drive's set-point queue."""

    queue_capacity: int = 1024  # set-points the drive can hold (85 ms at 12 kHz)
    stream_lead: int = 960  # set-points the host keeps ahead of the last one played (80 ms: > a host stall)
    feedback_divisor: int = 12  # drive sends feedback every N cycles (1 kHz)
    status_divisor: int = 120  # drive sends status every N cycles (100 Hz)
    heartbeat_hz: float = 100.0
    max_bus_load: float = 0.9  # worst-case (full bit stuffing) load the host accepts


@dataclass(frozen=True)
class ChunkStream:
    """How the host feeds the delta modules: time-stamped waypoint chunks, interpolated at 500 Hz."""

    waypoint_interval: int = 10  # control ticks between waypoints (20 ms at 500 Hz)
    waypoints_per_chunk: int = 10  # one chunk = 200 ms of motion
    chunk_capacity: int = 8  # chunks a module can hold
    stream_lead_chunks: int = 3  # chunks the host keeps queued ahead of the module's clock
    robots_per_module: int = 4  # 2 x 2 deltas, 12 actuators
    module_ids: tuple[int, ...] = ()  # id of module 0, 1, ...; default 1, 2, ...
    poll_hz: float = 5.0  # per module: feedback and watchdog feed between chunks
    reply_timeout_s: float = 0.1
    retries: int = 2
    max_line_load: float = 0.7


@dataclass(frozen=True)
class RobotConfig:
    kind: str
    control_rate_hz: float
    limits: MotionLimits
    safety: Safety
    link: CanLink | SerialLink
    stream: CanStream | ChunkStream
    log_decimation: int  # log every N-th joint target
    grip: Grip
    hardware: bool = False  # True when loaded from a rig file (a real link)
    source: str = "defaults"
    calibration: RigCalibration | None = None  # joint zeros, frames, geometry (rig files only)


def stream_slack_s(config: RobotConfig) -> float:
    """Device time the host keeps queued ahead: the longest host stall a real-time device rides out."""
    stream = config.stream
    if isinstance(stream, CanStream):
        ahead = min(stream.stream_lead, stream.queue_capacity)
    else:
        ahead = min(stream.stream_lead_chunks, stream.chunk_capacity - 1) * stream.waypoint_interval * (
            stream.waypoints_per_chunk)
    return ahead / config.control_rate_hz


def default_config(kind: str) -> RobotConfig:
    if kind == "ddhand":
        return RobotConfig(
            kind="ddhand",
            control_rate_hz=12_000.0,
            limits=MotionLimits(velocity=2.0, acceleration=20.0, jerk=2_000.0),
            safety=Safety(
                tracking_error_bound=0.05,
                path_deviation_bound_m=0.5e-3,
                feedback_timeout_s=0.25,
                device_watchdog_s=0.02,
                max_approach=0.3,
            ),
            link=CanLink(),
            stream=CanStream(),
            log_decimation=12,
            grip=Grip(stiffness=270.0, min_force=0.3, max_force=1.0, hold_margin=0.2),
        )
    if kind == "delta_array":
        return RobotConfig(
            kind="delta_array",
            control_rate_hz=500.0,
            limits=MotionLimits(velocity=0.02, acceleration=0.2, jerk=5.0),
            safety=Safety(
                tracking_error_bound=2e-3,
                path_deviation_bound_m=0.5e-3,
                feedback_timeout_s=0.5,
                device_watchdog_s=0.1,
                max_approach=0.01,
            ),
            link=SerialLink(),
            stream=ChunkStream(),
            log_decimation=1,
            # max 2 N: the servo error of a held grip (1 mm at 2000 N/m) stays half the 2 mm bound
            grip=Grip(stiffness=660.0, min_force=0.8, max_force=2.0, hold_margin=0.2),
        )
    raise HidexError(f"robot: '{kind}' has no execution stack (choose one of {', '.join(ROBOT_KINDS)})")


# ---- rig files --------------------------------------------------------------------------

_SECTIONS = {"limits": "limits", "safety": "safety", "stream": "stream", "grip": "grip"}


def load_rig(path: Path | str, kind: str | None = None) -> RobotConfig:
    """A RobotConfig from a minimal rig YAML; every unknown key or bad value names its field.

    ``robot`` is required and must match ``kind`` when given; ``can`` (DDHand) or
    ``serial`` (delta array) names the link; ``limits``, ``safety``, ``stream``, ``grip``,
    ``control_rate_hz`` and ``log_decimation`` override the defaults; ``joints``, ``hand``
    (DDHand) or ``deltas`` (delta array) and ``calibrated`` are the calibration (rig_fields.py).
    Numbers are checked against ``RANGES`` (the wire format's field widths among them) and
    against each other (``check_consistent``).
    """
    path = Path(path)
    where = str(path)
    doc = read_rig_document(path)
    robot = doc.get("robot")
    if robot not in ROBOT_KINDS:
        raise RigError(where, "robot", f"expected one of {', '.join(ROBOT_KINDS)}, got {describe(robot)}")
    if kind is not None and robot != kind:
        raise RigError(where, "robot", f"rig is for '{robot}' but --robot is '{kind}'")
    base = default_config(robot)
    link_key, link_default = ("can", base.link) if robot == "ddhand" else ("serial", base.link)
    allowed = {"robot", link_key, "control_rate_hz", "log_decimation", *_SECTIONS, *CALIBRATION_KEYS[robot]}
    for key in doc:
        if key not in allowed:
            raise RigError(where, describe(key) if not isinstance(key, str) else key,
                           f"unknown key (allowed: {', '.join(sorted(allowed))})")
    if link_key not in doc:
        raise RigError(where, link_key, f"missing: a {robot} rig names its {link_key} link")
    link = _override(link_default, doc[link_key], where, link_key)
    if isinstance(link, SerialLink) and not link.port:
        raise RigError(where, "serial.port", "missing: the serial device, e.g. /dev/ttyUSB0")
    sections = {name: _override(getattr(base, name), doc.get(name), where, name) for name in _SECTIONS}
    sections["limits"] = dataclasses.replace(sections["limits"], source=where)
    scalars = {}
    for key in ("control_rate_hz", "log_decimation"):
        if key in doc:
            scalars[key] = _value(doc[key], getattr(base, key), where, key)
    calibration = parse_calibration(doc, where, robot)
    config = dataclasses.replace(base, link=link, hardware=True, source=where, calibration=calibration, **sections,
                                 **scalars)
    check_consistent(config, where)
    return config


def read_rig_document(path: Path) -> dict:
    """The parsed top-level mapping of a rig file (bounded like a scenario: ``hidex.files``, ``parse_yaml``)."""
    where = str(path)
    try:
        text = read_text(path)
    except UnreadableFile as exc:
        raise RigError(where, "", "no such rig file" if str(exc) == "no such file" else str(exc)) from None
    try:
        doc = parse_yaml(text, where)
    except ScenarioError as exc:
        raise RigError(where, "", f"not YAML ({exc.field}: {exc.message})" if exc.field else exc.message) from None
    if not isinstance(doc, dict):
        raise RigError(where, "", f"expected a mapping at the top level, got {describe(doc)}")
    return doc


# Allowed ranges, (least, most) inclusive, by field; None = unbounded. Wire-format widths
# (docs/wire-protocol.md): the DDHand's queue capacity and level are u16, a delta module's
# free-chunk count and waypoint interval u8, a chunk carries at most 32 waypoints, a module
# drives 12 actuators (4 robots), module ids are 1..254 (0xFF broadcasts).
RANGES: dict[str, tuple[float | None, float | None]] = {
    "control_rate_hz": (1.0, 100_000.0),
    "log_decimation": (1, 1_000_000),
    "can.node_id": (0, 15),
    "can.nominal_bitrate": (10_000, 1_000_000),
    "can.data_bitrate": (10_000, 12_000_000),
    "serial.baudrate": (300, 12_000_000),
    "stream.queue_capacity": (1, P_CAN_QUEUE_MAX),
    "stream.stream_lead": (1, P_CAN_QUEUE_MAX),
    "stream.feedback_divisor": (1, 1_000_000),
    "stream.status_divisor": (1, 1_000_000),
    "stream.max_bus_load": (None, 1.0),
    "stream.waypoint_interval": (1, 255),
    "stream.waypoints_per_chunk": (1, P_SERIAL_MAX_WAYPOINTS),
    "stream.chunk_capacity": (2, 255),
    "stream.stream_lead_chunks": (1, 254),
    "stream.robots_per_module": (1, P_SERIAL_ACTUATORS // 3),
    "stream.module_ids": (1, 254),
    "stream.retries": (0, 100),
    "stream.max_line_load": (None, 1.0),
    "grip.min_force": (0.0, None),
    "grip.hold_margin": (0.0, None),
}


def check_consistent(config: RobotConfig, where: str) -> None:
    """Rig values that each pass their own range but contradict one another."""
    grip, stream, safety = config.grip, config.stream, config.safety
    if grip.min_force > grip.max_force:
        raise RigError(where, "grip.min_force",
                       f"{grip.min_force:g} N is above grip.max_force {grip.max_force:g} N")
    rate = config.control_rate_hz
    if isinstance(stream, CanStream):
        if stream.stream_lead > stream.queue_capacity:
            raise RigError(where, "stream.stream_lead", f"{stream.stream_lead} set-points ahead do not fit the "
                           f"drive's queue (stream.queue_capacity {stream.queue_capacity})")
        link = config.link
        if isinstance(link, CanLink) and link.fd and link.data_bitrate < link.nominal_bitrate:
            raise RigError(where, "can.data_bitrate", f"{link.data_bitrate} bit/s is below can.nominal_bitrate "
                           f"{link.nominal_bitrate} (CAN FD switches to a faster data phase)")
        period = stream.feedback_divisor / rate
        if period >= safety.feedback_timeout_s:
            raise RigError(where, "stream.feedback_divisor", f"feedback every {stream.feedback_divisor} cycles "
                           f"({period:.3g} s at {rate:g} Hz) never arrives within safety.feedback_timeout_s "
                           f"{safety.feedback_timeout_s:g} s")
        if 1.0 / stream.heartbeat_hz >= safety.device_watchdog_s:
            raise RigError(where, "stream.heartbeat_hz", f"a heartbeat every {1.0 / stream.heartbeat_hz:.3g} s "
                           f"trips the drive's watchdog (safety.device_watchdog_s {safety.device_watchdog_s:g} s)")
    else:
        if stream.stream_lead_chunks >= stream.chunk_capacity:
            raise RigError(where, "stream.stream_lead_chunks", f"{stream.stream_lead_chunks} chunks ahead do not fit "
                           f"a module's queue (stream.chunk_capacity {stream.chunk_capacity}, one of them playing)")
        ids = stream.module_ids
        repeated = next((i for i, m in enumerate(ids) if m in ids[:i]), None)
        if repeated is not None:
            raise RigError(where, f"stream.module_ids[{repeated}]",
                           f"module id {ids[repeated]} is listed twice (each module has its own id)")
        if 1.0 / stream.poll_hz >= safety.feedback_timeout_s:
            raise RigError(where, "stream.poll_hz", f"a poll every {1.0 / stream.poll_hz:.3g} s never answers within "
                           f"safety.feedback_timeout_s {safety.feedback_timeout_s:g} s")
    for name in ("velocity", "acceleration", "jerk"):
        value = getattr(config.limits, name)
        joints = 4 if config.kind == "ddhand" else None
        if isinstance(value, tuple) and ((joints and len(value) != joints) or (not joints and len(value) % 3)):
            what = f"{joints} (one per DDHand joint)" if joints else "3 per delta robot"
            raise RigError(where, f"limits.{name}", f"a list needs {what} values, got {len(value)}")


def _override(default: Any, values: Any, where: str, section: str) -> Any:
    if values is None:
        return default
    if not isinstance(values, dict):
        raise RigError(where, section, f"expected a mapping, got {describe(values)}")
    fields = {f.name: f for f in dataclasses.fields(default) if f.name != "source"}
    out = {}
    for key, value in values.items():
        if not isinstance(key, str) or key not in fields:
            key = key if isinstance(key, str) else describe(key)
            raise RigError(where, f"{section}.{key}", f"unknown key (allowed: {', '.join(fields)})")
        out[key] = _value(value, getattr(default, key), where, f"{section}.{key}")
    return dataclasses.replace(default, **out)


def _value(value: Any, default: Any, where: str, name: str) -> Any:
    """``value`` checked against the type of ``default`` and ``RANGES``; other numbers must be positive."""
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise RigError(where, name, f"expected true or false, got {describe(value)}")
        return value
    if isinstance(default, str):
        if not isinstance(value, str):
            raise RigError(where, name, f"expected a string, got {describe(value)}")
        return value
    if isinstance(default, dict):
        if not isinstance(value, dict):
            raise RigError(where, name, f"expected a mapping, got {describe(value)}")
        return value
    listed = isinstance(default, tuple) or name.startswith("limits.")  # limits: scalars or one per joint
    if listed and isinstance(value, list):
        if not value:
            raise RigError(where, name, "expected a non-empty list, got an empty one")
        element = (default[0] if default else 1) if isinstance(default, tuple) else default
        return tuple(_number(v, element, where, f"{name}[{i}]", name) for i, v in enumerate(value))
    if isinstance(default, tuple):
        raise RigError(where, name, f"expected a non-empty list, got {describe(value)}")
    return _number(value, default, where, name, name)


def _number(value: Any, default: int | float, where: str, name: str, field_name: str) -> int | float:
    """One number of the type of ``default`` (an int needs a whole number) in ``RANGES[field_name]``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise RigError(where, name, f"expected a number, got {describe(value)}")
    if isinstance(value, float) and math.isnan(value):
        raise RigError(where, name, "expected a number, got NaN (not a number)")
    if not math.isfinite(value):
        raise RigError(where, name, f"expected a finite number, got {'-' if value < 0 else ''}infinity")
    if isinstance(default, int) and not isinstance(value, int):
        if not float(value).is_integer():
            raise RigError(where, name, f"expected a whole number, got {value!r}")
        value = int(value)
    low, high = RANGES.get(field_name, (None, None))
    if low is None and not value > 0:
        raise RigError(where, name, f"expected a positive number, got {value!r}")
    if low is not None and value < low:
        raise RigError(where, name, f"expected at least {low:g}, got {value!r}")
    if high is not None and value > high:
        raise RigError(where, name, f"expected at most {high:g}, got {value!r}")
    return type(default)(value)
