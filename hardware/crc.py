"""CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF), the integrity check of both wire protocols.

``binascii.crc_hqx`` computes it in C; the protocols seed it with the frame's identity
(CAN id, or serial packet header) so a payload delivered under the wrong id fails too.
"""

from __future__ import annotations

import binascii

INIT = 0xFFFF


def crc16(data: bytes, init: int = INIT) -> int:
    return binascii.crc_hqx(data, init)
