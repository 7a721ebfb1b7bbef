"""A plain (non-editable) install carries every sub-package and the shipped scenarios.

The suite runs from the checkout, whose ``hidex/`` folder would shadow an installed copy, so
this builds the wheel ``pip install .`` would install and checks what is inside.
"""

from __future__ import annotations

import subprocess
import sys
import tomllib
import zipfile

from tests.conftest import REPO


def test_the_wheel_holds_every_package_and_the_shipped_scenarios(tmp_path):
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--no-build-isolation", "-w", str(tmp_path),
         str(REPO)],
        check=True, timeout=300, capture_output=True,
    )
    (wheel,) = tmp_path.glob("hidex-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    packages = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]
    for package in packages:
        assert package.replace(".", "/") + "/__init__.py" in names, package
    for scenario in (REPO / "scenarios").glob("*.yaml"):
        assert f"hidex/scenarios/{scenario.name}" in names
    assert any(n.startswith("hidex/scenarios/assets/") for n in names)
    entry_points = next(n for n in names if n.endswith("entry_points.txt"))
    text = zipfile.ZipFile(wheel).read(entry_points).decode()
    assert "hidex-run" in text and "hidex-plan" in text


def test_every_source_package_is_listed():
    """A folder with an __init__.py that pyproject does not list would silently miss from `pip install .`."""
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(config["packages"])
    roots = {v: k for k, v in config["package-dir"].items()}
    found = set()
    for folder, package in roots.items():
        for init in (REPO / folder).rglob("__init__.py"):
            rel = init.parent.relative_to(REPO / folder)
            found.add(".".join([package, *rel.parts]) if rel.parts else package)
    assert found <= listed, found - listed
