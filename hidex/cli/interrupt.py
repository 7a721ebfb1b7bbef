"""The command lines' one SIGINT/SIGTERM handler: a signal asks for a stop, the work stops where it can.

    with Interrupt(message="stopping …") as interrupted:
        plan_scenario(..., stop=interrupted)         # the planner polls interrupted()
        execute(..., stop=interrupted)                # the executor reads interrupted.signal

The first signal is recorded (``signal``, and ``interrupted()`` is true) and ``message``
printed; a later one aborts with ``KeyboardInterrupt`` (``repeat="abort"``, the planner's second
Ctrl-C) or is ignored (``repeat="ignore"``: a controlled stop of the robot is already under way).
``abort=True`` turns the first signal into ``KeyboardInterrupt`` at once (a batch stopped by its
scheduler's SIGTERM). Handlers are installed only in the main thread, and restored on exit.
The library never installs one: ``execute`` and the planner take the request as an argument.
"""

from __future__ import annotations

import signal as _signal
import sys
import threading
from collections.abc import Sequence


class Interrupt:
    def __init__(self, signals: Sequence[int] = (_signal.SIGINT, _signal.SIGTERM), message: str | None = None,
                 repeat: str = "abort", abort: bool = False):
        if repeat not in ("abort", "ignore"):
            raise ValueError(f"repeat: 'abort' or 'ignore', got {repeat!r}")
        self.signals, self.message, self.repeat, self.abort = tuple(signals), message, repeat, abort
        self.signal: int | None = None
        self._previous: dict[int, object] = {}

    def __enter__(self) -> "Interrupt":
        self.signal = None
        if threading.current_thread() is threading.main_thread():
            for sig in self.signals:
                self._previous[sig] = _signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc) -> None:
        for sig, previous in self._previous.items():
            _signal.signal(sig, previous)
        self._previous.clear()

    def __call__(self) -> bool:
        """True once a signal asked for a stop."""
        return self.signal is not None

    @property
    def requested(self) -> bool:
        return self.signal is not None

    def _handle(self, signum, frame) -> None:
        if self.abort or (self.signal is not None and self.repeat == "abort"):
            raise KeyboardInterrupt
        if self.signal is None:
            self.signal = signum
            if self.message:
                print(self.message, file=sys.stderr)
