"""The scenarios shipped with HiDex (package data ``hidex.scenarios``), found by name."""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from hidex.scenario.yamldoc import parse_yaml

SHIPPED_PACKAGE = "hidex.scenarios"
ROBOT_KINDS = ("free_spheres", "ddhand", "delta_array")


@dataclass(frozen=True)
class ScenarioInfo:
    name: str
    robot: str
    description: str


def shipped_folder() -> Path:
    """The folder holding the shipped ``*.yaml`` files (installed or editable)."""
    root = resources.files(SHIPPED_PACKAGE)
    if not isinstance(root, Path):  # a zipped install; setuptools installs unzipped
        raise RuntimeError(f"{SHIPPED_PACKAGE} is not installed as plain files")
    return root


def shipped_assets() -> Path:
    """The folder ``${assets}`` means when neither ``--assets`` nor ``HIDEX_ASSETS`` names one: the
    YCB meshes and candidate-point files the shipped scenarios use (package data)."""
    return shipped_folder() / "assets" / "ycb"


def shipped_names() -> list[str]:
    return sorted(p.stem for p in shipped_folder().glob("*.yaml"))


def shipped_path(name: str) -> Path | None:
    if "/" in name or "\0" in name or len(name) > 200:  # no shipped name is a path or that long
        return None
    path = shipped_folder() / f"{name}.yaml"
    return path if path.is_file() else None


def _info(path: Path) -> ScenarioInfo:
    """Name, robot and description without loading assets (``extends`` is followed)."""
    doc = parse_yaml(path.read_text(encoding="utf-8"), path.name) or {}
    base = doc.get("extends")
    inherited = None
    if isinstance(base, str):
        base_path = path.parent / base if base.endswith((".yaml", ".yml")) else shipped_path(base)
        if base_path is not None and base_path.is_file():
            inherited = _info(base_path)
    robot = doc.get("robot")
    kinds = [k for k in ROBOT_KINDS if isinstance(robot, dict) and k in robot]
    return ScenarioInfo(
        name=str(doc.get("name", path.stem)),
        robot=kinds[0] if kinds else (inherited.robot if inherited else "?"),
        description=str(doc.get("description", inherited.description if inherited else "")),
    )


def list_scenarios() -> list[ScenarioInfo]:
    """Every shipped scenario with its robot and one-line description, by name."""
    return [_info(shipped_folder() / f"{name}.yaml") for name in shipped_names()]
