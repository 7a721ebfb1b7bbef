"""DDHand wire protocol over CAN FD: ids, frame layouts, scales and codes (docs/wire-protocol.md).

One set-point frame per 12 kHz control cycle carries all four joint targets with a
sequence number; the drive queues them and plays them on its own clock. Every frame ends
with a CRC-16 over (arbitration id, payload) so corruption is caught end to end, on top
of the bus's own CRC. All integers are little-endian.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from hidex.hardware.crc import crc16

JOINTS = 4
ANGLE_LSB = 1e-4  # rad per count of the int16 joint fields: ±3.2767 rad
ANGLE_MAX = 32767 * ANGLE_LSB


class FrameId(IntEnum):
    """Base arbitration ids (11-bit); the node id (0..15) is added. Lower id wins arbitration."""

    BRAKE = 0x080  # host -> drive: stop now, hold measured position
    SETPOINT = 0x100  # host -> drive: one control cycle's targets
    COMMAND = 0x110  # host -> drive: reset, start, end of stream
    HEARTBEAT = 0x120  # host -> drive: liveness while not streaming
    FEEDBACK = 0x180  # drive -> host: every `feedback_divisor` cycles
    STATUS = 0x190  # drive -> host: 100 Hz and on request
    FAULT = 0x1A0  # drive -> host: once, when the drive faults


class Command(IntEnum):
    RESET = 1  # clear queue, counters and faults; arg = queue start sequence
    START = 2  # begin playing; arg = first sequence
    END = 3  # end of stream; arg = last sequence (32-bit index)
    STATUS_REQUEST = 4


class DriveState(IntEnum):
    IDLE = 0
    PLAYING = 1
    DONE = 2  # played the last set-point, holding it
    FAULT = 3  # braked, holding the measured position until RESET


class DriveError(IntEnum):
    NONE = 0
    HOST_SILENT = 1  # no host frame within the watchdog
    UNDERRUN = 2  # queue ran dry while playing (counted; fatal only through HOST_SILENT)
    CRC = 3  # a frame failed its CRC
    SEQUENCE = 4  # a set-point arrived out of sequence (lost frame)
    OVERFLOW = 5  # a set-point arrived with the queue full
    LIMIT = 6  # a target outside the drive's joint limits
    BRAKE_COMMANDED = 7
    BAD_FRAME = 8  # unknown command or wrong length


class ProtocolError(ValueError):
    """A frame that cannot be decoded: wrong length, CRC mismatch, bad field."""


class LengthError(ProtocolError):
    """A frame of the wrong length (truncated or padded)."""


@dataclass(frozen=True)
class Setpoint:
    seq: int  # 16-bit sequence number (cycle index mod 2^16)
    targets: np.ndarray  # (4,) rad


@dataclass(frozen=True)
class Feedback:
    played_seq: int  # 16-bit sequence of the last played set-point
    queue_level: int
    state: DriveState
    error: DriveError
    positions: np.ndarray  # (4,) rad, measured


@dataclass(frozen=True)
class Status:
    tick: int  # device clock, cycles since START
    underruns: int
    crc_errors: int
    sequence_errors: int
    state: DriveState
    error: DriveError
    queue_capacity: int


@dataclass(frozen=True)
class Fault:
    error: DriveError
    state: DriveState
    tick: int
    played_seq: int
    detail: int


_SETPOINT = struct.Struct("<H4h")
_FEEDBACK = struct.Struct("<HHBB4h")
_STATUS = struct.Struct("<IHHHBBH")
_COMMAND = struct.Struct("<BIB")
_HEARTBEAT = struct.Struct("<H")
_BRAKE = struct.Struct("<BB")
_FAULT = struct.Struct("<BBIHH")
_CRC = struct.Struct("<H")
_ID = struct.Struct("<H")
# Payload sizes on the wire (layout + CRC); every one is a valid CAN FD length.
SIZES = {
    FrameId.SETPOINT: _SETPOINT.size + 2,
    FrameId.FEEDBACK: _FEEDBACK.size + 2,
    FrameId.STATUS: _STATUS.size + 2,
    FrameId.COMMAND: _COMMAND.size + 2,
    FrameId.HEARTBEAT: _HEARTBEAT.size + 2,
    FrameId.BRAKE: _BRAKE.size + 2,
    FrameId.FAULT: _FAULT.size + 2,
}


def _seal(frame_id: int, body: bytes) -> bytes:
    return body + _CRC.pack(crc16(body, crc16(_ID.pack(frame_id))))


def _open(frame_id: int, data: bytes, size: int) -> bytes:
    """The body of a frame after checking its length and CRC."""
    if len(data) != size:
        raise LengthError(f"frame 0x{frame_id:03x}: {len(data)} bytes, expected {size}")
    body = bytes(data[:-2])
    if _CRC.unpack_from(data, size - 2)[0] != crc16(body, crc16(_ID.pack(frame_id))):
        raise ProtocolError(f"frame 0x{frame_id:03x}: CRC mismatch")
    return body


def angles_to_counts(angles: np.ndarray) -> np.ndarray:
    """int16 counts of joint angles; raises when an angle is outside ±ANGLE_MAX."""
    a = np.asarray(angles, dtype=float)
    if not np.all(np.abs(a) <= ANGLE_MAX):
        raise ProtocolError(f"joint angle outside ±{ANGLE_MAX:.4f} rad: {a[np.abs(a) > ANGLE_MAX][:3]}")
    return np.rint(a / ANGLE_LSB).astype(np.int16)


def encode_setpoint(node: int, seq: int, targets: np.ndarray) -> bytes:
    counts = angles_to_counts(targets)
    return _seal(FrameId.SETPOINT + node, _SETPOINT.pack(seq & 0xFFFF, *counts.tolist()))


def encode_setpoint_counts(frame_id: int, seq: int, counts: tuple[int, int, int, int]) -> bytes:
    """Hot-path variant for pre-quantised targets (the executor quantises a whole trajectory at once)."""
    return _seal(frame_id, _SETPOINT.pack(seq & 0xFFFF, *counts))


def decode_setpoint(node: int, data: bytes) -> Setpoint:
    seq, *counts = _SETPOINT.unpack(_open(FrameId.SETPOINT + node, data, SIZES[FrameId.SETPOINT]))
    return Setpoint(seq, np.array(counts, dtype=float) * ANGLE_LSB)


def decode_setpoint_counts(frame_id: int, data: bytes) -> tuple[int, tuple[int, ...]]:
    """Hot-path variant for the drive: (seq, raw int16 counts) of a set-point with full id ``frame_id``."""
    seq, *counts = _SETPOINT.unpack(_open(frame_id, data, SIZES[FrameId.SETPOINT]))
    return seq, tuple(counts)


def encode_feedback(node: int, fb: Feedback) -> bytes:
    counts = angles_to_counts(fb.positions)
    body = _FEEDBACK.pack(fb.played_seq & 0xFFFF, fb.queue_level, fb.state, fb.error, *counts.tolist())
    return _seal(FrameId.FEEDBACK + node, body)


def decode_feedback(node: int, data: bytes) -> Feedback:
    seq, level, state, error, *counts = _FEEDBACK.unpack(_open(FrameId.FEEDBACK + node, data, SIZES[FrameId.FEEDBACK]))
    return Feedback(seq, level, _enum(DriveState, state), _enum(DriveError, error), np.array(counts, float) * ANGLE_LSB)


def encode_status(node: int, st: Status) -> bytes:
    body = _STATUS.pack(
        st.tick & 0xFFFFFFFF,
        min(st.underruns, 0xFFFF),
        min(st.crc_errors, 0xFFFF),
        min(st.sequence_errors, 0xFFFF),
        st.state,
        st.error,
        st.queue_capacity,
    )
    return _seal(FrameId.STATUS + node, body)


def decode_status(node: int, data: bytes) -> Status:
    tick, under, crc, seq, state, error, cap = _STATUS.unpack(_open(FrameId.STATUS + node, data, SIZES[FrameId.STATUS]))
    return Status(tick, under, crc, seq, _enum(DriveState, state), _enum(DriveError, error), cap)


def encode_command(node: int, command: Command, arg: int = 0) -> bytes:
    return _seal(FrameId.COMMAND + node, _COMMAND.pack(command, arg & 0xFFFFFFFF, 0))


def decode_command(node: int, data: bytes) -> tuple[Command, int]:
    cmd, arg, _ = _COMMAND.unpack(_open(FrameId.COMMAND + node, data, SIZES[FrameId.COMMAND]))
    return _enum(Command, cmd), arg


def encode_heartbeat(node: int, counter: int) -> bytes:
    return _seal(FrameId.HEARTBEAT + node, _HEARTBEAT.pack(counter & 0xFFFF))


def decode_heartbeat(node: int, data: bytes) -> int:
    return _HEARTBEAT.unpack(_open(FrameId.HEARTBEAT + node, data, SIZES[FrameId.HEARTBEAT]))[0]


def encode_brake(node: int, reason: DriveError) -> bytes:
    return _seal(FrameId.BRAKE + node, _BRAKE.pack(reason, 0))


def decode_brake(node: int, data: bytes) -> DriveError:
    return _enum(DriveError, _BRAKE.unpack(_open(FrameId.BRAKE + node, data, SIZES[FrameId.BRAKE]))[0])


def encode_fault(node: int, f: Fault) -> bytes:
    body = _FAULT.pack(f.error, f.state, f.tick & 0xFFFFFFFF, f.played_seq & 0xFFFF, f.detail & 0xFFFF)
    return _seal(FrameId.FAULT + node, body)


def decode_fault(node: int, data: bytes) -> Fault:
    error, state, tick, seq, detail = _FAULT.unpack(_open(FrameId.FAULT + node, data, SIZES[FrameId.FAULT]))
    return Fault(_enum(DriveError, error), _enum(DriveState, state), tick, seq, detail)


def unwrap_seq(seq16: int, reference: int) -> int:
    """The full index whose low 16 bits are ``seq16``, nearest to (and normally ≤) ``reference``."""
    return reference - ((reference - seq16) & 0xFFFF)


def _enum(kind: type[IntEnum], value: int):
    try:
        return kind(value)
    except ValueError:
        raise ProtocolError(f"{kind.__name__}: unknown value {value}") from None
