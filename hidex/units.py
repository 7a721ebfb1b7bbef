"""Units of length: the one table of metres per unit, and exact conversions between them.

Every scenario, plan and rig measurement names its unit of length (``unitless``, ``m``, ``cm``,
``mm``); this module is where they mean something. ``METRES`` holds the exact ratios,
``METRES_PER_UNIT`` the floats the execution side multiplies by (a unitless scenario's lengths
are taken as metres there). ``Length`` converts between two units exactly: each number's
shortest decimal form times the ratio, rounded once, so 0.034 m and 34 mm both become the
3.4 cm a file in cm holds (``hidex.scenario.working_units`` plans every scenario in cm).
"""

from __future__ import annotations

from decimal import Decimal
from fractions import Fraction

import numpy as np

METRES: dict[str, Fraction] = {"m": Fraction(1), "cm": Fraction(1, 100), "mm": Fraction(1, 1000)}
LENGTH_UNITS = tuple(METRES)  # the units of a measured length
UNITS = ("unitless", *LENGTH_UNITS)  # the units a scenario or plan may be written in
METRES_PER_UNIT: dict[str, float] = {"unitless": 1.0, **{u: float(r) for u, r in METRES.items()}}


class Length:
    """Multiply lengths by a ratio of units exactly (see the module's docstring)."""

    def __init__(self, ratio: Fraction):
        self.ratio = Decimal(ratio.numerator) / Decimal(ratio.denominator)

    def scalar(self, x: float) -> float:
        return float(Decimal(repr(float(x))) * self.ratio)

    def __call__(self, x) -> np.ndarray:
        values = np.asarray(x, dtype=float)
        return np.array([self.scalar(v) for v in values.ravel()]).reshape(values.shape)

    def pose(self, pose: np.ndarray) -> np.ndarray:
        """A pose, or an (M, 7) array of them: positions converted, quaternions kept."""
        out = np.array(pose, dtype=float)
        out[..., :3] = self(out[..., :3])
        return out

    def contacts(self, contacts: list[dict]) -> list[dict]:
        """A contact list as the plan file and ``hidex-inspect`` write it (point, normal, distance)."""
        return [{**c, "point": self(c["point"]).tolist(), "distance": self.scalar(c["distance"])} for c in contacts]


def conversion(from_units: str, to_units: str) -> Length | None:
    """None when nothing changes (the same unit, or unitless, which converts to nothing)."""
    if from_units == to_units or from_units not in METRES or to_units not in METRES:
        return None
    return Length(METRES[from_units] / METRES[to_units])


def length_in(value: float, from_units: str, to_units: str) -> float:
    """One length converted between units (unitless lengths stay as they are)."""
    k = conversion(from_units, to_units)
    return float(value) if k is None else k.scalar(value)


def unit_label(units: str) -> str:
    """What follows a length in a message: " mm", or nothing for unitless lengths."""
    return "" if units == "unitless" else f" {units}"


def pose_in(pose: np.ndarray, from_units: str, to_units: str) -> np.ndarray:
    """A pose (or an (M, 7) array of poses) with its position converted between units."""
    k = conversion(from_units, to_units)
    return np.asarray(pose, dtype=float) if k is None else k.pose(pose)


def contacts_in(contacts: list[dict], from_units: str, to_units: str) -> list[dict]:
    """A contact list (point, normal, distance) converted between units."""
    k = conversion(from_units, to_units)
    return contacts if k is None else k.contacts(contacts)
