"""The pybullet mock robots and the simulated runs (docs/simulation.md).

pybullet's C module prints its build time on stderr when it is first imported; a command's
stderr carries its own errors only (one line each, README), so the package imports it once here with
file descriptor 2 pointed at /dev/null. Python-level errors of the import still show.
"""

import os
import sys


def _import_pybullet_quietly() -> None:
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError, AttributeError):  # no usable descriptor 2: import as is
        import pybullet  # noqa: F401
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        import pybullet  # noqa: F401
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


_import_pybullet_quietly()
