"""Start a peer on the other end of a simulated wire, for ``hidex-run --sim`` and the tests.

DDHand: a python-can virtual bus channel of its own, the drive peer in a thread. Delta
array: a pty pair, the module peers in a thread behind the master side; the host opens
the slave path with pyserial exactly as it opens a USB-serial adapter.

Every simulated device yields the ``link`` the host's driver opens and the ``driver_options``
it needs for it, so the host side is the real one: ``open_driver(config, joints,
link=peer.link, **peer.driver_options)``. ``simulated_device`` starts the peer of
``config.kind`` (the simulation's counterpart of the driver registry).
"""

from __future__ import annotations

import os
import threading
import time
import uuid
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Callable, Iterator

import can
import numpy as np

from hidex.errors import HidexError
from hidex.hardware.config import CanLink, CanStream, ChunkStream, RobotConfig, SerialLink
from hidex.hardware.faults import Drill, Injection
from hidex.hardware.protocol_can import DriveState
from hidex.hardware.protocol_serial import ACTUATORS, ModuleState
from hidex.hardware.serial_layout import module_layout
from hidex.sim.peers.ddhand_drive import DrivePeer, DriveSettings, serve as serve_drive
from hidex.sim.peers.delta_module import ModuleBank, ModuleSettings, serve as serve_modules
from hidex.sim.peers.dynamics import JointDynamics
from hidex.sim.peers.faults import PEER_KINDS, PeerFault
from hidex.sim.peers.links import BusOffAfter, InProcessBus, open_pty_pair


@dataclass
class SimulatedDDHand:
    bus_factory: Callable[[], can.BusABC]
    peer: DrivePeer
    link: CanLink

    @property
    def driver_options(self) -> dict:
        """What ``open_driver`` passes the host's CAN driver: the in-process bus."""
        return {"bus_factory": self.bus_factory}

    def settle(self, timeout_s: float) -> bool:
        """Wait until the drive is done or braked (it keeps running after the host leaves)."""
        return _wait(lambda: self.peer.state in (DriveState.DONE, DriveState.FAULT), timeout_s)


@dataclass
class SimulatedDelta:
    port: str
    bank: ModuleBank
    link: SerialLink

    @property
    def driver_options(self) -> dict:
        """Nothing: the host opens the pty's path like any serial port."""
        return {}

    def settle(self, timeout_s: float) -> bool:
        """Wait until every module is done or braked."""
        return _wait(lambda: all(m.state in (ModuleState.DONE, ModuleState.FAULT)
                                 for m in self.bank.modules.values()), timeout_s)


def _wait(condition: Callable[[], bool], timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.005)
    return True


def _peer_fault(injection: Injection | None, rate_hz: float, duration_s: float, link_kind: str) -> PeerFault:
    if injection is None or injection.kind not in PEER_KINDS or injection.kind == link_kind:
        return PeerFault()
    return PeerFault(injection.kind, injection.tick(rate_hz, duration_s), injection.joint)


@contextmanager
def simulated_ddhand(
    config: RobotConfig,
    lower: np.ndarray,
    upper: np.ndarray,
    home: np.ndarray,
    injection: Injection | None = None,
    duration_s: float = 0.0,
    host_stall_grace_s: float = 0.5,
    dynamics: JointDynamics | None = None,
) -> Iterator[SimulatedDDHand]:
    """A mock DDHand drive on a fresh virtual CAN FD bus; yields the host's bus factory and the peer.

    ``dynamics`` replaces the drive's first-order joints (e.g. a pybullet hand).
    """
    stream = config.stream
    assert isinstance(stream, CanStream)
    link = CanLink(interface="virtual", channel=f"hidex-sim-{uuid.uuid4().hex[:8]}")
    settings = DriveSettings(
        node=link.node_id, rate_hz=config.control_rate_hz, queue_capacity=stream.queue_capacity,
        feedback_divisor=stream.feedback_divisor, status_divisor=stream.status_divisor,
        watchdog_ticks=int(round(config.safety.device_watchdog_s * config.control_rate_hz)),
        lower=np.asarray(lower, float), upper=np.asarray(upper, float), home=np.asarray(home, float),
        host_stall_grace_s=host_stall_grace_s,
        paced_lead=min(stream.stream_lead, stream.queue_capacity),
    )
    peer = DrivePeer(settings, dynamics, _peer_fault(injection, config.control_rate_hz, duration_s, "bus-off"))
    device_bus = InProcessBus(channel=link.channel, fd=True)
    stop = threading.Event()
    thread = threading.Thread(target=serve_drive, args=(peer, device_bus, stop), name="ddhand-peer", daemon=True)

    def factory() -> can.BusABC:
        bus: can.BusABC = InProcessBus(channel=link.channel, fd=True)
        if injection is not None and injection.kind == Drill.BUS_OFF:
            return BusOffAfter(bus, injection.tick(config.control_rate_hz, duration_s), link.node_id)
        return bus

    thread.start()
    try:
        yield SimulatedDDHand(factory, peer, link)
    finally:
        stop.set()
        thread.join(timeout=5.0)
        device_bus.shutdown()


@contextmanager
def simulated_delta(
    config: RobotConfig,
    lower: np.ndarray,
    upper: np.ndarray,
    home: np.ndarray,
    injection: Injection | None = None,
    duration_s: float = 0.0,
    host_stall_grace_s: float = 0.5,
    dynamics: Callable[[int], JointDynamics] | None = None,
) -> Iterator[SimulatedDelta]:
    """Mock delta modules behind a pty; yields the serial port path the host opens.

    ``dynamics(module_index)`` replaces each module's first-order actuators (e.g. pybullet deltas).
    """
    stream = config.stream
    assert isinstance(stream, ChunkStream)
    master, slave, path = open_pty_pair()
    settings = ModuleSettings(
        rate_hz=config.control_rate_hz, chunk_capacity=stream.chunk_capacity,
        watchdog_ticks=int(round(config.safety.device_watchdog_s * config.control_rate_hz)),
        host_stall_grace_s=host_stall_grace_s,
        sync_ticks=stream.waypoint_interval * stream.waypoints_per_chunk,
    )
    bank = ModuleBank.for_joints(settings, stream, np.asarray(lower, float), np.asarray(upper, float),
                                 np.asarray(home, float),
                                 fault=_peer_fault(injection, config.control_rate_hz, duration_s, ""),
                                 dynamics=dynamics)
    stop = threading.Event()
    thread = threading.Thread(target=serve_modules, args=(bank, master, stop), name="delta-peer", daemon=True)
    thread.start()
    try:
        yield SimulatedDelta(path, bank, SerialLink(port=path, baudrate=config.link.baudrate))
    finally:
        stop.set()
        thread.join(timeout=5.0)
        for fd in (master, slave):
            try:
                os.close(fd)
            except OSError:
                pass  # already closed by a bus-off drill


# ---- one entry point for every kind ------------------------------------------------------------


@dataclass(frozen=True)
class PeerKind:
    """How to simulate one kind of device: its peer starter and the joint blocks its controllers own."""

    start: Callable[..., object]  # a context manager like ``simulated_ddhand``
    blocks: Callable[[RobotConfig, int], list[tuple[np.ndarray, int]]]  # (joints, width) per controller


def _one_block(config: RobotConfig, joints: int) -> list[tuple[np.ndarray, int]]:
    return [(np.arange(joints), joints)]


def _module_blocks(config: RobotConfig, joints: int) -> list[tuple[np.ndarray, int]]:
    return [(np.asarray(j), ACTUATORS) for _, j in module_layout(joints, config.stream)]


def _ddhand(config, lower, upper, home, injection, duration_s, host_stall_grace_s, dynamics):
    return simulated_ddhand(config, lower, upper, home, injection, duration_s, host_stall_grace_s,
                            None if dynamics is None else dynamics(0))


def _delta(config, lower, upper, home, injection, duration_s, host_stall_grace_s, dynamics):
    return simulated_delta(config, lower, upper, home, injection, duration_s, host_stall_grace_s, dynamics)


PEERS: dict[str, PeerKind] = {
    "ddhand": PeerKind(_ddhand, _one_block),
    "delta_array": PeerKind(_delta, _module_blocks),
}


def peer_kind(kind: str) -> PeerKind:
    try:
        return PEERS[kind]
    except KeyError:
        raise HidexError(f"robot: '{kind}' has no simulated device (choose one of {', '.join(PEERS)})") from None


def device_blocks(config: RobotConfig, joints: int) -> list[tuple[np.ndarray, int]]:
    """The joints each simulated controller of ``config.kind`` owns, and how wide its own joint vector is."""
    return peer_kind(config.kind).blocks(config, joints)


def simulated_device(
    config: RobotConfig,
    lower: np.ndarray,
    upper: np.ndarray,
    home: np.ndarray,
    injection: Injection | None = None,
    duration_s: float = 0.0,
    host_stall_grace_s: float = 0.5,
    dynamics: Callable[[int], JointDynamics] | None = None,
):
    """The simulated device of ``config.kind`` (a context manager yielding ``SimulatedDDHand`` /
    ``SimulatedDelta``); ``dynamics(i)`` moves the joints of controller ``i`` (``device_blocks``)."""
    return peer_kind(config.kind).start(config, lower, upper, home, injection, duration_s, host_stall_grace_s,
                                        dynamics)
