"""DDHand driver over CAN FD with python-can (any interface: socketcan, pcan, kvaser, virtual, ...).

Streams one packed set-point frame per control cycle into the drive's queue, keeping at
most ``stream_lead`` samples ahead of the last one the drive reported playing (credits =
lead − in-flight), sends heartbeats, and turns drive reports into feedback, health and
faults. Bit timing is configured on the interface (``ip link`` for socketcan) or through
``can.options`` of the rig file; the configured bit rates drive the bus-load check.
"""

from __future__ import annotations

import time
from typing import Callable

import can
import numpy as np

from hidex.hardware import faults as F
from hidex.hardware import protocol_can as P
from hidex.hardware.busload import LinkLoad, Traffic, CanTiming, check_can_load
from hidex.hardware.config import CanLink, CanStream, RobotConfig
from hidex.hardware.driver import DeviceFeedback, DeviceState, DriverKind, Health, register_driver

_DRIVE_FAULT_KINDS = {
    P.DriveError.HOST_SILENT: F.HOST_SILENT,
    P.DriveError.CRC: F.LINK_ERROR,
    P.DriveError.SEQUENCE: F.LINK_ERROR,
    P.DriveError.BAD_FRAME: F.LINK_ERROR,
}
_STATES = {P.DriveState.IDLE: DeviceState.IDLE, P.DriveState.PLAYING: DeviceState.PLAYING,
           P.DriveState.DONE: DeviceState.DONE, P.DriveState.FAULT: DeviceState.FAULT}


def can_traffic(rate_hz: float, stream: CanStream) -> list[Traffic]:
    """The periodic frames of a DDHand stream at ``rate_hz`` control cycles."""
    return [
        Traffic("set-points", P.SIZES[P.FrameId.SETPOINT], rate_hz),
        Traffic("feedback", P.SIZES[P.FrameId.FEEDBACK], rate_hz / stream.feedback_divisor),
        Traffic("status", P.SIZES[P.FrameId.STATUS], rate_hz / stream.status_divisor),
        Traffic("heartbeat", P.SIZES[P.FrameId.HEARTBEAT], stream.heartbeat_hz),
    ]


def check_can_budget(config: RobotConfig) -> LinkLoad:
    link, stream = config.link, config.stream
    assert isinstance(link, CanLink) and isinstance(stream, CanStream)
    timing = CanTiming(link.fd, link.nominal_bitrate, link.data_bitrate)
    return check_can_load(can_traffic(config.control_rate_hz, stream), timing, stream.max_bus_load)


def open_bus(link: CanLink) -> can.BusABC:
    """The python-can bus of ``link``; one that cannot be opened is a bus-off fault naming it."""
    try:
        return can.Bus(interface=link.interface, channel=link.channel, fd=link.fd, **link.options)
    except (can.CanError, OSError, ValueError, ImportError) as exc:
        raise F.ExecutionFault(F.BUS_OFF, f"cannot open CAN {link.interface}:{link.channel}: {exc}") from None


def probe(link: CanLink) -> None:
    """Open and close the bus, so that a missing interface shows before anything is planned."""
    open_bus(link).shutdown()


class DDHandCanDriver:
    def __init__(self, config: RobotConfig, bus_factory: Callable[[], can.BusABC] | None = None):
        assert isinstance(config.link, CanLink) and isinstance(config.stream, CanStream)
        self.rate_hz = config.control_rate_hz
        self.link, self.stream = config.link, config.stream
        self.node = config.link.node_id
        self._factory = bus_factory
        self.bus: can.BusABC | None = None
        self._setpoint_id = P.FrameId.SETPOINT + self.node
        self._ids = {int(k) + self.node: k for k in P.FrameId}
        self.muted = False
        self._clear()

    def _clear(self) -> None:
        self.next_index = 0
        self.played = -1
        self.state = P.DriveState.IDLE
        self.underruns = 0
        self.link_errors = 0
        self.frames_sent = 0
        self.last_feedback = time.monotonic()
        self.last_heartbeat = 0.0
        self.heartbeats = 0
        self.measured: np.ndarray | None = None

    # ---- lifetime ------------------------------------------------------------------------
    def __enter__(self) -> "DDHandCanDriver":
        self.bus = self._factory() if self._factory is not None else open_bus(self.link)
        return self

    def __exit__(self, *exc) -> None:
        if self.bus is not None:
            self.bus.shutdown()
            self.bus = None

    # ---- sending -------------------------------------------------------------------------
    def _put(self, arbitration_id: int, data: bytes) -> None:
        if self.muted:
            return
        msg = can.Message(arbitration_id=arbitration_id, data=data, is_extended_id=False, is_fd=self.link.fd,
                          bitrate_switch=self.link.fd)
        try:
            self.bus.send(msg)
        except can.CanError as exc:
            raise F.ExecutionFault(F.BUS_OFF, f"CAN {self.link.channel}: send failed ({exc})") from None
        self.frames_sent += 1

    def reset(self, timeout_s: float) -> np.ndarray:
        self._clear()
        self._put(P.FrameId.COMMAND + self.node, P.encode_command(self.node, P.Command.RESET, 0))
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            self.receive(0.01)
            if self.measured is not None and self.state == P.DriveState.IDLE:
                return self.measured
        raise F.ExecutionFault(F.DEVICE_SILENT, f"no answer from the DDHand drive on {self.link.channel} "
                                                f"(node {self.node}) within {timeout_s:g} s")

    def credits(self) -> int:
        limit = min(self.stream.stream_lead, self.stream.queue_capacity)
        return max(0, limit - (self.next_index - (self.played + 1)))

    def send(self, first_index: int, positions: np.ndarray) -> None:
        if first_index != self.next_index:
            raise ValueError(f"set-points must be sent in order: expected {self.next_index}, got {first_index}")
        counts = P.angles_to_counts(positions).tolist()
        for k, row in enumerate(counts):
            self._put(self._setpoint_id, P.encode_setpoint_counts(self._setpoint_id, first_index + k, row))
        self.next_index += len(counts)

    def start(self) -> None:
        self._put(P.FrameId.COMMAND + self.node, P.encode_command(self.node, P.Command.START, 0))

    def finish(self, last_index: int) -> None:
        self._put(P.FrameId.COMMAND + self.node, P.encode_command(self.node, P.Command.END, last_index))

    def mute(self) -> None:
        """Fault drill: stop transmitting anything (a hung host), keep listening."""
        self.muted = True

    def unmute(self) -> None:
        self.muted = False

    def brake(self) -> None:
        try:
            self._put(P.FrameId.BRAKE + self.node, P.encode_brake(self.node, P.DriveError.BRAKE_COMMANDED))
        except F.ExecutionFault:
            pass

    def _heartbeat(self) -> None:
        now = time.monotonic()
        if now - self.last_heartbeat >= 1.0 / self.stream.heartbeat_hz:
            self.last_heartbeat = now
            self.heartbeats += 1
            self._put(P.FrameId.HEARTBEAT + self.node, P.encode_heartbeat(self.node, self.heartbeats))

    # ---- receiving -----------------------------------------------------------------------
    def receive(self, timeout_s: float) -> list[DeviceFeedback]:
        self._heartbeat()
        out: list[DeviceFeedback] = []
        fault: F.ExecutionFault | None = None
        try:
            msg = self.bus.recv(timeout=timeout_s)
            while msg is not None:
                try:
                    fb = self._handle(msg)
                except F.ExecutionFault as exc:
                    fault = fault or exc  # drain the rest (the status after a fault) first
                    fb = None
                if fb is not None:
                    out.append(fb)
                msg = self.bus.recv(timeout=0.0)
        except can.CanError as exc:
            raise F.ExecutionFault(F.BUS_OFF, f"CAN {self.link.channel}: receive failed ({exc})") from None
        if fault is not None:
            raise fault
        return out

    def _handle(self, msg: can.Message) -> DeviceFeedback | None:
        kind = self._ids.get(msg.arbitration_id)
        data = bytes(msg.data)
        try:
            if kind == P.FrameId.FEEDBACK:
                fb = P.decode_feedback(self.node, data)
                self.state = fb.state
                self.played = P.unwrap_seq(fb.played_seq, self.next_index - 1)
                self.measured = fb.positions
                self.last_feedback = time.monotonic()
                return DeviceFeedback(self.played, fb.positions, fb.queue_level)
            if kind == P.FrameId.STATUS:
                st = P.decode_status(self.node, data)
                self.state, self.underruns = st.state, st.underruns
                self.link_errors = st.crc_errors + st.sequence_errors
                self.last_feedback = time.monotonic()
            elif kind == P.FrameId.FAULT:
                f = P.decode_fault(self.node, data)
                self.state = P.DriveState.FAULT
                if f.error != P.DriveError.BRAKE_COMMANDED:
                    raise F.ExecutionFault(_DRIVE_FAULT_KINDS.get(f.error, F.DEVICE_FAULT),
                                           f"DDHand drive fault {f.error.name} at device tick {f.tick} "
                                           f"(detail {f.detail})")
        except P.ProtocolError as exc:
            self.link_errors += 1
            raise F.ExecutionFault(F.LINK_ERROR, f"corrupt frame from the drive: {exc}") from None
        return None

    def health(self) -> Health:
        if self.bus is not None and getattr(self.bus, "state", can.BusState.ACTIVE) == can.BusState.ERROR:
            raise F.ExecutionFault(F.BUS_OFF, f"CAN {self.link.channel} is bus-off")
        return Health(_STATES[self.state], self.played, self.underruns, self.link_errors,
                      time.monotonic() - self.last_feedback, self.frames_sent)


register_driver(DriverKind(
    "ddhand", lambda config, joints, bus_factory=None: DDHandCanDriver(config, bus_factory), probe,
    lambda config, joints: check_can_budget(config), joints=P.JOINTS))
