"""The one driver interface the executor streams through, modelled on python-can's ``Bus``.

A driver is a context manager (open/close), accepts joint set-points by sample index
(sample k is due at device time k / rate), reports feedback, tells the executor how many
more samples the device can take (flow control) and how the link is doing (health).
Device faults and a lost link surface as ``ExecutionFault`` from ``receive``/``send``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


@dataclass(frozen=True)
class DeviceFeedback:
    index: int  # sample index of the last target the device played (-1: none yet)
    positions: np.ndarray  # (J,) measured joint positions after it
    queue_level: int  # samples queued on the device


@dataclass(frozen=True)
class Health:
    state: str  # "idle", "playing", "done", "fault"
    played: int  # last played sample index
    underruns: int  # control cycles the device had no target for (deadline misses)
    link_errors: int  # frames the device rejected (CRC, length, sequence)
    feedback_age_s: float  # wall time since the last feedback
    frames_sent: int  # every frame or packet the host put on the wire


class Driver(Protocol):
    rate_hz: float

    def __enter__(self) -> "Driver": ...

    def __exit__(self, *exc) -> None: ...

    def reset(self, timeout_s: float) -> np.ndarray:
        """Clear the device's queue, counters and faults; return its measured joint positions."""
        ...

    def credits(self) -> int:
        """How many more samples may be sent now without overrunning the device queue."""
        ...

    def send(self, first_index: int, positions: np.ndarray) -> None:
        """Queue samples ``first_index`` .. ``first_index + len(positions) - 1`` (n, J)."""
        ...

    def start(self) -> None:
        """Start the device clock (after a prefill)."""
        ...

    def finish(self, last_index: int) -> None:
        """Mark ``last_index`` as the end of the stream: the device holds it when played."""
        ...

    def receive(self, timeout_s: float) -> list[DeviceFeedback]:
        """Feedback that arrived (waiting up to ``timeout_s`` for the first); keeps heartbeats going."""
        ...

    def health(self) -> Health: ...

    def mute(self) -> None:
        """Fault drill (simulation): stop transmitting anything, as a hung host would; keep listening."""
        ...

    def unmute(self) -> None:
        """End the drill: transmit again."""
        ...

    def brake(self) -> None:
        """Best effort: tell the device to stop now and hold its measured position."""
        ...
