"""Shared test fixtures: where the reference data lives (read in place, never copied)."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
REFERENCE_DATA = SHARED / "reference-data" / "data"
YCB_ASSETS = REFERENCE_DATA / "inhand" / "assets"


@pytest.fixture(scope="session")
def reference_data() -> Path:
    """The reference tasks' data folder (../shared/reference-data/data next to the clone)."""
    if not REFERENCE_DATA.is_dir():
        pytest.fail(f"reference data not found at {REFERENCE_DATA}; the tests read it in place")
    return REFERENCE_DATA


@pytest.fixture(scope="session")
def ycb_assets(reference_data: Path) -> Path:
    return YCB_ASSETS
