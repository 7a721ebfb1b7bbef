"""A mock DDHand drive: the device side of the CAN FD protocol (hidex.hardware.protocol_can).

``DrivePeer`` is the firmware logic — queue, sequence and CRC checks, limit check, 12 kHz
playback on a simulated clock, watchdog, feedback — with no I/O. ``serve`` connects it to
a python-can bus in a thread. The device clock is simulated: it advances one tick per
played (or held) cycle, not with the wall clock. Because this peer is much faster than a
Python host, it waits (clock frozen) while its queue is empty, up to ``host_stall_grace_s``
of wall time; past that it ticks on as the real drive would — holding the last target,
counting underruns, and tripping the host-silence watchdog, then braking.

With ``paced_lead`` (simulation) the drive also waits until the host has topped its queue up
to that lead before playing a feedback block. The host's flow control sends sample k + lead
only after it has checked the feedback up to k, so the drive is never more than one block
ahead of the host's checks: a brake after a bad feedback lands at the same tick in every run,
however the threads are scheduled. After ``END`` (no more set-points to wait for) it plays on.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field

import can
import numpy as np

from hidex.hardware import protocol_can as P
from hidex.sim.peers.dynamics import FirstOrderDynamics, JointDynamics
from hidex.sim.peers.faults import PeerFault, corrupt, drop


@dataclass(frozen=True)
class DriveSettings:
    node: int = 0
    rate_hz: float = 12_000.0
    queue_capacity: int = 1024
    feedback_divisor: int = 12
    status_divisor: int = 120
    watchdog_ticks: int = 240  # 20 ms of host silence while playing -> fault, brake
    lower: np.ndarray = field(default_factory=lambda: np.full(P.JOINTS, -P.ANGLE_MAX))
    upper: np.ndarray = field(default_factory=lambda: np.full(P.JOINTS, P.ANGLE_MAX))
    home: np.ndarray = field(default_factory=lambda: np.zeros(P.JOINTS))
    time_constant_s: float = 0.002
    host_stall_grace_s: float = 0.5
    paced_lead: int = 0  # simulation: the host's stream lead the drive waits for (0: never wait)


class DrivePeer:
    """Firmware state machine. ``receive`` takes one frame; ``play`` advances the clock."""

    def __init__(self, settings: DriveSettings, dynamics: JointDynamics | None = None, fault: PeerFault = PeerFault()):
        self.s = settings
        self.dynamics = dynamics or FirstOrderDynamics(P.JOINTS, 1.0 / settings.rate_hz, settings.time_constant_s)
        self.dynamics.reset(settings.home)
        self.fault = fault
        self.outbox: list[tuple[int, bytes]] = []
        self._ids = {int(k) + settings.node: k for k in P.FrameId}
        # joint limits as plain floats: checked on every set-point, 12 000 times a second
        self._limits = ((settings.lower - 1e-9).tolist(), (settings.upper + 1e-9).tolist())
        self._reset(0)

    # ---- state -------------------------------------------------------------------------
    def _reset(self, first_seq: int) -> None:
        self.state = P.DriveState.IDLE
        self.error = P.DriveError.NONE
        self.queue: list[tuple[int, int, int, int]] = []
        self.head = 0  # index of the next set-point to play in ``queue``
        self.next_seq = first_seq & 0xFFFF
        self.played_seq = (first_seq - 1) & 0xFFFF
        self.end_seq: int | None = None
        self.tick = 0
        self.last_host_tick = 0
        self.underruns = 0
        self.crc_errors = 0
        self.sequence_errors = 0
        self.target = self.dynamics.positions
        self.stuck_at: float | None = None
        self.fault_tick = self.fault_host_tick = -1  # device tick, and its last host frame, when it faulted

    @property
    def queue_level(self) -> int:
        return len(self.queue) - self.head

    @property
    def silent(self) -> bool:
        return self.fault.due("device-silent", self.tick)

    def _send(self, base: P.FrameId, data: bytes) -> None:
        if not self.silent:
            self.outbox.append((base + self.s.node, data))

    def _measured(self) -> np.ndarray:
        return np.clip(self.dynamics.positions, -P.ANGLE_MAX, P.ANGLE_MAX)

    def status(self) -> P.Status:
        return P.Status(self.tick, self.underruns, self.crc_errors, self.sequence_errors, self.state, self.error,
                        self.s.queue_capacity)

    def heartbeat(self) -> None:
        """The drive's periodic status, sent in every state (the host's feedback watchdog relies on it)."""
        self._send_status()

    def _send_status(self) -> None:
        self._send(P.FrameId.STATUS, P.encode_status(self.s.node, self.status()))

    def _send_feedback(self) -> None:
        fb = P.Feedback(self.played_seq, self.queue_level, self.state, self.error, self._measured())
        self._send(P.FrameId.FEEDBACK, P.encode_feedback(self.s.node, fb))

    def _trip(self, error: P.DriveError, detail: int = 0) -> None:
        """Fault: brake (hold the measured position), report once, ignore set-points until RESET."""
        if self.state == P.DriveState.FAULT:
            return
        self.state = P.DriveState.FAULT
        self.error = error
        self.fault_tick, self.fault_host_tick = self.tick, self.last_host_tick
        self.target = self.dynamics.positions
        self.queue, self.head = [], 0
        f = P.Fault(error, self.state, self.tick, self.played_seq, detail)
        self._send(P.FrameId.FAULT, P.encode_fault(self.s.node, f))
        self._send_status()

    # ---- frames ------------------------------------------------------------------------
    def receive(self, arbitration_id: int, data: bytes) -> None:
        kind = self._ids.get(arbitration_id)
        if kind is None or kind in (P.FrameId.FEEDBACK, P.FrameId.STATUS, P.FrameId.FAULT):
            return  # not for this drive
        if self.fault.due("corrupt-frame", self.tick) and kind == P.FrameId.SETPOINT:
            data = corrupt(data)
        if self.fault.due("drop-bytes", self.tick) and kind == P.FrameId.SETPOINT:
            data = drop(data)
        try:
            if kind == P.FrameId.SETPOINT:
                self._setpoint(arbitration_id, data)
            elif kind == P.FrameId.COMMAND:
                self._command(*P.decode_command(self.s.node, data))
            elif kind == P.FrameId.HEARTBEAT:
                P.decode_heartbeat(self.s.node, data)
            elif kind == P.FrameId.BRAKE:
                P.decode_brake(self.s.node, data)
                self._trip(P.DriveError.BRAKE_COMMANDED)
        except P.ProtocolError as exc:
            self.crc_errors += 1
            error = P.DriveError.BAD_FRAME if isinstance(exc, P.LengthError) else P.DriveError.CRC
            self._trip(error, detail=arbitration_id)
            return
        self.last_host_tick = self.tick

    def _setpoint(self, arbitration_id: int, data: bytes) -> None:
        seq, counts = P.decode_setpoint_counts(arbitration_id, data)
        if self.state == P.DriveState.FAULT:
            return
        if seq != self.next_seq:
            self.sequence_errors += 1
            self._trip(P.DriveError.SEQUENCE, detail=seq)
            return
        if self.queue_level >= self.s.queue_capacity:
            self._trip(P.DriveError.OVERFLOW, detail=seq)
            return
        if not all(lo <= c * P.ANGLE_LSB <= hi for c, lo, hi in zip(counts, *self._limits)):
            self._trip(P.DriveError.LIMIT, detail=seq)
            return
        self.queue.append(counts)
        self.next_seq = (seq + 1) & 0xFFFF

    def _command(self, command: P.Command, arg: int) -> None:
        if command == P.Command.RESET:
            self._reset(arg)
            self._send_status()
            self._send_feedback()
        elif command == P.Command.START:
            if self.state == P.DriveState.IDLE:
                self.state = P.DriveState.PLAYING
                self._send_status()
        elif command == P.Command.END:
            self.end_seq = arg & 0xFFFF
        elif command == P.Command.STATUS_REQUEST:
            self._send_status()

    # ---- clock -------------------------------------------------------------------------
    @property
    def waiting(self) -> bool:
        """Playing, too little queued and no end of stream yet: the host owes us set-points."""
        return self.state == P.DriveState.PLAYING and self._ready() == 0 and not self._at_end()

    def _ready(self) -> int:
        """Set-points the drive may play now without running ahead of the host (``paced_lead``)."""
        level = self.queue_level
        if not self.s.paced_lead or self.end_seq is not None:
            return level
        block = self.s.feedback_divisor - self.tick % self.s.feedback_divisor
        return level if level >= block + self.s.paced_lead - self.s.feedback_divisor else 0

    def _at_end(self) -> bool:
        return self.end_seq is not None and self.played_seq == self.end_seq

    def play(self, max_ticks: int, hold_when_empty: bool = False) -> int:
        """Advance up to ``max_ticks`` cycles (stopping at the next feedback boundary); returns ticks run."""
        if self.silent or self.state != P.DriveState.PLAYING:
            return 0
        if self._at_end():
            self.state = P.DriveState.DONE
            self._send_status()
            self._send_feedback()
            return 0
        to_boundary = self.s.feedback_divisor - self.tick % self.s.feedback_divisor
        available = self.queue_level if hold_when_empty else self._ready()
        n = min(max_ticks, to_boundary, available) if available else (min(max_ticks, to_boundary) if hold_when_empty else 0)
        if n == 0:
            return 0
        if available:
            rows = np.array(self.queue[self.head : self.head + n], dtype=float) * P.ANGLE_LSB
            self.head += n
            self.played_seq = (self.played_seq + n) & 0xFFFF
            self.target = rows[-1]
            if self.head > 4 * self.s.queue_capacity:
                self.queue, self.head = self.queue[self.head :], 0
        else:
            rows = np.repeat(self.target[None, :], n, axis=0)
            self.underruns += n
        self._advance(rows)
        if not available and self.tick - self.last_host_tick > self.s.watchdog_ticks:
            self._trip(P.DriveError.HOST_SILENT)
        return n

    def _advance(self, targets: np.ndarray) -> None:
        start = self.tick
        self.dynamics.step(targets)
        self.tick += len(targets)
        if self.fault.kind == "stuck-joint" and self.tick >= self.fault.at_tick:
            self._hold_stuck_joint(start)
        if self.tick % self.s.feedback_divisor == 0:
            self._send_feedback()
        if self.tick // self.s.status_divisor != start // self.s.status_divisor:
            self._send_status()

    def _hold_stuck_joint(self, start: int) -> None:
        j = self.fault.joint
        positions = self.dynamics.positions
        if self.stuck_at is None:
            self.stuck_at = float(positions[j])
        positions[j] = self.stuck_at
        self.dynamics.reset(positions)


STATUS_PERIOD_S = 0.01  # wall-clock status while the simulated clock is not running


def serve(peer: DrivePeer, bus: can.BusABC, stop: threading.Event, batch: int = 240) -> None:
    """Run ``peer`` on ``bus`` until ``stop`` is set (thread body)."""
    starved_since: float | None = None
    last_status = 0.0
    while not stop.is_set():
        now = time.monotonic()
        if now - last_status >= STATUS_PERIOD_S:
            last_status = now
            peer.heartbeat()
        msg = bus.recv(timeout=0.0)
        while msg is not None:
            peer.receive(msg.arbitration_id, bytes(msg.data))
            msg = bus.recv(timeout=0.0)
        _flush(peer, bus)
        if peer.waiting:
            now = time.monotonic()
            starved_since = starved_since or now
            if now - starved_since < peer.s.host_stall_grace_s:
                msg = bus.recv(timeout=0.002)
                if msg is not None:
                    peer.receive(msg.arbitration_id, bytes(msg.data))
                continue
            peer.play(batch, hold_when_empty=True)
        else:
            starved_since = None
            if peer.play(batch) == 0:
                msg = bus.recv(timeout=0.005)
                if msg is not None:
                    peer.receive(msg.arbitration_id, bytes(msg.data))
        _flush(peer, bus)


def _flush(peer: DrivePeer, bus: can.BusABC) -> None:
    for arbitration_id, data in peer.outbox:
        try:
            bus.send(can.Message(arbitration_id=arbitration_id, data=data, is_extended_id=False, is_fd=True,
                                 bitrate_switch=True))
        except can.CanError:
            pass  # a drive whose transmitter fails keeps running its watchdog
    peer.outbox.clear()
