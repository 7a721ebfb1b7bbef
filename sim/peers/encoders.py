"""A mock device's true encoders: the offsets, signs and noise calibration has to find.

``Encoders`` wraps any ``JointDynamics`` (first-order, pybullet, ...) so that the firmware
above it works in the *drive frame* — what the device's encoders read and what its set-points
mean — while the joints below move in the *physical frame* of the kinematic model:

    drive = sign · physical + offset   (+ Gaussian noise on every reading)

With sign 1, offset 0 and no noise it is transparent. ``seat`` is the calibration jig: it
puts the physical joints at a known pose, as an engineer seating the fingertips would.
"""

from __future__ import annotations

import numpy as np

from hidex.sim.peers.dynamics import JointDynamics


class Encoders:
    def __init__(self, inner: JointDynamics, sign: np.ndarray, offset: np.ndarray, noise: float = 0.0,
                 rng: np.random.Generator | None = None):
        self.inner = inner
        self.sign = np.asarray(sign, dtype=float)
        self.offset = np.asarray(offset, dtype=float)
        if noise > 0.0 and rng is None:
            raise ValueError("encoder noise needs an explicit numpy Generator")
        self.noise = float(noise)
        self.rng = rng

    def _to_physical(self, drive: np.ndarray) -> np.ndarray:
        return (np.asarray(drive, dtype=float) - self.offset) / self.sign

    def _to_drive(self, physical: np.ndarray) -> np.ndarray:
        return self.sign * physical + self.offset

    def reset(self, positions: np.ndarray) -> None:
        self.inner.reset(self._to_physical(positions))

    def step(self, targets: np.ndarray) -> None:
        self.inner.step(self._to_physical(targets))

    @property
    def positions(self) -> np.ndarray:
        """What the encoders read now (drive frame, with noise)."""
        reading = self._to_drive(self.inner.positions)
        if self.noise > 0.0:
            reading = reading + self.rng.normal(0.0, self.noise, reading.shape)
        return reading

    @property
    def physical(self) -> np.ndarray:
        """Where the joints really are (model frame): what an external tracker sees."""
        return self.inner.positions

    def seat(self, physical: np.ndarray) -> None:
        """The jig: place the joints exactly at ``physical`` (model frame)."""
        self.inner.reset(np.asarray(physical, dtype=float))
