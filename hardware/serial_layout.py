"""Which delta robots' carriages each module drives: robot r -> module r // robots_per_module."""

from __future__ import annotations

import numpy as np

from hidex.errors import HidexError
from hidex.hardware.config import ChunkStream
from hidex.hardware.protocol_serial import ACTUATORS

CARRIAGES_PER_ROBOT = 3


def module_layout(joints: int, stream: ChunkStream) -> list[tuple[int, np.ndarray]]:
    """(module id, joint indices it drives, in actuator order) for ``joints`` = 3 × robots."""
    per_module = CARRIAGES_PER_ROBOT * stream.robots_per_module
    if per_module > ACTUATORS:
        raise HidexError(f"stream.robots_per_module: {stream.robots_per_module} robots per module need "
                         f"{per_module} > {ACTUATORS} actuators")
    count = -(-joints // per_module)
    ids = stream.module_ids or tuple(range(1, count + 1))
    if len(ids) < count:
        raise HidexError(f"stream.module_ids: {joints // CARRIAGES_PER_ROBOT} delta robots at "
                         f"{stream.robots_per_module} per module need {count} modules, only {len(ids)} module ids "
                         "are given")
    return [(int(ids[m]), np.arange(m * per_module, min(joints, (m + 1) * per_module))) for m in range(count)]
