"""Mock delta-array modules: the device side of the serial protocol (hidex.hardware.protocol_serial).

A ``ModulePeer`` is one module's firmware logic — chunk queue with continuity and
duplicate checks, linear interpolation of waypoints at the module's 500 Hz clock,
limit check, watchdog, replies — with no I/O. ``ModuleBank`` holds the modules sharing one
line (each ignores packets for other ids, as the lab firmware does) and ``serve`` runs the
bank behind the master side of a pty. As for the DDHand peer, the clock is simulated and
waits while starved, up to ``host_stall_grace_s`` of wall time, before ticking on in hold.

So that physics and the host's tracking checks are a function of the frames alone (not of
thread scheduling), the simulated bank keeps one clock for all its modules (they advance in
lockstep, so a reply's tick and the shared physics agree) and stops at every chunk boundary
(``sync_ticks``) until each playing module has answered a host request there: the host then
samples every boundary, and a brake it sends after a bad reply lands at a boundary too. A
host silent for longer than the grace lets the bank run free, as a real module would.
"""

from __future__ import annotations

import os
import select
import threading
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from hidex.hardware import protocol_serial as P
from hidex.hardware.config import ChunkStream
from hidex.hardware.serial_layout import module_layout
from hidex.sim.peers.dynamics import FirstOrderDynamics, JointDynamics
from hidex.sim.peers.faults import PeerFault, corrupt, drop


@dataclass(frozen=True)
class ModuleSettings:
    rate_hz: float = 500.0
    chunk_capacity: int = 8
    watchdog_ticks: int = 50  # 100 ms of host silence while starved -> fault, brake
    time_constant_s: float = 0.02
    host_stall_grace_s: float = 0.5
    sync_ticks: int = 0  # simulation: stop every this many ticks until each module was asked (0: never)


class ModulePeer:
    def __init__(self, module_id: int, settings: ModuleSettings, lower: np.ndarray, upper: np.ndarray,
                 home: np.ndarray, dynamics: JointDynamics | None = None):
        self.id = module_id
        self.s = settings
        self.lower, self.upper = lower, upper  # (12,), NaN for unused actuators
        self.dynamics = dynamics or FirstOrderDynamics(P.ACTUATORS, 1.0 / settings.rate_hz, settings.time_constant_s)
        self.dynamics.reset(home)
        self.stuck: tuple[int, float] | None = None
        self._reset()

    def _reset(self) -> None:
        self.state = P.ModuleState.IDLE
        self.error = P.ModuleError.NONE
        self.tick = 0  # ticks played
        self.wp_ticks = np.zeros(0, dtype=np.int64)
        self.wp_pos = np.zeros((0, P.ACTUATORS))
        self.chunk_ends: list[int] = []  # last waypoint tick of every queued chunk
        self.next_start = 0
        self.last_chunk_seq: int | None = None
        self.end_tick: int | None = None
        self.underruns = 0
        self.last_host_tick = 0
        self.asked_tick = -1  # module tick of the last request answered (the host's last sample)
        self.fault_tick = self.fault_host_tick = -1  # module tick, and its last host packet, when it faulted
        self.hold = self.dynamics.positions

    # ---- packets ---------------------------------------------------------------------------
    def handle(self, p: P.Packet, crc_errors: int) -> bytes | None:
        """Act on a packet for this module (or a broadcast); return the reply, None for broadcasts."""
        self.last_host_tick = self.tick
        result = P.ModuleError.NONE
        try:
            if p.type == P.PacketType.CHUNK:
                result = self._chunk(p.seq, P.parse_chunk(p.payload))
            elif p.type == P.PacketType.START:
                if self.state == P.ModuleState.IDLE:
                    self.state = P.ModuleState.PLAYING
            elif p.type == P.PacketType.END:
                self.end_tick = P.parse_arg(p.payload)
            elif p.type == P.PacketType.BRAKE:
                self._trip(P.ModuleError.BRAKE_COMMANDED)
            elif p.type == P.PacketType.RESET:
                self._reset()
            elif p.type != P.PacketType.POLL:
                result = P.ModuleError.BAD_PACKET
        except P.ProtocolError:
            result = P.ModuleError.BAD_PACKET
        if p.module == P.BROADCAST:
            return None
        self.asked_tick = self.tick
        return self.reply(p.seq, result, crc_errors)

    def _chunk(self, seq: int, chunk: P.Chunk) -> P.ModuleError:
        if self.state == P.ModuleState.FAULT:
            return self.error
        if seq == self.last_chunk_seq:
            return P.ModuleError.NONE  # a retransmission after a lost reply: already queued
        if chunk.start_tick != self.next_start:
            self._trip(P.ModuleError.SEQUENCE)
            return P.ModuleError.SEQUENCE
        if len(self.chunk_ends) >= self.s.chunk_capacity:
            return P.ModuleError.OVERFLOW
        counts = chunk.positions.astype(float)
        used = chunk.positions != P.HOLD
        metres = np.where(used, counts * P.POSITION_LSB, np.nan)
        if np.any(used & ((metres < self.lower - 1e-9) | (metres > self.upper + 1e-9))):
            self._trip(P.ModuleError.LIMIT)
            return P.ModuleError.LIMIT
        ticks = chunk.start_tick + chunk.interval * np.arange(len(counts))
        self.wp_ticks = np.concatenate((self.wp_ticks, ticks))
        self.wp_pos = np.vstack((self.wp_pos, np.where(used, metres, np.nan)))
        self.chunk_ends.append(int(ticks[-1]))
        self.next_start = int(ticks[-1] + chunk.interval)
        self.last_chunk_seq = seq
        return P.ModuleError.NONE

    def reply(self, seq: int, result: P.ModuleError, crc_errors: int) -> bytes:
        positions = np.clip(np.nan_to_num(self.dynamics.positions), 0, (P.HOLD - 1) * P.POSITION_LSB)
        r = P.Reply(seq, result, self.state, self.error, self.tick, self.s.chunk_capacity - len(self.chunk_ends),
                    self.underruns, crc_errors, P.metres_to_counts(positions))
        return P.encode_packet(P.Packet(P.PacketType.REPLY, self.id, seq, P.reply_payload(r)))

    def _trip(self, error: P.ModuleError) -> None:
        if self.state == P.ModuleState.FAULT:
            return
        self.state, self.error = P.ModuleState.FAULT, error
        self.fault_tick, self.fault_host_tick = self.tick, self.last_host_tick
        self.hold = self.dynamics.positions
        self.chunk_ends.clear()

    # ---- clock -----------------------------------------------------------------------------
    @property
    def playable(self) -> int:
        """Ticks that can be played with the waypoints at hand."""
        if self.state != P.ModuleState.PLAYING or len(self.wp_ticks) == 0:
            return 0
        return max(0, int(self.wp_ticks[-1]) + 1 - self.tick)

    @property
    def waiting(self) -> bool:
        return self.state == P.ModuleState.PLAYING and self.playable == 0 and not self.at_end()

    def at_end(self) -> bool:
        return self.end_tick is not None and self.tick > self.end_tick

    def play(self, max_ticks: int, hold_when_empty: bool = False) -> int:
        if self.state != P.ModuleState.PLAYING:
            return 0
        if self.at_end():
            self.state = P.ModuleState.DONE
            return 0
        n = min(max_ticks, self.playable)
        if n > 0:
            k = self.tick + np.arange(n)
            targets = np.column_stack([np.interp(k, self.wp_ticks, self.wp_pos[:, a]) for a in range(P.ACTUATORS)])
            targets = np.where(np.isnan(targets), self.hold, targets)
            self.hold = targets[-1]
            while self.chunk_ends and self.chunk_ends[0] < self.tick + n:
                self.chunk_ends.pop(0)
        elif hold_when_empty:
            n = min(max_ticks, 10)
            targets = np.repeat(self.hold[None, :], n, axis=0)
            self.underruns += n
        else:
            return 0
        self.dynamics.step(targets)
        self.tick += n
        if self.stuck is not None:
            positions = self.dynamics.positions
            positions[self.stuck[0]] = self.stuck[1]
            self.dynamics.reset(positions)
        if hold_when_empty and n and self.tick - self.last_host_tick > self.s.watchdog_ticks:
            self._trip(P.ModuleError.HOST_SILENT)
        return n


class ModuleBank:
    """The modules on one serial line, plus the line-level fault drills."""

    def __init__(self, modules: list[ModulePeer], fault: PeerFault = PeerFault()):
        self.modules = {m.id: m for m in modules}
        self.fault = fault
        self.reader = P.PacketReader()
        self._reads = 0

    @staticmethod
    def for_joints(settings: ModuleSettings, stream: ChunkStream, lower: np.ndarray, upper: np.ndarray,
                   home: np.ndarray, fault: PeerFault = PeerFault(),
                   dynamics: Callable[[int], JointDynamics] | None = None) -> "ModuleBank":
        """Modules for a plan's joints (3 per robot), laid out as the host driver lays them out."""
        modules = []
        for index, (module_id, joints) in enumerate(module_layout(len(lower), stream)):
            lo, hi, h = (np.full(P.ACTUATORS, np.nan) for _ in range(3))
            h[:] = 0.0
            lo[: len(joints)], hi[: len(joints)], h[: len(joints)] = lower[joints], upper[joints], home[joints]
            modules.append(ModulePeer(module_id, settings, lo, hi, h, dynamics(index) if dynamics else None))
        return ModuleBank(modules, fault)

    @property
    def tick(self) -> int:
        return min(m.tick for m in self.modules.values())

    def silent(self) -> bool:
        return self.fault.due("device-silent", self.tick)

    def feed(self, data: bytes) -> list[bytes]:
        """Bytes from the line in, replies out. Line faults hit every other read (an intermittent cable)."""
        self._reads += 1
        if self._reads % 2:
            if self.fault.due("corrupt-frame", self.tick):
                data = corrupt(data)
            if self.fault.due("drop-bytes", self.tick):
                data = drop(data)
        replies = []
        for p in self.reader.feed(data):
            targets = self.modules.values() if p.module == P.BROADCAST else [self.modules.get(p.module)]
            for m in targets:
                if m is not None:
                    r = m.handle(p, self.reader.errors)
                    if r is not None:
                        replies.append(r)
        return replies

    def _running(self) -> list[ModulePeer]:
        return [m for m in self.modules.values() if m.state == P.ModuleState.PLAYING and not m.at_end()]

    def _lockstep_ticks(self, max_ticks: int) -> int:
        """Ticks every running module can play together, up to the next sync boundary (0: wait)."""
        running = self._running()
        if not running:
            return max_ticks  # lets finished modules report DONE
        tick = running[0].tick
        sync = running[0].s.sync_ticks
        if sync and tick % sync == 0 and any(m.asked_tick != tick for m in running):
            return 0  # the host has not sampled this boundary on every module yet
        to_boundary = sync - tick % sync if sync else max_ticks
        if self.fault.kind is not None and tick < self.fault.at_tick:
            to_boundary = min(to_boundary, self.fault.at_tick - tick)  # a drill starts on its tick
        ready = min(m.playable for m in running)
        if sync and ready < to_boundary and any(m.end_tick is None for m in running):
            return 0  # start a stretch only when it can be finished: the host then never samples mid-way
        return min(max_ticks, to_boundary, ready)

    def _module_of(self, joint: int) -> tuple["ModulePeer", int]:
        """The module driving the plan's ``joint``, and its actuator (modules in layout order)."""
        for module in self.modules.values():
            used = int(np.count_nonzero(~np.isnan(module.lower)))  # its actuators in use, the first ones
            if joint < used:
                return module, joint
            joint -= used
        raise ValueError(f"no module drives joint {joint}")

    def play(self, max_ticks: int, hold_when_empty: bool) -> int:
        """Advance the modules: in lockstep, or each on its own once the host stalled (``hold_when_empty``)."""
        if self.fault.kind == "stuck-joint" and self.tick >= self.fault.at_tick:
            module, actuator = self._module_of(self.fault.joint)
            if module.stuck is None:
                module.stuck = (actuator, float(module.dynamics.positions[actuator]))
        if hold_when_empty:
            return sum(m.play(max_ticks, m.waiting) for m in self.modules.values())
        n = self._lockstep_ticks(max_ticks)
        return sum(m.play(n) for m in self.modules.values()) if n else 0

    @property
    def waiting(self) -> bool:
        """Some module is starved, or the bank waits at a sync boundary for the host."""
        return any(m.waiting for m in self.modules.values()) or self._lockstep_ticks(1) == 0


def serve(bank: ModuleBank, fd: int, stop: threading.Event, batch: int = 50) -> None:
    """Run ``bank`` behind the pty master ``fd`` until ``stop`` is set (thread body).

    With sync boundaries a batch runs from one boundary to the next, so the line is read (and
    the host sampled) only at boundaries.
    """
    batch = max(batch, max(m.s.sync_ticks for m in bank.modules.values()))
    starved_since: float | None = None
    line_up = True
    while not stop.is_set():
        if line_up and bank.fault.due("bus-off", bank.tick):
            os.close(fd)  # the line is gone: the host's port reports an I/O error; the modules run on
            line_up = False
        if not line_up:
            ready = []
            time.sleep(0.0005)
        else:
            ready, _, _ = select.select([fd], [], [], 0.0 if not bank.waiting else 0.002)
        if ready:
            try:
                data = os.read(fd, 4096)
            except OSError:
                data = b""
            if bank.silent():
                continue
            for reply in bank.feed(data):
                os.write(fd, reply)
            continue
        if bank.silent():
            time.sleep(0.002)
            continue
        if bank.waiting:
            now = time.monotonic()
            starved_since = starved_since or now
            hold = now - starved_since >= max(m.s.host_stall_grace_s for m in bank.modules.values())
            if bank.play(batch, hold_when_empty=hold) == 0 and not hold:
                continue
        else:
            starved_since = None
            if bank.play(batch, hold_when_empty=False) == 0 and line_up:
                select.select([fd], [], [], 0.005)
