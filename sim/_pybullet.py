"""pybullet, imported quietly: ``from hidex.sim._pybullet import pb``.

pybullet's C module prints its build time on stderr when it is first imported; a command's
stderr carries its own errors only (one line each, README), so it is imported here once with
file descriptor 2 pointed at /dev/null. Python-level errors of the import still show. Only the
modules of the physics simulation import this: ``hidex.sim`` itself, its peers and everything
``--no-physics`` and ``--hardware`` use load without pybullet.
"""

import os
import sys


def _import_pybullet_quietly():
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError, AttributeError):  # no usable descriptor 2: import as is
        import pybullet

        return pybullet
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        import pybullet
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)
    return pybullet


pb = _import_pybullet_quietly()
