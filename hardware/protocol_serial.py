"""Delta-array wire protocol over one shared serial line (docs/wire-protocol.md).

Packet: sync 0xA6 0x5A | length u16 | type u8 | module u8 | seq u16 | payload | CRC-16.
``length`` counts type..payload; the CRC covers length..payload. Modules answer only
packets addressed to them (never broadcasts), so replies cannot collide on the shared
return line. Set-points travel as time-stamped chunks of waypoints that the module
interpolates linearly at its own 500 Hz clock. Integers are little-endian.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from hidex.hardware.crc import crc16

SYNC = b"\xa6\x5a"
BROADCAST = 0xFF
ACTUATORS = 12  # per module: 2 x 2 delta robots x 3 carriages
POSITION_LSB = 2e-6  # m per count of the u16 position fields: 0..0.13107 m
HOLD = 0xFFFF  # position sentinel: actuator not used by the plan, hold where it is
MAX_WAYPOINTS = 32
MAX_PAYLOAD = 6 + MAX_WAYPOINTS * ACTUATORS * 2  # the largest CHUNK
MAX_LENGTH = 4 + MAX_PAYLOAD  # the packet's length field counts type, module, seq and payload


class PacketType(IntEnum):
    CHUNK = 0x01  # host -> module: waypoints (start tick, interval, count, positions)
    POLL = 0x02  # host -> module: ask for a reply
    START = 0x03  # host -> module(s): start the clock at tick 0
    END = 0x04  # host -> module: arg = last tick of the stream
    BRAKE = 0x05  # host -> module(s): stop now, hold the measured position
    RESET = 0x06  # host -> module: clear queue, counters, faults
    REPLY = 0x81  # module -> host: answer to any addressed packet


class ModuleState(IntEnum):
    IDLE = 0
    PLAYING = 1
    DONE = 2
    FAULT = 3


class ModuleError(IntEnum):
    NONE = 0
    HOST_SILENT = 1
    UNDERRUN = 2
    CRC = 3
    SEQUENCE = 4  # chunk does not continue the previous one
    OVERFLOW = 5
    LIMIT = 6
    BRAKE_COMMANDED = 7
    BAD_PACKET = 8


class ProtocolError(ValueError):
    """A packet that cannot be built or parsed."""


@dataclass(frozen=True)
class Packet:
    type: PacketType
    module: int
    seq: int
    payload: bytes


@dataclass(frozen=True)
class Chunk:
    start_tick: int
    interval: int  # ticks between waypoints
    positions: np.ndarray  # (count, 12) counts (uint16), HOLD for unused actuators


@dataclass(frozen=True)
class Reply:
    acked_seq: int
    result: ModuleError  # NONE when the acknowledged packet was accepted
    state: ModuleState
    error: ModuleError  # the module's latched fault
    tick: int  # module clock, 500 Hz ticks since START
    chunks_free: int
    underruns: int
    crc_errors: int
    positions: np.ndarray  # (12,) counts, measured


_HEADER = struct.Struct("<2sHBBH")  # sync, length, type, module, seq
_CHUNK_HEAD = struct.Struct("<IBB")
_REPLY = struct.Struct("<HBBBIBHH12H")
_ARG = struct.Struct("<I")
_CRC = struct.Struct("<H")
OVERHEAD = _HEADER.size + _CRC.size  # bytes around a payload
REPLY_SIZE = OVERHEAD + _REPLY.size


def encode_packet(p: Packet) -> bytes:
    if len(p.payload) > MAX_PAYLOAD:
        raise ProtocolError(f"payload of {len(p.payload)} bytes exceeds {MAX_PAYLOAD}")
    head = _HEADER.pack(SYNC, 4 + len(p.payload), p.type, p.module, p.seq & 0xFFFF)
    body = head[2:] + p.payload
    return SYNC + body + _CRC.pack(crc16(body))


def chunk_payload(c: Chunk) -> bytes:
    pos = np.asarray(c.positions)
    count = len(pos)
    if not 1 <= count <= MAX_WAYPOINTS or pos.shape[1:] != (ACTUATORS,):
        raise ProtocolError(f"chunk needs 1..{MAX_WAYPOINTS} waypoints x {ACTUATORS} actuators, got {pos.shape}")
    if not 1 <= c.interval <= 255:
        raise ProtocolError(f"chunk interval {c.interval} outside 1..255 ticks")
    return _CHUNK_HEAD.pack(c.start_tick, c.interval, count) + pos.astype("<u2").tobytes()


def parse_chunk(payload: bytes) -> Chunk:
    if len(payload) < _CHUNK_HEAD.size:
        raise ProtocolError("chunk: too short")
    start, interval, count = _CHUNK_HEAD.unpack_from(payload)
    if len(payload) != _CHUNK_HEAD.size + count * ACTUATORS * 2 or count == 0 or interval == 0:
        raise ProtocolError(f"chunk: {len(payload)} bytes do not hold {count} waypoints")
    positions = np.frombuffer(payload, dtype="<u2", offset=_CHUNK_HEAD.size).reshape(count, ACTUATORS)
    return Chunk(start, interval, positions.astype(np.uint16))


def reply_payload(r: Reply) -> bytes:
    return _REPLY.pack(
        r.acked_seq & 0xFFFF,
        r.result,
        r.state,
        r.error,
        r.tick & 0xFFFFFFFF,
        min(r.chunks_free, 255),
        min(r.underruns, 0xFFFF),
        min(r.crc_errors, 0xFFFF),
        *np.asarray(r.positions, dtype=np.uint16).tolist(),
    )


def parse_reply(payload: bytes) -> Reply:
    if len(payload) != _REPLY.size:
        raise ProtocolError(f"reply: {len(payload)} bytes, expected {_REPLY.size}")
    seq, result, state, error, tick, free, under, crc, *pos = _REPLY.unpack(payload)
    try:
        return Reply(seq, ModuleError(result), ModuleState(state), ModuleError(error), tick, free, under, crc,
                     np.array(pos, dtype=np.uint16))
    except ValueError as exc:
        raise ProtocolError(f"reply: {exc}") from None


def arg_payload(value: int) -> bytes:
    return _ARG.pack(value & 0xFFFFFFFF)


def parse_arg(payload: bytes) -> int:
    if len(payload) != _ARG.size:
        raise ProtocolError(f"argument: {len(payload)} bytes, expected {_ARG.size}")
    return _ARG.unpack(payload)[0]


def metres_to_counts(positions: np.ndarray) -> np.ndarray:
    p = np.asarray(positions, dtype=float)
    if not np.all((p >= 0) & (p <= (HOLD - 1) * POSITION_LSB)):
        raise ProtocolError("actuator position outside 0..0.13107 m")
    return np.rint(p / POSITION_LSB).astype(np.uint16)


def counts_to_metres(counts: np.ndarray) -> np.ndarray:
    return np.asarray(counts, dtype=float) * POSITION_LSB


class PacketReader:
    """Incremental decoder for a byte stream: finds sync, checks length and CRC, resynchronises.

    ``feed`` returns the packets completed by the new bytes; ``errors`` counts discarded
    candidates (bad CRC, impossible length), the evidence of corrupted or dropped bytes.
    """

    def __init__(self) -> None:
        self._buf = bytearray()
        self.errors = 0

    def feed(self, data: bytes) -> list[Packet]:
        self._buf += data
        out: list[Packet] = []
        buf = self._buf
        while True:
            start = buf.find(SYNC)
            if start < 0:
                del buf[: max(0, len(buf) - 1)]  # keep a possible first sync byte
                return out
            if start:
                del buf[:start]
            if len(buf) < _HEADER.size:
                return out
            _, length, ptype, module, seq = _HEADER.unpack_from(buf)
            if not 4 <= length <= MAX_LENGTH:
                self.errors += 1
                del buf[:1]
                continue
            total = 2 + 2 + length + 2
            if len(buf) < total:
                return out
            body = bytes(buf[2 : 4 + length])
            if _CRC.unpack_from(buf, 4 + length)[0] != crc16(body):
                self.errors += 1
                del buf[:1]
                continue
            del buf[:total]
            try:
                out.append(Packet(PacketType(ptype), module, seq, body[6:]))
            except ValueError:
                self.errors += 1
