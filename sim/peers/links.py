"""Simulated links between the host drivers and the peers, with the link-level fault drills."""

from __future__ import annotations

import os
import tty

import can

from hidex.hardware import protocol_can as P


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
