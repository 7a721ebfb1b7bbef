"""A plain (non-editable) install carries every sub-package and the shipped scenarios, and works.

The suite runs from the checkout, whose ``hidex/`` folder would shadow an installed copy, so
this builds the wheel ``pip install .`` would install and checks what is inside; the slow tests
install it into a fresh environment and run the commands from another folder.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tomllib
import zipfile
from dataclasses import dataclass
from pathlib import Path

import pytest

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


# ---- a plain install, used from another folder ----------------------------------------------------
#
# The wheel is built from a clean copy of the checkout (no stale build/ folder can slip files in),
# installed with pip (not editable) into a fresh virtual environment, and its commands are run
# from an empty temporary folder, so nothing of the checkout is on the path. Its dependencies
# are this interpreter's: the new environment reads this one's site-packages through a .pth
# file, after its own (``venv --system-site-packages`` would give the base interpreter's, not
# this environment's); .pth files in that folder are not run, so an editable install of HiDex
# there stays invisible, and the tests check that hidex is the installed copy.

COPY_IGNORE = shutil.ignore_patterns(".git", ".venv", ".ci-venv", "build", "dist", "*.egg-info", "__pycache__",
                                     ".pytest_cache", ".hypothesis", "runs", "out")


@dataclass(frozen=True)
class PlainInstall:
    wheel: Path
    bin: Path
    site_packages: Path
    work: Path  # an empty folder outside the checkout to run the commands from

    def run(self, command: str, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
        env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "HIDEX_ASSETS", "VIRTUAL_ENV")}
        env["PATH"] = f"{self.bin}{os.pathsep}{env.get('PATH', '')}"
        return subprocess.run([str(self.bin / command), *args], cwd=self.work, env=env, capture_output=True,
                              text=True, timeout=timeout)


@pytest.fixture(scope="module")
def plain_install(tmp_path_factory) -> PlainInstall:
    root = tmp_path_factory.mktemp("plain-install")
    source = root / "source"
    shutil.copytree(REPO, source, ignore=COPY_IGNORE)
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--no-build-isolation", "-w",
                    str(root / "dist"), str(source)], check=True, timeout=300, capture_output=True)
    (wheel,) = (root / "dist").glob("hidex-*.whl")
    venv = root / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300, capture_output=True)
    python = venv / ("Scripts" if os.name == "nt" else "bin") / "python"
    subprocess.run([str(python), "-m", "pip", "install", "--quiet", "--no-deps", "--no-index", str(wheel)],
                   check=True, timeout=300, capture_output=True)
    site_packages = Path(subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                                        check=True, capture_output=True, text=True).stdout.strip())
    ours = {sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}
    (site_packages / "zz_dependencies.pth").write_text("".join(f"{p}\n" for p in sorted(ours)))
    work = root / "work"
    work.mkdir()
    return PlainInstall(wheel, python.parent, site_packages, work)


@pytest.mark.slow
def test_the_plain_install_imports_hidex_from_its_site_packages(plain_install):
    probe = ("import json, hidex, hidex.hardware, hidex.sim, hidex.calibration, hidex.scenarios\n"
             "from hidex.scenario.shipped import shipped_assets\n"
             "print(json.dumps([hidex.__file__, hidex.hardware.__file__, hidex.sim.__file__,\n"
             "                  hidex.calibration.__file__, hidex.scenarios.__file__, str(shipped_assets())]))")
    run = plain_install.run("python", "-c", probe)
    assert run.returncode == 0, run.stderr
    for where in json.loads(run.stdout):
        assert Path(where).is_relative_to(plain_install.site_packages / "hidex"), where
        assert not Path(where).resolve().is_relative_to(REPO), where
    print(f"wheel {plain_install.wheel.name}: {plain_install.wheel.stat().st_size / 1e6:.2f} MB")


@pytest.mark.slow
def test_hidex_plan_from_a_plain_install(plain_install):
    run = plain_install.run("hidex-plan", "inhand_4_mug", "--seed", "0", "--time-limit", "30", "--out", "mug.json")
    assert run.returncode == 0, run.stderr
    assert "inhand_4_mug: solved" in run.stdout
    verify = plain_install.run("hidex-plan", "--verify", "mug.json")
    assert verify.returncode == 0 and verify.stdout.startswith("valid: mug.json"), verify.stderr


@pytest.mark.slow
def test_hidex_bench_from_a_plain_install(plain_install):
    run = plain_install.run("hidex-bench", "table2", "--runs", "1", "--objects", "inhand_4_mug", "--workers", "1",
                            "--out", "bench")
    assert run.returncode == 0, run.stderr
    assert (plain_install.work / "bench" / "table2.csv").is_file()
    rows = json.loads((plain_install.work / "bench" / "table2.json").read_text())
    assert "inhand_4_mug" in json.dumps(rows)


@pytest.mark.slow
def test_hidex_run_from_a_plain_install(plain_install):
    run = plain_install.run("hidex-run", "--robot", "ddhand", "occluded_grasp", "--json")
    assert run.returncode == 0, run.stderr
    report = json.loads(run.stdout)
    assert report["fault"] is None and report["deadline_misses"] == 0 and report["samples_played"] > 0
    assert list((plain_install.work / "runs").glob("ddhand-occluded_grasp-*.mcap"))  # the log, where the user stands
