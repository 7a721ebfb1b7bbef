"""Bus and serial-line budget arithmetic: refuse a stream the link cannot carry.

The budgets themselves: docs/robots.md, "Rates and link budgets".

Frame lengths follow ISO 11898-1 for 11-bit identifiers. Classic CAN: 47 + 8·n bits
including the 3-bit interframe space, plus at most ⌊(34 + 8·n − 1)/4⌋ stuff bits. CAN FD
with bit-rate switching: 29 bits at the nominal (arbitration) rate — SOF…BRS (17) and
ACK/EOF/IFS (12) — and, at the data rate, ESI, DLC, the payload, the 4-bit stuff count,
the CRC (17 bits up to 16 bytes, 21 above) with its fixed stuff bits, and the CRC
delimiter. Worst-case dynamic stuffing adds ⌊(17 + 5 + 8·n − 1)/4⌋ bits, the first
⌊16/4⌋ = 4 of them in the arbitration phase.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from hidex.errors import HidexError

FD_LENGTHS = (0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64)
ARBITRATION_BITS_FD = 17 + 12  # SOF..BRS, then ACK slot/delimiter, EOF, IFS
ARBITRATION_STUFF_WORST = (17 - 1) // 4
SERIAL_BITS_PER_BYTE = 10  # 8N1: start bit, 8 data bits, stop bit


class BudgetError(HidexError):
    """A stream the bus or serial line cannot carry; the message gives the numbers."""


@dataclass(frozen=True)
class CanTiming:
    """Bit rates of a CAN bus; ``data_bitrate`` only matters for CAN FD."""

    fd: bool = True
    nominal_bitrate: float = 1_000_000
    data_bitrate: float = 5_000_000

    def describe(self) -> str:
        if self.fd:
            return f"CAN FD {self.nominal_bitrate / 1e6:g}/{self.data_bitrate / 1e6:g} Mbit/s"
        return f"classic CAN {self.nominal_bitrate / 1e6:g} Mbit/s"


@dataclass(frozen=True)
class Traffic:
    """One periodic frame stream on a link."""

    name: str
    payload_bytes: int
    rate_hz: float


@dataclass(frozen=True)
class LinkLoad:
    """Fraction of link time used by a set of streams, best (no stuffing) and worst case."""

    nominal: float
    worst: float
    lines: tuple[str, ...]  # one human-readable line per stream


def classic_frame_bits(payload_bytes: int) -> tuple[int, int]:
    """(nominal, worst-case) bits of a classic CAN 2.0A data frame incl. the interframe space."""
    if not 0 <= payload_bytes <= 8:
        raise ValueError(f"classic CAN carries 0..8 bytes, not {payload_bytes}")
    bits = 47 + 8 * payload_bytes
    return bits, bits + (34 + 8 * payload_bytes - 1) // 4


def fd_frame_time(payload_bytes: int, nominal_bitrate: float, data_bitrate: float) -> tuple[float, float]:
    """(nominal, worst-case) seconds of a CAN FD frame with bit-rate switching, 11-bit id."""
    if payload_bytes not in FD_LENGTHS:
        raise ValueError(f"CAN FD payloads are {FD_LENGTHS} bytes, not {payload_bytes}")
    crc_bits = 17 if payload_bytes <= 16 else 21
    fixed_stuff = math.ceil((4 + crc_bits) / 4)
    data_bits = 1 + 4 + 8 * payload_bytes + 4 + crc_bits + fixed_stuff + 1
    nominal = ARBITRATION_BITS_FD / nominal_bitrate + data_bits / data_bitrate
    dynamic_stuff = (17 + 5 + 8 * payload_bytes - 1) // 4
    worst = (
        nominal
        + ARBITRATION_STUFF_WORST / nominal_bitrate
        + (dynamic_stuff - ARBITRATION_STUFF_WORST) / data_bitrate
    )
    return nominal, worst


def frame_time(payload_bytes: int, timing: CanTiming) -> tuple[float, float]:
    """(nominal, worst-case) seconds one frame occupies the bus."""
    if timing.fd:
        return fd_frame_time(payload_bytes, timing.nominal_bitrate, timing.data_bitrate)
    nominal, worst = classic_frame_bits(payload_bytes)
    return nominal / timing.nominal_bitrate, worst / timing.nominal_bitrate


def can_load(traffic: list[Traffic], timing: CanTiming) -> LinkLoad:
    nominal = worst = 0.0
    lines = []
    for t in traffic:
        tn, tw = frame_time(t.payload_bytes, timing)
        nominal += tn * t.rate_hz
        worst += tw * t.rate_hz
        lines.append(f"{t.name}: {t.payload_bytes} B at {t.rate_hz:g} Hz, {tn * 1e6:.1f}..{tw * 1e6:.1f} µs/frame")
    return LinkLoad(nominal, worst, tuple(lines))


def check_can_load(traffic: list[Traffic], timing: CanTiming, limit: float) -> LinkLoad:
    """The load of ``traffic``; raises BudgetError when the worst case exceeds ``limit``."""
    for t in traffic:
        if not timing.fd and t.payload_bytes > 8:
            raise BudgetError(
                f"bus budget: {t.name} needs {t.payload_bytes}-byte frames but {timing.describe()} carries at most 8"
            )
    load = can_load(traffic, timing)
    if load.worst > limit:
        raise BudgetError(
            f"bus budget: {timing.describe()} would be {100 * load.nominal:.0f}..{100 * load.worst:.0f} % loaded "
            f"(limit {100 * limit:.0f} %): " + "; ".join(load.lines)
        )
    return load


def serial_load(traffic: list[Traffic], baudrate: float) -> LinkLoad:
    """Fraction of a UART's time the streams use (8N1, no stuffing, so nominal = worst)."""
    total = 0.0
    lines = []
    for t in traffic:
        seconds = t.payload_bytes * SERIAL_BITS_PER_BYTE / baudrate
        total += seconds * t.rate_hz
        lines.append(f"{t.name}: {t.payload_bytes} B at {t.rate_hz:g} Hz, {seconds * 1e3:.2f} ms/packet")
    return LinkLoad(total, total, tuple(lines))


def check_serial_load(traffic: list[Traffic], baudrate: float, limit: float) -> LinkLoad:
    """The line time of ``traffic``; raises BudgetError when it exceeds ``limit``."""
    load = serial_load(traffic, baudrate)
    if load.worst > limit:
        raise BudgetError(
            f"serial budget: {baudrate:g} baud would be {100 * load.worst:.0f} % busy "
            f"(limit {100 * limit:.0f} %): " + "; ".join(load.lines)
        )
    return load
