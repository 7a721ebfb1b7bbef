"""Errors users see. Each names what is wrong in one line; the CLIs print them without a traceback."""

from __future__ import annotations


class HidexError(Exception):
    """Base of every error HiDex reports to a user (exit code 2: bad input).

    A subclass may set another ``exit_code``: ``hidex.hardware.faults.ExecutionFault``, a run
    stopped by a fault or a device that cannot be reached, is 1. ``hidex.cli.common.run_cli``
    prints the one-line message and returns the code.
    """

    exit_code = 2


class ScenarioError(HidexError):
    """A scenario file or task folder that cannot be used: names the file and the field."""

    def __init__(self, file: str, field: str, message: str):
        self.file = str(file)
        self.field = field
        self.message = message
        super().__init__(f"{self.file}: {field}: {message}" if field else f"{self.file}: {message}")

    def __reduce__(self):
        """Rebuilt from its parts, so it crosses process boundaries (worker pools) intact."""
        return type(self), (self.file, self.field, self.message)
