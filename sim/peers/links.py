"""Simulated links between the host drivers and the peers, with the link-level fault drills."""

from __future__ import annotations

import copy
import os
import queue
import time
import tty

import can
from can.interfaces.virtual import VirtualBus

from hidex.hardware import protocol_can as P


class InProcessBus(VirtualBus):
    """python-can's virtual bus without its deep copy of every message for every receiver.

    At 12 kHz that copy was a quarter of the host's time in a simulated run (the host and the
    drive peer share one interpreter, so it slowed the physics as much). The last receiver on
    the channel gets the sent message itself, the others copies, as before: our drivers and
    peers build a fresh ``can.Message`` per frame and never touch it after sending. Same
    channels as ``interface="virtual"``, so either kind of bus can talk to the other.
    """

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        self._check_if_open()
        timestamp = msg.timestamp if self.preserve_timestamps else time.time()
        receivers = [q for q in self.channel if q is not self.queue or self.receive_own_messages]
        all_sent = True
        for i, receiver in enumerate(receivers):
            out = msg if i == len(receivers) - 1 else copy.deepcopy(msg)
            out.timestamp, out.channel, out.is_rx = timestamp, self.channel_id, receiver is not self.queue
            try:
                receiver.put(out, block=True, timeout=timeout)
            except queue.Full:
                all_sent = False
        if not all_sent:
            raise can.CanOperationError("Could not send message to one or more recipients")


class BusOffAfter:
    """Wraps the host's bus; after ``at_tick`` set-points it goes bus-off: sends raise, nothing arrives.

    A drive that drops off the bus leaves the host's frames unacknowledged, so a real CAN
    controller counts errors up to bus-off; this is that, seen from the host.
    """

    def __init__(self, bus: can.BusABC, at_tick: int, node: int = 0):
        self._bus = bus
        self._left = at_tick
        self._setpoint_id = P.FrameId.SETPOINT + node
        self.off = False

    @property
    def state(self) -> can.BusState:
        return can.BusState.ERROR if self.off else can.BusState.ACTIVE

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        if self.off:
            raise can.CanOperationError("bus-off (simulated)")
        if msg.arbitration_id == self._setpoint_id:
            if self._left <= 0:
                self.off = True
                raise can.CanOperationError("bus-off (simulated)")
            self._left -= 1
        self._bus.send(msg, timeout)

    def recv(self, timeout: float | None = None) -> can.Message | None:
        if self.off:
            return None
        return self._bus.recv(timeout)

    def shutdown(self) -> None:
        self._bus.shutdown()


def open_pty_pair() -> tuple[int, int, str]:
    """A raw pseudo-terminal pair: (device-side master fd, slave fd, slave path for the host's pyserial).

    Keep the slave fd open while the pair is in use: with no slave open, reads on the master fail (EIO).
    """
    master, slave = os.openpty()
    tty.setraw(master)
    tty.setraw(slave)
    return master, slave, os.ttyname(slave)
