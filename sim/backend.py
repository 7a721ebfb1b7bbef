"""The pybullet ``JointDynamics`` behind the protocol peers: decoded targets in, physics stepped.

``PhysicsDynamics`` advances the world one control tick per target row (``substeps`` physics
steps per tick, the target held and its velocity fed forward), so the device's simulated
clock and the physics clock are one. ``SharedPhysics`` lets several delta modules — each a
peer with its own 12 actuators — drive one world: every module hands its rows to a proxy
and the world advances as far as all modules have supplied targets.
"""

from __future__ import annotations

import time
from typing import Callable, Protocol

import numpy as np

from hidex.sim.world import World


class SimRobot(Protocol):
    """A robot body: wire joints (what the peers decode) map to actuators (what pybullet drives)."""

    joint_count: int
    actuators: int

    def actuator_targets(self, joints: np.ndarray, previous: np.ndarray) -> np.ndarray:
        """Actuator targets (n, A) for wire-joint rows (n, J); ``previous`` fills rows that fail."""
        ...

    def to_joints(self, states: np.ndarray) -> np.ndarray:
        """Wire joints (n, J) of measured actuator states (n, A)."""
        ...

    def reset(self, joints: np.ndarray) -> None: ...

    def command(self, target: np.ndarray, velocity: np.ndarray) -> None: ...

    def apply(self) -> None: ...

    def state(self) -> np.ndarray: ...

    def touching(self, other: int, min_force: float = 0.0) -> list[bool]: ...

    def normal_forces(self, other: int) -> np.ndarray: ...


Observer = Callable[[int], None]  # called with the tick count after every ``observe_every`` ticks


class PhysicsDynamics:
    """``JointDynamics`` over a whole robot: one tick = ``substeps`` physics steps."""

    def __init__(self, world: World, robot: SimRobot, rate_hz: float, substeps: int = 1,
                 observer: Observer | None = None, observe_every: int = 1):
        self.world, self.robot = world, robot
        self.tick_s = 1.0 / rate_hz
        self.substeps = substeps
        self.observer, self.observe_every = observer, max(1, observe_every)
        self.ticks = 0
        self.wall_s = 0.0
        self._last = np.zeros(robot.actuators)

    def reset(self, positions: np.ndarray) -> None:
        self.robot.reset(positions)
        self._last = self.robot.state().copy()

    def step(self, targets: np.ndarray) -> None:
        started = time.perf_counter()
        targets = np.asarray(targets, dtype=float).reshape(-1, self.robot.joint_count)
        goals = self.robot.actuator_targets(targets, self._last)
        velocities = np.diff(np.vstack((self._last, goals)), axis=0) / self.tick_s
        for i in range(len(goals)):
            self.robot.command(goals[i], velocities[i])
            for _ in range(self.substeps):
                self.robot.apply()
                self.world.step()
            self.ticks += 1
            if self.observer is not None and self.ticks % self.observe_every == 0:
                self.observer(self.ticks)
        if len(goals):
            self._last = goals[-1]
        self.wall_s += time.perf_counter() - started

    @property
    def positions(self) -> np.ndarray:
        return self.robot.to_joints(self.robot.state()[None])[0]

    @property
    def sim_time_s(self) -> float:
        return self.ticks * self.tick_s

    @property
    def real_time_factor(self) -> float | None:
        """Simulated seconds per wall-clock second spent stepping (None before any step)."""
        return self.sim_time_s / self.wall_s if self.wall_s > 0 else None


class SharedPhysics:
    """One world driven by several peers, each owning some of the robot's joints."""

    def __init__(self, dynamics: PhysicsDynamics, groups: list[np.ndarray]):
        self.dynamics = dynamics
        self.groups = [np.asarray(g, dtype=int) for g in groups]
        self._pending: list[list[np.ndarray]] = [[] for _ in groups]
        self._full = dynamics.positions.copy()

    def module(self, index: int, width: int) -> "ModuleDynamics":
        return ModuleDynamics(self, index, width)

    def submit(self, index: int, rows: np.ndarray) -> None:
        self._pending[index].extend(rows)
        ready = min(len(p) for p in self._pending)
        if ready == 0:
            return
        block = np.empty((ready, len(self._full)))
        for g, joints in enumerate(self.groups):
            block[:, joints] = np.array(self._pending[g][:ready])
            del self._pending[g][:ready]
        self.dynamics.step(block)

    def reset(self, index: int, values: np.ndarray) -> None:
        current = self.dynamics.positions
        full = np.where(np.isfinite(current), current, self._full)
        full[self.groups[index]] = values
        self._full = full
        self.dynamics.reset(full)


class ModuleDynamics:
    """The ``JointDynamics`` one delta module sees: its actuators (``width``, unused ones read 0)."""

    def __init__(self, shared: SharedPhysics, index: int, width: int):
        self.shared, self.index, self.width = shared, index, width
        self.joints = shared.groups[index]

    def reset(self, positions: np.ndarray) -> None:
        self.shared.reset(self.index, np.asarray(positions, dtype=float)[: len(self.joints)])

    def step(self, targets: np.ndarray) -> None:
        targets = np.asarray(targets, dtype=float)
        self.shared.submit(self.index, targets[:, : len(self.joints)])

    @property
    def positions(self) -> np.ndarray:
        out = np.zeros(self.width)
        out[: len(self.joints)] = self.shared.dynamics.positions[self.joints]
        return out
