"""Typed access to a scenario document: every read names its file and dotted field on failure.

Both loaders (our format and reference task folders) read through ``Field`` so that every
rule (types, lengths, finite numbers, positive sizes, unknown keys with a suggestion,
missing files, ``${assets}``) is enforced once and reported the same way::

    pick_card.yaml: object.shape.box.size[2]: must be > 0, got -1
"""

from __future__ import annotations

import difflib
import hashlib
import math
import os
import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hidex.errors import ScenarioError
from hidex.files import MAX_TEXT_BYTES, UnreadableFile, kind_of, read_bytes
from hidex.geometry.pose import as_pose
from hidex.scenario.shipped import shipped_assets

ASSETS_ENV = "HIDEX_ASSETS"
_PLACEHOLDER = re.compile(r"\$\{([^}]*)\}")
MIN_NORM = 1e-9  # below this a quaternion or direction counts as zero
MAX_MAGNITUDE = 1e9  # no number in a scenario or rig file is larger: beyond, arithmetic overflows
MIN_LENGTH, MAX_LENGTH = 1e-6, 1e6  # object and part dimensions, in the scenario's units


@dataclass
class LoadContext:
    """What one load shares: the ``${assets}`` folder and a hash over every file read."""

    assets: Path | None = None
    files: list[Path] = field(default_factory=list)
    _hash: Any = field(default_factory=hashlib.sha256, repr=False)

    def read(self, path: Path, limit: int = MAX_TEXT_BYTES) -> bytes:
        """Read a file and fold it into the content hash (each file once, in read order);
        ``hidex.files.UnreadableFile`` says why a file cannot be read."""
        data = read_bytes(path, limit)
        if path not in self.files:
            self.files.append(path)
            self._hash.update(len(data).to_bytes(8, "little"))
            self._hash.update(data)
        return data

    def content_hash(self) -> str:
        return self._hash.hexdigest()


def join(path: str, key: str | int) -> str:
    if isinstance(key, int):
        return f"{path}[{key}]"
    return f"{path}.{key}" if path else key


def describe(value: Any) -> str:
    """A short rendering of a bad value for an error message."""
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if value is None:
        return "nothing (null)"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def suggestion(word: str, choices: Iterable[str]) -> str:
    """' (did you mean 'x'?)' for the closest choice, or the list of choices."""
    choices = sorted(choices)
    close = difflib.get_close_matches(word, choices, n=1, cutoff=0.6)
    if close:
        return f"did you mean '{close[0]}'?"
    return "expected one of: " + ", ".join(choices)


@dataclass(frozen=True)
class Field:
    """One value of the document with where it sits: file label, dotted path, folder for paths."""

    value: Any
    path: str
    file: str
    folder: Path
    ctx: LoadContext

    # ---- structure -------------------------------------------------------------------------

    def error(self, message: str) -> ScenarioError:
        return ScenarioError(self.file, self.path, message)

    def mapping(self) -> dict:
        if not isinstance(self.value, dict):
            raise self.error(f"must be a mapping (key: value), got {describe(self.value)}")
        for key in self.value:
            if not isinstance(key, str):
                raise self.error(f"keys must be names, got {describe(key)}")
        return self.value

    def has(self, key: str) -> bool:
        return key in self.mapping()

    def get(self, key: str) -> Field | None:
        """The child ``key``, or None when absent (an explicit ``null`` counts as absent)."""
        mapping = self.mapping()
        if mapping.get(key) is None:
            return None
        label, folder = getattr(mapping, "origins", {}).get(key, (self.file, self.folder))
        return Field(mapping[key], join(self.path, key), label, folder, self.ctx)

    def require(self, key: str) -> Field:
        child = self.get(key)
        if child is None:
            raise ScenarioError(self.file, join(self.path, key), "required field is missing")
        return child

    def check_keys(self, allowed: Iterable[str]) -> None:
        """Reject keys outside ``allowed``, suggesting the closest valid one."""
        allowed = set(allowed)
        mapping = self.mapping()
        for key in mapping:
            if key not in allowed:
                label = getattr(mapping, "origins", {}).get(key, (self.file,))[0]
                raise ScenarioError(label, join(self.path, key), f"unknown key; {suggestion(key, allowed)}")

    def one_of(self, keys: Iterable[str]) -> tuple[str, Field]:
        """The single present key among ``keys`` (e.g. the shape kind) and its value."""
        keys = list(keys)
        present = [k for k in keys if self.has(k)]
        if len(present) != 1:
            what = "none" if not present else "both " + " and ".join(present)
            raise self.error(f"needs exactly one of {', '.join(keys)}; found {what}")
        return present[0], self.require(present[0])

    def items(self) -> list[Field]:
        if not isinstance(self.value, list):
            raise self.error(f"must be a list, got {describe(self.value)}")
        return [Field(v, join(self.path, i), self.file, self.folder, self.ctx) for i, v in enumerate(self.value)]

    # ---- scalars ---------------------------------------------------------------------------

    def number(self, *, gt: float | None = None, ge: float | None = None, le: float | None = None) -> float:
        v = self.value
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise self.error(f"must be a number, got {describe(v)}")
        try:
            v = float(v)
        except OverflowError:  # an integer beyond a float's range
            raise self.error("must be a finite number, got one too large for a float") from None
        if math.isnan(v):
            raise self.error("must be a finite number, got NaN (not a number)")
        if not math.isfinite(v):
            raise self.error(f"must be a finite number, got {'-' if v < 0 else ''}infinity")
        if abs(v) > MAX_MAGNITUDE:
            raise self.error(f"must lie within ±{MAX_MAGNITUDE:g}, got {_g(v)}")
        if gt is not None and not v > gt:
            raise self.error(f"must be > {_g(gt)}, got {_g(v)}")
        if ge is not None and not v >= ge:
            raise self.error(f"must be ≥ {_g(ge)}, got {_g(v)}")
        if le is not None and not v <= le:
            raise self.error(f"must be ≤ {_g(le)}, got {_g(v)}")
        return v

    def integer(self, *, gt: int | None = None, ge: int | None = None, le: int | None = None) -> int:
        v = self.value
        if isinstance(v, float) and math.isnan(v):
            raise self.error("must be a whole number, got NaN (not a number)")
        if isinstance(v, float) and v.is_integer():
            v = int(v)
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.error(f"must be a whole number, got {describe(v)}")
        if gt is not None and not v > gt:
            raise self.error(f"must be > {gt}, got {v}")
        if ge is not None and not v >= ge:
            raise self.error(f"must be ≥ {ge}, got {v}")
        if le is not None and not v <= le:
            raise self.error(f"must be ≤ {le:,}, got {v:,}")
        return v

    def length(self) -> float:
        """A dimension of a shape: > 0 and within ``MIN_LENGTH`` … ``MAX_LENGTH``."""
        v = self.number(gt=0)
        if not MIN_LENGTH <= v <= MAX_LENGTH:
            raise self.error(f"must lie within {MIN_LENGTH:g} … {MAX_LENGTH:g} (the scenario's units), got {_g(v)}")
        return v

    def lengths(self, count: int) -> np.ndarray:
        """``count`` dimensions (``length``)."""
        if not isinstance(self.value, list) or len(self.value) != count:
            self.vector(count)  # the usual message
        return np.array([item.length() for item in self.items()], dtype=float)

    def boolean(self) -> bool:
        if not isinstance(self.value, bool):
            raise self.error(f"must be true or false, got {describe(self.value)}")
        return self.value

    def string(self, choices: Iterable[str] | None = None) -> str:
        if not isinstance(self.value, str):
            raise self.error(f"must be text, got {describe(self.value)}")
        if choices is not None and self.value not in (choices := list(choices)):
            raise self.error(f"unknown value {self.value!r}; {suggestion(self.value, choices)}")
        return self.value

    # ---- vectors ---------------------------------------------------------------------------

    def vector(self, length: int | None = None, *, gt: float | None = None) -> np.ndarray:
        """A list of finite numbers (of ``length`` when given) as a float array."""
        if not isinstance(self.value, list):
            raise self.error(f"must be a list of {length or 'some'} numbers, got {describe(self.value)}")
        if length is not None and len(self.value) != length:
            raise self.error(f"must have {length} numbers, got {len(self.value)}")
        return np.array([item.number(gt=gt) for item in self.items()], dtype=float)

    def matrix(self, rows: int, cols: int) -> np.ndarray:
        """``rows`` lists of ``cols`` numbers."""
        items = self.items()
        if len(items) != rows:
            raise self.error(f"must have {rows} rows, got {len(items)}")
        return np.array([row.vector(cols) for row in items])

    def direction(self) -> np.ndarray:
        """A 3-vector scaled to unit length."""
        v = self.vector(3)
        norm = float(np.linalg.norm(v))
        if norm < MIN_NORM:
            raise self.error("must be a non-zero direction, got [0, 0, 0]")
        return v / norm

    def pose(self) -> np.ndarray:
        """``[x, y, z, qx, qy, qz, qw]``; the quaternion is normalised, a zero one is an error."""
        v = self.vector(7)
        if np.linalg.norm(v[3:]) < MIN_NORM:
            raise self.error("quaternion [qx, qy, qz, qw] has zero length; identity is [0, 0, 0, 1]")
        return as_pose(v)

    def box_limits(self) -> np.ndarray:
        """``[xmin, xmax, ymin, ymax, zmin, zmax]`` with every min ≤ max."""
        v = self.vector(6)
        for axis, (lo, hi) in zip("xyz", v.reshape(3, 2)):
            if lo > hi:
                raise self.error(f"{axis}min {_g(lo)} is above {axis}max {_g(hi)}")
        return v

    # ---- files -----------------------------------------------------------------------------

    def file_path(self) -> Path:
        """An existing file: relative to this document's folder, or under ``${assets}``."""
        text = self.string()
        for name in _PLACEHOLDER.findall(text):
            if name != "assets":
                raise self.error(f"unknown placeholder ${{{name}}}; only ${{assets}} is supported")
        if "${assets}" in text:
            text = text.replace("${assets}", str(self._assets_folder()))
        path = Path(text).expanduser()
        if not path.is_absolute():
            path = self.folder / path
        try:
            kind = kind_of(path)
        except UnreadableFile as exc:
            raise self.error(f"{describe(str(path))}: {exc}") from None
        if kind == "folder":
            raise self.error(f"{path} is a folder, not a file")
        if kind == "missing":
            raise self.error(f"file not found: {path}")
        return path

    def _assets_folder(self) -> Path:
        """``--assets``, else ``HIDEX_ASSETS``, else the shipped YCB folder."""
        folder = assets_folder(self.ctx.assets)
        if not folder.is_dir():
            raise self.error(f"the assets folder {folder} does not exist")
        return folder


def assets_folder(given: Path | None = None) -> Path:
    """The folder ``${assets}`` stands for: ``given`` (``--assets``), else ``$HIDEX_ASSETS``, else the
    shipped YCB meshes and point files. Relative folders are the user's, not a document's."""
    if given is None and os.environ.get(ASSETS_ENV):
        given = Path(os.environ[ASSETS_ENV])
    if given is None:
        return shipped_assets()
    return given.expanduser().resolve()


def _g(v: float) -> str:
    """Numbers in messages: 3 not 3.0, but keep 1e-4 readable."""
    return f"{v:g}"


def check_sections(root: Field, sections: dict[str, Iterable[str]]) -> None:
    """Unknown-key checks for the nested mappings named by dotted section paths ('' = ``root``)."""
    for dotted, allowed in sections.items():
        node: Field | None = root
        for key in filter(None, dotted.split(".")):
            node = node.get(key)
            if node is None:
                break
        if node is not None:
            node.check_keys(allowed)


def sections_from_leaves(leaves: Iterable[str]) -> dict[str, set[str]]:
    """``{"a.b.c", "a.d"}`` → ``{"": {"a"}, "a": {"b", "d"}, "a.b": {"c"}}`` (parents first)."""
    sections: dict[str, set[str]] = {}
    for leaf in leaves:
        parts = leaf.split(".")
        for i, part in enumerate(parts):
            sections.setdefault(".".join(parts[:i]), set()).add(part)
    return sections
