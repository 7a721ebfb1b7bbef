"""The one driver interface the executor streams through, modelled on python-can's ``Bus``, and its registry.

A driver is a context manager (open/close), accepts joint set-points by sample index
(sample k is due at device time k / rate), reports feedback, tells the executor how many
more samples the device can take (flow control) and how the link is doing (health).
Device faults and a lost link surface as ``ExecutionFault`` from ``receive``/``send``.

Drivers are found by robot kind as python-can finds interfaces by name: each driver module
registers a ``DriverKind`` (``register_driver``), and ``open_driver(config, joints)`` builds
the one for ``config.kind`` — the real link, or a simulated peer's (``link=``, ``**options``).
``probe`` and ``link_load`` go through the same registry. Nothing else chooses a driver.
"""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from typing import Any, Protocol

import numpy as np

from hidex.errors import HidexError


@dataclass(frozen=True)
class DeviceFeedback:
    index: int  # sample index of the last target the device played (-1: none yet)
    positions: np.ndarray  # (J,) measured joint positions after it
    queue_level: int  # samples queued on the device


class DeviceState(StrEnum):
    """Where the device is in a stream (``Health.state``)."""

    IDLE = "idle"  # reset, waiting for START
    PLAYING = "playing"  # its clock runs through the queue
    DONE = "done"  # played the last sample, holding it
    FAULT = "fault"  # braked


@dataclass(frozen=True)
class Health:
    state: DeviceState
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


# ---- the registry: one driver kind per robot kind, like python-can's interfaces ----------------


@dataclass(frozen=True)
class DriverKind:
    """How to talk to one kind of robot: registered by its driver module (``register_driver``).

    ``factory(config, joints, **options)`` builds the driver (opened later by ``with``);
    ``probe(link)`` raises ``ExecutionFault`` (bus-off) when the link cannot be reached, without
    moving anything; ``link_load(config, joints)`` checks the stream fits the link's budget.
    """

    name: str  # RobotConfig.kind
    factory: Callable[..., Driver]
    probe: Callable[[Any], None]
    link_load: Callable[[Any, int], Any]  # (RobotConfig, joints) -> busload.LinkLoad
    joints: int | None = None  # a robot of fixed joint count (the DDHand's 4); None: from the plan


_REGISTRY: dict[str, DriverKind] = {}
# The drivers that ship, imported when first asked for (python-can's BACKENDS): importing
# registers them, and a command that never drives a robot never imports python-can or pyserial.
_BUILTIN = {"ddhand": "hidex.hardware.can_driver", "delta_array": "hidex.hardware.serial_driver"}


def register_driver(kind: DriverKind) -> DriverKind:
    """Make ``kind`` the driver of robots of ``kind.name`` (a later registration replaces it)."""
    _REGISTRY[kind.name] = kind
    return kind


def driver_kinds() -> tuple[str, ...]:
    """The robot kinds a driver is known for."""
    return tuple(sorted({*_REGISTRY, *_BUILTIN}))


def driver_kind(name: str) -> DriverKind:
    if name not in _REGISTRY and name in _BUILTIN:
        importlib.import_module(_BUILTIN[name])
    try:
        return _REGISTRY[name]
    except KeyError:
        raise HidexError(f"robot: '{name}' has no driver (choose one of {', '.join(driver_kinds())})") from None


def open_driver(config, joints: int | None = None, *, link=None, **options) -> Driver:
    """The driver for ``config.kind`` over ``config.link`` (or ``link``: a simulated peer's), not yet open.

    ``joints``: how many joints the stream has (the delta array's depend on the plan);
    ``options`` go to the driver unchanged (e.g. ``bus_factory`` for an in-process CAN bus),
    as ``can.Bus(interface=..., **kwargs)`` passes its own to the interface.
    """
    kind = driver_kind(config.kind)
    if link is not None:
        config = dataclasses.replace(config, link=link)
    count = joints if joints is not None else kind.joints
    if count is None:
        raise HidexError(f"a {config.kind} driver needs the number of joints it streams")
    return kind.factory(config, count, **options)


def probe(config) -> None:
    """Reach ``config.link`` without moving anything: a missing adapter raises ``ExecutionFault`` (bus-off)."""
    driver_kind(config.kind).probe(config.link)


def link_load(config, joints: int):
    """The stream's worst-case load on ``config.link`` (``busload.LinkLoad``), refused over the budget."""
    return driver_kind(config.kind).link_load(config, joints)
