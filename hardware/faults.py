"""Fault kinds: what can be injected in simulation, and what a run reports when it stops.

An *injected* fault is a drill (``--inject-fault KIND[@SECONDS]``, seconds of plan time);
the *detected* fault is what the safety layer saw and acted on, e.g. an injected
``stuck-joint`` is detected as ``tracking-error``. Both are reported.
"""

from __future__ import annotations

from dataclasses import dataclass

from hidex.errors import HidexError

INJECTABLE = ("host-silent", "device-silent", "bus-off", "corrupt-frame", "drop-bytes", "stuck-joint", "sigint")

# Detected kinds (the report's ``fault``).
HOST_SILENT = "host-silent"  # the device's watchdog: the host stopped sending
DEVICE_SILENT = "device-silent"  # the host's watchdog: feedback stopped
BUS_OFF = "bus-off"  # the link is down (CAN bus-off, serial port gone)
LINK_ERROR = "link-error"  # a frame failed its CRC / length / sequence check
TRACKING_ERROR = "tracking-error"  # measured joints too far from the targets
DEVICE_FAULT = "device-fault"  # any other fault the device reported
INTERRUPTED = "interrupted"  # SIGINT / SIGTERM: controlled stop
PREFLIGHT = "preflight"  # a check that needs the device (its start position) refused the run


@dataclass(frozen=True)
class Injection:
    kind: str
    at_s: float | None  # plan time; None = halfway through the trajectory

    def tick(self, rate_hz: float, duration_s: float) -> int:
        at = 0.5 * duration_s if self.at_s is None else self.at_s
        return max(0, int(round(at * rate_hz)))


def parse_injection(text: str) -> Injection:
    kind, _, at = text.partition("@")
    if kind not in INJECTABLE:
        raise HidexError(f"--inject-fault: unknown kind '{kind}' (choose one of {', '.join(INJECTABLE)})")
    if not at:
        return Injection(kind, None)
    try:
        seconds = float(at)
    except ValueError:
        raise HidexError(f"--inject-fault: '{at}' is not a number of seconds") from None
    if not seconds >= 0:
        raise HidexError(f"--inject-fault: time must be ≥ 0 s, got {at}")
    return Injection(kind, seconds)


class ExecutionFault(Exception):
    """A fault that stopped a run; ``kind`` is one of the detected kinds above."""

    def __init__(self, kind: str, message: str):
        super().__init__(message)
        self.kind = kind
        self.message = message
