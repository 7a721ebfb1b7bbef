"""A one-line progress bar on stderr, drawn only on a terminal."""

from __future__ import annotations

import sys
import time
from typing import TextIO

WIDTH = 30
PERIOD_S = 0.1  # redraw at most this often


class ProgressBar:
    def __init__(self, label: str, total_s: float, stream: TextIO | None = None):
        """``stream`` defaults to ``sys.stderr`` as it is when the bar is made (tests replace it)."""
        self.label, self.total_s = label, total_s
        self.stream = sys.stderr if stream is None else stream
        self.enabled = self.stream.isatty()
        self._last = 0.0

    def __call__(self, fraction: float) -> None:
        now = time.monotonic()
        if not self.enabled or now - self._last < PERIOD_S:
            return
        self._last = now
        f = min(max(fraction, 0.0), 1.0)
        done = int(f * WIDTH)
        self.stream.write(f"\r{self.label} [{'#' * done}{'.' * (WIDTH - done)}] {100 * f:3.0f}% "
                          f"{f * self.total_s:.1f}/{self.total_s:.1f} s")
        self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
