"""Fault kinds: what can be injected in simulation, and what a run reports when it stops.

An *injected* fault is a drill (``--inject-fault KIND[@SECONDS]``, seconds of plan time):
a ``Drill``; the *detected* fault is what the safety layer saw and acted on: a
``FaultKind``, e.g. an injected ``stuck-joint`` is detected as ``tracking-error``. Both are
reported. Both are ``StrEnum``s: a member is its string (``FaultKind.BUS_OFF == "bus-off"``),
so reports, logs and JSON carry the same text as ever.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from enum import StrEnum

import numpy as np

from hidex.errors import HidexError


class Drill(StrEnum):
    """A fault injected on purpose (simulation only)."""

    HOST_SILENT = "host-silent"  # the host stops sending (the device's watchdog must brake)
    DEVICE_SILENT = "device-silent"  # the device stops answering
    BUS_OFF = "bus-off"  # the link goes down
    CORRUPT_FRAME = "corrupt-frame"  # one bit flipped in a frame
    DROP_BYTES = "drop-bytes"  # bytes lost on the line
    STUCK_JOINT = "stuck-joint"  # a joint stops following its targets
    SIGINT = "sigint"  # the operator's Ctrl-C


INJECTABLE = tuple(Drill)


class FaultKind(StrEnum):
    """What stopped a run (the report's ``fault``)."""

    HOST_SILENT = "host-silent"  # the device's watchdog: the host stopped sending
    DEVICE_SILENT = "device-silent"  # the host's watchdog: feedback stopped
    BUS_OFF = "bus-off"  # the link is down (CAN bus-off, serial port gone)
    LINK_ERROR = "link-error"  # a frame failed its CRC / length / sequence check
    TRACKING_ERROR = "tracking-error"  # measured joints too far from the targets
    DEVICE_FAULT = "device-fault"  # any other fault the device reported
    INTERRUPTED = "interrupted"  # SIGINT / SIGTERM: controlled stop
    PREFLIGHT = "preflight"  # a check that needs the device (its start position) refused the run


# The detected kinds by their old names (``faults.BUS_OFF`` ...).
HOST_SILENT = FaultKind.HOST_SILENT
DEVICE_SILENT = FaultKind.DEVICE_SILENT
BUS_OFF = FaultKind.BUS_OFF
LINK_ERROR = FaultKind.LINK_ERROR
TRACKING_ERROR = FaultKind.TRACKING_ERROR
DEVICE_FAULT = FaultKind.DEVICE_FAULT
INTERRUPTED = FaultKind.INTERRUPTED
PREFLIGHT = FaultKind.PREFLIGHT


@dataclass(frozen=True)
class Injection:
    kind: Drill
    at_s: float | None  # plan time; None = halfway through the trajectory
    joint: int = 0  # the joint a stuck-joint drill holds (``aimed`` picks it)

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", Drill(self.kind))  # "bus-off" is accepted for Drill.BUS_OFF

    def tick(self, rate_hz: float, duration_s: float) -> int:
        at = 0.5 * duration_s if self.at_s is None else self.at_s
        return max(0, int(round(at * rate_hz)))

    def aimed(self, positions: np.ndarray, rate_hz: float) -> "Injection":
        """A stuck-joint drill on the joint that travels furthest after it starts (``positions``: the
        trajectory's samples at ``rate_hz``): a joint the plan keeps still would never show it."""
        if self.kind != Drill.STUCK_JOINT or len(positions) < 2:
            return self
        start = min(self.tick(rate_hz, (len(positions) - 1) / rate_hz), len(positions) - 2)
        travel = np.abs(np.diff(positions[start:], axis=0)).sum(axis=0)
        return replace(self, joint=int(np.argmax(travel)))


def parse_injection(text: str) -> Injection:
    kind, _, at = text.partition("@")
    if kind not in INJECTABLE:
        raise HidexError(f"--inject-fault: unknown kind '{kind}' (choose one of {', '.join(INJECTABLE)})")
    if not at:
        return Injection(Drill(kind), None)
    try:
        seconds = float(at)
    except ValueError:
        raise HidexError(f"--inject-fault: '{at}' is not a number of seconds") from None
    if not seconds >= 0:
        raise HidexError(f"--inject-fault: time must be ≥ 0 s, got {at}")
    return Injection(Drill(kind), seconds)


class ExecutionFault(HidexError):
    """A fault that stopped a run (or a device that cannot be reached); ``kind`` is a ``FaultKind``.

    A user error like every ``HidexError``, with the exit code of a run that stopped on a fault: 1.
    """

    exit_code = 1

    def __init__(self, kind: FaultKind | str, message: str):
        super().__init__(message)
        self.kind = FaultKind(kind)
        self.message = message

    def __reduce__(self):
        """Rebuilt from its parts, so it crosses process boundaries (worker pools) intact."""
        return type(self), (self.kind, self.message)
