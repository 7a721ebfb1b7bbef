"""Reading the files a user hands HiDex: bounded, and every failure one sentence.

Scenario files, task folders, meshes, point tables, plans and rig files are all read through
``read_bytes``: a missing file, a folder, a device or FIFO (which would block or never end),
an unreadable file (permissions, I/O errors) and a file larger than its kind's limit are
refused before anything is parsed, with what is wrong in the user's terms. The caller turns
the sentence into its own error naming the file and field (``ScenarioError``, ``RigError``, …).
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

MiB = 1 << 20
MAX_TEXT_BYTES = 16 * MiB  # scenario and rig YAML, points and session CSV
MAX_PLAN_BYTES = 64 * MiB  # plan JSON
MAX_MESH_BYTES = 64 * MiB  # STL, OBJ, … (a 64 MiB binary STL holds 1.3 million triangles)


class UnreadableFile(Exception):
    """Why a file cannot be read, in a few words ("is a folder, not a file")."""


def kind_of(path: Path | str) -> str:
    """``"file"``, ``"folder"``, ``"missing"`` or ``"special"`` (device, FIFO, socket); a path the
    system cannot even look up (a name too long, a NUL byte, no permission) is ``UnreadableFile``."""
    try:
        info = os.stat(path)
    except (FileNotFoundError, NotADirectoryError):
        return "missing"
    except OSError as exc:
        raise UnreadableFile(f"cannot read it ({unreadable_reason(exc)})") from None
    except ValueError:  # an embedded NUL byte
        raise UnreadableFile("cannot read it (the path holds a NUL byte)") from None
    if stat.S_ISDIR(info.st_mode):
        return "folder"
    return "file" if stat.S_ISREG(info.st_mode) else "special"


def read_bytes(path: Path | str, limit: int = MAX_TEXT_BYTES) -> bytes:
    """The whole file, or ``UnreadableFile`` saying why not (never blocks on a FIFO or device)."""
    path = Path(path)
    kind = kind_of(path)
    if kind == "missing":
        raise UnreadableFile("no such file")
    if kind == "folder":
        raise UnreadableFile("is a folder, not a file")
    if kind == "special":
        raise UnreadableFile("is not a regular file (a device, FIFO or socket)")
    info = os.stat(path)
    if info.st_size > limit:
        raise UnreadableFile(f"is {_size(info.st_size)}; at most {_size(limit)} is read")
    try:
        with open(path, "rb") as handle:
            data = handle.read(limit + 1)  # files under /proc report size 0 but have content
    except OSError as exc:
        raise UnreadableFile(f"cannot read it ({unreadable_reason(exc)})") from None
    if len(data) > limit:
        raise UnreadableFile(f"is larger than {_size(limit)}, the most that is read")
    return data


def read_text(path: Path | str, limit: int = MAX_TEXT_BYTES) -> str:
    """``read_bytes`` decoded as UTF-8 (a byte-order mark is dropped)."""
    data = read_bytes(path, limit)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise UnreadableFile(f"is not a UTF-8 text file (byte {exc.start} is 0x{data[exc.start]:02x})") from None


def unreadable_reason(exc: OSError) -> str:
    if isinstance(exc, PermissionError):
        return "permission denied"
    return exc.strerror.lower() if exc.strerror else str(exc)


def _size(n: int) -> str:
    return f"{n / MiB:.3g} MiB" if n >= MiB else f"{n} bytes"
