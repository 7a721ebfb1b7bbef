"""Shared test fixtures: the project's own test data, and the reference planner's task folders (opt-in).

The default suite reads only what the checkout holds: the shipped scenarios and their YCB
assets (``hidex.scenario.shipped.shipped_assets()``) and ``tests/data``. Tests that compare with
the reference planner's task folders (``setup.yaml``, ``assets/``, saved ``output.csv`` plans) ask
for the ``reference_data`` fixture: they run when ``HIDEX_REFERENCE_DATA=DIR`` names those folders
and are skipped otherwise. Each carries the ``reference_data`` marker (added here), so
``HIDEX_REFERENCE_DATA=DIR python -m pytest -m reference_data`` runs just them.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from hidex.scenario.shipped import shipped_assets

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "tests" / "data"
FOLDERS = DATA / "folders"  # our own task folders in the reference format
YCB_ASSETS = shipped_assets()  # the YCB meshes and point files the shipped scenarios use
REFERENCE_ENV = "HIDEX_REFERENCE_DATA"
REFERENCE_MARKER = "reference_data"
REFERENCE_SKIP = f"reference task folders not given: set {REFERENCE_ENV}=DIR"


@pytest.fixture(scope="session")
def reference_data() -> Path:
    """The reference planner's task folders (``$HIDEX_REFERENCE_DATA``); the test is skipped without it."""
    given = os.environ.get(REFERENCE_ENV)
    if not given:
        pytest.skip(REFERENCE_SKIP)
    folder = Path(given).expanduser().resolve()
    if not (folder / "pick_card" / "setup.yaml").is_file():
        pytest.fail(f"{REFERENCE_ENV}={given}: not the reference task folders (no pick_card/setup.yaml in it)")
    return folder


@pytest.fixture(scope="session")
def ycb_assets() -> Path:
    return YCB_ASSETS


@pytest.hookimpl(tryfirst=True)  # before -m selects by marker
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Mark every test that uses ``reference_data`` (directly or through another fixture)."""
    for item in items:
        if REFERENCE_MARKER in getattr(item, "fixturenames", ()):
            item.add_marker(REFERENCE_MARKER)
