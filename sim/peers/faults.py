"""Faults a peer injects on demand, triggered on its own device clock."""

from __future__ import annotations

from dataclasses import dataclass

PEER_KINDS = ("device-silent", "corrupt-frame", "drop-bytes", "stuck-joint", "bus-off")


@dataclass(frozen=True)
class PeerFault:
    """``kind`` starts at device tick ``at_tick`` and stays (a failing part does not heal by itself)."""

    kind: str | None = None
    at_tick: int = 0
    joint: int = 0  # for stuck-joint

    def due(self, kind: str, tick: int) -> bool:
        return self.kind == kind and tick >= self.at_tick


def corrupt(data: bytes) -> bytes:
    """Flip one bit in the middle of ``data``, as line noise the bus CRC missed would."""
    out = bytearray(data)
    if out:
        out[len(out) // 2] ^= 0x10
    return bytes(out)


def drop(data: bytes, every: int = 7) -> bytes:
    """Lose every ``every``-th byte (at least one), as an overrun UART or a truncated frame would."""
    return bytes(b for i, b in enumerate(data) if i % every != every - 1) if len(data) >= every else data[:-1]
