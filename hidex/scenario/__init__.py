"""Scenarios: load one by shipped name, YAML file or reference task folder; list the shipped ones."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from hidex.errors import ScenarioError
from hidex.files import UnreadableFile, kind_of
from hidex.scenario.fields import suggestion
from hidex.scenario.loader import load_yaml
from hidex.scenario.model import Scenario
from hidex.scenario.reference import SETUP_FILE, load_folder
from hidex.scenario.shipped import ScenarioInfo, list_scenarios, shipped_names, shipped_path

__all__ = ["Scenario", "ScenarioInfo", "list_scenarios", "load"]


def load(spec: str | Path, assets: Path | None = None, overrides: Mapping[str, Any] | None = None) -> Scenario:
    """The scenario named by ``spec``: an existing path first, else a shipped name.

    A folder (or a file called ``setup.yaml``) is a reference task folder; any other
    file is our format. ``assets`` resolves ``${assets}`` in paths (else the
    ``HIDEX_ASSETS`` environment variable). ``overrides`` sets dotted fields before
    validation, e.g. ``{"planner.seed": 3, "planner.mcts.max_time": 10}``; they are not
    part of ``content_hash``, which covers the files only.
    """
    path = Path(spec).expanduser()
    if assets is not None:
        assets = Path(assets).expanduser()
    try:
        kind = kind_of(path)
    except UnreadableFile as exc:
        raise ScenarioError(_short(str(spec)), "", str(exc)) from None
    if kind == "folder":
        return load_folder(path, assets, overrides)
    if kind != "missing":  # a FIFO or device: refused when read
        if path.name == SETUP_FILE:
            return load_folder(path.parent, assets, overrides)
        return load_yaml(path, str(spec), assets, overrides)
    if str(spec) in shipped_names():
        shipped = shipped_path(str(spec))
        return load_yaml(shipped, shipped.name, assets, overrides)
    raise ScenarioError(
        _short(str(spec)), "", f"no such file, folder or shipped scenario; {suggestion(str(spec), shipped_names())}"
    )


def _short(text: str) -> str:
    """A name as errors print it: at most 200 characters."""
    return text if len(text) <= 200 else text[:197] + "..."
