"""A one-line progress bar with ETA on stderr, drawn only when stderr is a terminal."""

from __future__ import annotations

import sys
import time
from typing import TextIO

WIDTH = 30
REFRESH_S = 0.2


def clock(seconds: float) -> str:
    s = int(round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


class Progress:
    """``total`` runs to do (``skipped`` more were already in the CSV); ETA from the mean pace so far."""

    def __init__(self, total: int, skipped: int = 0, enabled: bool = True, stream: TextIO | None = None):
        self.stream = stream or sys.stderr
        self.enabled = enabled and self.stream.isatty()
        self.total, self.skipped, self.done = total, skipped, 0
        self.start = time.perf_counter()
        self.last_draw = 0.0
        self.draw(force=True)

    def line(self) -> str:
        elapsed = time.perf_counter() - self.start
        frac = self.done / self.total if self.total else 1.0
        filled = int(WIDTH * frac)
        eta = clock(elapsed / self.done * (self.total - self.done)) if self.done else "?"
        skipped = f", {self.skipped} resumed" if self.skipped else ""
        return (f"[{'#' * filled}{'-' * (WIDTH - filled)}] {self.done}/{self.total} runs{skipped}  "
                f"elapsed {clock(elapsed)}  ETA {eta}")

    def draw(self, force: bool = False) -> None:
        now = time.perf_counter()
        if not self.enabled or (not force and now - self.last_draw < REFRESH_S):
            return
        self.last_draw = now
        self.stream.write("\r" + self.line())
        self.stream.flush()

    def advance(self) -> None:
        self.done += 1
        self.draw(force=self.done == self.total)

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
