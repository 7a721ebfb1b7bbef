"""Delta-array driver over one shared serial line (pyserial): chunked, acknowledged, retried.

The host decimates the 500 Hz samples to waypoints every ``waypoint_interval`` ticks and
sends them per module as time-stamped chunks the module interpolates; each addressed
packet is answered (request-response, so replies never collide on the shared line), lost
or corrupted packets are retransmitted up to ``retries`` times, and the host keeps at
most ``stream_lead_chunks`` chunks ahead of the slowest module's clock. Polls keep
feedback flowing (and the modules' watchdogs fed) between chunks.
"""

from __future__ import annotations

import os
import time

import numpy as np
import serial

from hidex.hardware import faults as F
from hidex.hardware import protocol_serial as P
from hidex.hardware.busload import LinkLoad, Traffic, check_serial_load
from hidex.hardware.config import ChunkStream, RobotConfig, SerialLink
from hidex.hardware.driver import DeviceFeedback, DeviceState, DriverKind, Health, register_driver
from hidex.hardware.serial_layout import module_layout

_MODULE_FAULT_KINDS = {
    P.ModuleError.HOST_SILENT: F.HOST_SILENT,
    P.ModuleError.CRC: F.LINK_ERROR,
    P.ModuleError.SEQUENCE: F.LINK_ERROR,
    P.ModuleError.BAD_PACKET: F.LINK_ERROR,
}
BRAKE_REPEATS = 3


def chunk_packet_bytes(stream: ChunkStream) -> int:
    return P.OVERHEAD + 6 + stream.waypoints_per_chunk * P.ACTUATORS * 2


def serial_traffic(rate_hz: float, stream: ChunkStream, modules: int) -> list[Traffic]:
    """Request and reply bytes per second on the shared line (request-response: they add up)."""
    chunk_hz = rate_hz / (stream.waypoint_interval * stream.waypoints_per_chunk)
    return [
        Traffic(f"chunks ({modules} modules)", chunk_packet_bytes(stream), chunk_hz * modules),
        Traffic("chunk replies", P.REPLY_SIZE, chunk_hz * modules),
        Traffic("polls", P.OVERHEAD, stream.poll_hz * modules),
        Traffic("poll replies", P.REPLY_SIZE, stream.poll_hz * modules),
    ]


def check_serial_budget(config: RobotConfig, joints: int) -> LinkLoad:
    link, stream = config.link, config.stream
    assert isinstance(link, SerialLink) and isinstance(stream, ChunkStream)
    modules = len(module_layout(joints, stream))
    return check_serial_load(serial_traffic(config.control_rate_hz, stream, modules), link.baudrate,
                             stream.max_line_load)


class _Module:
    def __init__(self, module_id: int, joints: np.ndarray):
        self.id = module_id
        self.joints = joints
        self.seq = 0
        self.tick = 0
        self.state = P.ModuleState.IDLE
        self.underruns = 0
        self.crc_errors = 0
        self.last_reply = time.monotonic()
        self.chunks_sent = 0
        self.crc_baseline: int | None = None


def probe(link: SerialLink) -> None:
    """A port given as a device path must exist, so that a missing adapter shows before anything is
    planned. The port is not opened here: opening toggles DTR, which can reset a board on the line."""
    if "://" not in link.port and not os.path.exists(link.port):
        raise F.ExecutionFault(F.BUS_OFF, f"cannot open serial port {link.port!r}: no such device")


class DeltaSerialDriver:
    def __init__(self, config: RobotConfig, joints: int):
        assert isinstance(config.link, SerialLink) and isinstance(config.stream, ChunkStream)
        self.rate_hz = config.control_rate_hz
        self.link, self.stream = config.link, config.stream
        self.joints = joints
        self.modules = [_Module(i, j) for i, j in module_layout(joints, config.stream)]
        self.span = self.stream.waypoint_interval * self.stream.waypoints_per_chunk  # ticks per chunk
        self.port: serial.Serial | None = None
        self.reader = P.PacketReader()
        self.muted = False
        self._clear()

    def _clear(self) -> None:
        self.pending = np.zeros((0, self.joints))
        self.next_index = 0  # samples received from the executor
        self.chunked = 0  # samples already sent as chunks (waypoint ticks < chunked)
        self.frames_sent = 0
        self.last_poll = 0.0
        self.final: np.ndarray | None = None
        self.feedback: list[DeviceFeedback] = []
        for m in self.modules:
            m.seq, m.tick, m.state, m.last_reply, m.chunks_sent = 0, 0, P.ModuleState.IDLE, time.monotonic(), 0
            m.crc_baseline = None

    # ---- lifetime --------------------------------------------------------------------------
    def __enter__(self) -> "DeltaSerialDriver":
        try:
            self.port = serial.serial_for_url(self.link.port, baudrate=self.link.baudrate, timeout=0)
        except (serial.SerialException, OSError, ValueError) as exc:
            raise F.ExecutionFault(F.BUS_OFF, f"cannot open serial port {self.link.port}: {exc}") from None
        return self

    def __exit__(self, *exc) -> None:
        if self.port is not None:
            try:
                self.port.close()
            except (serial.SerialException, OSError):
                pass
            self.port = None

    # ---- packets ---------------------------------------------------------------------------
    def _write(self, packet: bytes) -> None:
        if self.muted:
            return
        try:
            self.port.write(packet)
        except (serial.SerialException, OSError) as exc:
            raise F.ExecutionFault(F.BUS_OFF, f"serial {self.link.port}: write failed ({exc})") from None
        self.frames_sent += 1

    def _read(self) -> list[P.Packet]:
        try:
            data = self.port.read(self.port.in_waiting or 1)
        except (serial.SerialException, OSError) as exc:
            raise F.ExecutionFault(F.BUS_OFF, f"serial {self.link.port}: read failed ({exc})") from None
        return self.reader.feed(data) if data else []

    def _request(self, m: _Module, ptype: P.PacketType, payload: bytes = b"") -> P.Reply | None:
        """Send one addressed packet and wait for its reply, retransmitting on timeout (None when muted)."""
        if self.muted:
            return None
        m.seq = (m.seq + 1) & 0xFFFF
        packet = P.encode_packet(P.Packet(ptype, m.id, m.seq, payload))
        errors_before = self.reader.errors
        for _ in range(1 + self.stream.retries):
            self._write(packet)
            deadline = time.monotonic() + self.stream.reply_timeout_s
            while time.monotonic() < deadline:
                for p in self._read():
                    if p.type == P.PacketType.REPLY and p.module == m.id and p.seq == m.seq:
                        return self._accept(m, P.parse_reply(p.payload))
                time.sleep(0.0002)
        if self.reader.errors > errors_before:
            raise F.ExecutionFault(F.LINK_ERROR, f"module {m.id}: {self.reader.errors - errors_before} corrupt "
                                                 f"replies, no valid answer after {1 + self.stream.retries} tries")
        raise F.ExecutionFault(F.DEVICE_SILENT, f"module {m.id} did not answer {1 + self.stream.retries} times "
                                                f"within {self.stream.reply_timeout_s:g} s")

    def _accept(self, m: _Module, r: P.Reply) -> P.Reply:
        m.tick, m.state, m.underruns = r.tick, r.state, r.underruns
        m.last_reply = time.monotonic()
        if m.crc_baseline is None:
            m.crc_baseline = r.crc_errors
        m.crc_errors = r.crc_errors - m.crc_baseline
        if m.crc_errors > 0:
            raise F.ExecutionFault(F.LINK_ERROR, f"delta module {m.id} received {m.crc_errors} corrupt packet(s) "
                                                 f"on {self.link.port}")
        if r.state == P.ModuleState.FAULT and r.error != P.ModuleError.BRAKE_COMMANDED:
            raise F.ExecutionFault(_MODULE_FAULT_KINDS.get(r.error, F.DEVICE_FAULT),
                                   f"delta module {m.id} fault {r.error.name} at tick {r.tick}")
        if r.result not in (P.ModuleError.NONE,):
            raise F.ExecutionFault(_MODULE_FAULT_KINDS.get(r.result, F.DEVICE_FAULT),
                                   f"delta module {m.id} rejected packet {r.acked_seq}: {r.result.name}")
        positions = np.full(self.joints, np.nan)
        positions[m.joints] = P.counts_to_metres(r.positions[: len(m.joints)])
        self.feedback.append(DeviceFeedback(min(r.tick, self.next_index) - 1, positions,
                                            self.chunked - r.tick))
        return r

    def _broadcast(self, ptype: P.PacketType, payload: bytes = b"") -> None:
        self._write(P.encode_packet(P.Packet(ptype, P.BROADCAST, 0, payload)))

    # ---- the driver interface ----------------------------------------------------------------
    def reset(self, timeout_s: float) -> np.ndarray:
        self._clear()
        measured = np.full(self.joints, np.nan)
        for m in self.modules:
            r = self._request(m, P.PacketType.RESET)
            m.crc_baseline = r.crc_errors
            measured[m.joints] = P.counts_to_metres(r.positions[: len(m.joints)])
        self.feedback.clear()
        return measured

    def credits(self) -> int:
        slowest = min(m.tick for m in self.modules)
        lead = min(self.stream.stream_lead_chunks, self.stream.chunk_capacity - 1)
        return max(0, slowest + lead * self.span - self.next_index)

    def send(self, first_index: int, positions: np.ndarray) -> None:
        if first_index != self.next_index:
            raise ValueError(f"set-points must be sent in order: expected {self.next_index}, got {first_index}")
        self.pending = np.vstack((self.pending, positions))
        self.next_index += len(positions)
        self._send_chunks(final=False)

    def _send_chunks(self, final: bool) -> None:
        """Send every complete chunk in ``pending``; when ``final``, pad by holding the last sample and flush."""
        interval, per_chunk = self.stream.waypoint_interval, self.stream.waypoints_per_chunk
        if final and len(self.pending):
            extra = (-(len(self.pending) - 1)) % interval  # make the last sample a waypoint
            self.pending = np.vstack((self.pending, np.repeat(self.pending[-1:], extra, axis=0)))
        while len(self.pending) >= per_chunk * interval or (final and len(self.pending)):
            count = min(per_chunk, (len(self.pending) - 1) // interval + 1)
            waypoints = self.pending[: count * interval : interval]
            for m in self.modules:
                counts = np.full((count, P.ACTUATORS), P.HOLD, dtype=np.uint16)
                counts[:, : len(m.joints)] = P.metres_to_counts(waypoints[:, m.joints])
                self._request(m, P.PacketType.CHUNK, P.chunk_payload(P.Chunk(self.chunked, interval, counts)))
                m.chunks_sent += 1
            self.chunked += count * interval
            self.pending = self.pending[count * interval :]

    def start(self) -> None:
        self._broadcast(P.PacketType.START)
        for m in self.modules:
            self._request(m, P.PacketType.POLL)

    def finish(self, last_index: int) -> None:
        """Send the remainder (padded by holding the last sample to a whole waypoint) and END."""
        self._send_chunks(final=True)
        last_tick = self.chunked - self.stream.waypoint_interval
        self.end_tick = last_tick
        for m in self.modules:
            self._request(m, P.PacketType.END, P.arg_payload(last_tick))

    def receive(self, timeout_s: float) -> list[DeviceFeedback]:
        now = time.monotonic()
        if now - self.last_poll >= 1.0 / self.stream.poll_hz:
            self.last_poll = now
            for m in self.modules:
                self._request(m, P.PacketType.POLL)
        elif timeout_s > 0:
            time.sleep(timeout_s)
        out, self.feedback = self.feedback, []
        return out

    def health(self) -> Health:
        states = {m.state for m in self.modules}
        state = (DeviceState.FAULT if P.ModuleState.FAULT in states else DeviceState.DONE
                 if states == {P.ModuleState.DONE} else DeviceState.PLAYING if P.ModuleState.PLAYING in states
                 else DeviceState.IDLE)
        played = min(min(m.tick for m in self.modules), self.next_index) - 1
        if state == DeviceState.DONE:
            played = self.next_index - 1
        return Health(state, played, sum(m.underruns for m in self.modules),
                      max(m.crc_errors for m in self.modules) + self.reader.errors,
                      time.monotonic() - min(m.last_reply for m in self.modules), self.frames_sent)

    def mute(self) -> None:
        """Fault drill: stop transmitting anything (a hung host)."""
        self.muted = True

    def unmute(self) -> None:
        self.muted = False
        self.last_poll = 0.0  # ask every module at the next receive

    def brake(self) -> None:
        """Broadcast BRAKE (unanswered, so repeated: the line may be the thing that failed)."""
        try:
            for _ in range(BRAKE_REPEATS):
                self._broadcast(P.PacketType.BRAKE)
        except F.ExecutionFault:
            pass


register_driver(DriverKind("delta_array", DeltaSerialDriver, probe, check_serial_budget))
