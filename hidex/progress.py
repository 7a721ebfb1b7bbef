"""The one progress line of every command, on stderr, drawn only on a terminal.

    bar = ProgressBar("hidex-run ddhand", 2.0, unit="s")   # a bar: 50 % of 2.0 s …
    bar(0.5)                                               # … by fraction, or bar.update(1.0) by amount
    bar.close()

``total=None`` makes a status line without a bar (the planner's: elapsed time, nodes, reward);
``eta=True`` adds the elapsed time and an estimate of the rest (a batch of runs). The line is
redrawn at most every ``period_s``; ``close`` ends it with a newline (``keep=False``: wipes it).
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

WIDTH = 30
PERIOD_S = 0.1  # redraw at most this often


def clock(seconds: float) -> str:
    s = int(round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


class ProgressBar:
    def __init__(self, label: str, total: float | None = None, *, unit: str = "s", eta: bool = False,
                 keep: bool = True, enabled: bool = True, stream: TextIO | None = None, period_s: float = PERIOD_S):
        """``stream`` defaults to ``sys.stderr`` as it is when the bar is made (tests replace it)."""
        self.label, self.total, self.unit = label, total, unit
        self.eta, self.keep, self.period_s = eta, keep, period_s
        self.stream = sys.stderr if stream is None else stream
        self.enabled = enabled and self.stream.isatty()
        self.done = 0.0
        self.started = time.perf_counter()
        self._last = 0.0
        self._width = 0

    def __call__(self, fraction: float) -> None:
        """Draw ``fraction`` (0–1) of the total."""
        self.update(fraction * (self.total or 0.0))

    def update(self, done: float, detail: str = "", force: bool = False) -> None:
        """Draw ``done`` of the total (and ``detail`` after it)."""
        self.done = done
        now = time.perf_counter()
        if not self.enabled or (not force and now - self._last < self.period_s):
            return
        self._last = now
        line = self.line(detail)
        self._width = max(self._width, len(line))
        self.stream.write("\r" + line)
        self.stream.flush()

    def line(self, detail: str = "") -> str:
        if self.total is None:
            return f"{self.label}{detail}"
        f = min(max(self.done / self.total, 0.0), 1.0) if self.total else 1.0
        filled = int(f * WIDTH)
        text = f"{self.label} [{'#' * filled}{'.' * (WIDTH - filled)}] {100 * f:3.0f}% {self._amount(self.done)}/" \
               f"{self._amount(self.total)} {self.unit}{detail}"
        if self.eta:
            elapsed = time.perf_counter() - self.started
            rest = clock(elapsed / self.done * (self.total - self.done)) if self.done else "?"
            text += f"  elapsed {clock(elapsed)}  ETA {rest}"
        return text

    def _amount(self, value: float) -> str:
        return f"{value:.0f}" if float(self.total).is_integer() and float(value).is_integer() and self.unit != "s" \
            else f"{value:.1f}"

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\n" if self.keep else "\r" + " " * self._width + "\r")
            self.stream.flush()
