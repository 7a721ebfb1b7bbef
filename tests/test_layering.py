"""The layering of the packages (README, Layout; docs/architecture.md) holds: a package imports only
from the layers below it, so no two packages import each other, directly or round about.

An AST walk over every module of the four source folders: each ``import hidex.X`` /
``from hidex.X import …`` is an edge from the importing package to package ``hidex.X`` (the
top-level folders ``hardware/``, ``sim/``, ``calibration/`` are ``hidex.hardware`` … ). Imports at
module level must go down (or stay inside the package). An import inside a function must too,
except the few listed in ``UPWARD``, each with the reason it may look up.
"""

import ast
from collections import defaultdict
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
FOLDERS = {"hidex": "hidex", "hidex.hardware": "hardware", "hidex.sim": "sim", "hidex.calibration": "calibration"}

# Lowest first. A package may import any package of a lower layer; those on one line may not import
# each other. The base modules (errors, files, units, tolerances, progress) import nothing of HiDex's.
LAYERS: list[tuple[str, ...]] = [
    ("hidex.errors", "hidex.files", "hidex.units", "hidex.tolerances", "hidex.progress"),
    ("hidex.geometry",),
    ("hidex.scenario",),  # the frozen scenario model, its loading and unit conversion
    ("hidex.plan",),  # the plan file (names its scenario, its units)
    ("hidex.contact",),  # contact sets, frames and modes
    ("hidex.scene",),  # collision queries that answer with contact sets
    ("hidex.robots",),  # robot models, built from the scenario's robot spec, queried against the scene
    ("hidex.mechanics",),  # forces, projection, integration
    ("hidex.search",),  # the three-level search, the plan verifier
    ("hidex.hardware",),  # plan → joints → wire, drivers, executor, rig files
    ("hidex.sim",),  # peers that speak the drivers' protocols, the pybullet world
    ("hidex.calibration",),  # procedures through the drivers, mock rigs on the sim's peers
    ("hidex.bench",),  # the paper's experiments
    ("hidex.cli",),  # the command lines
    ("hidex",),  # the package's own __init__
]
RANK = {package: rank for rank, layer in enumerate(LAYERS) for package in layer}

# Imports inside a function that reach up a layer, on purpose.
UPWARD = {
    ("hidex/scenario/checks.py", "hidex.scene"): "the loader's start checks ask the planner's own contact queries",
    ("hidex/scenario/checks.py", "hidex.contact"): "… its contact modes",
    ("hidex/scenario/checks.py", "hidex.robots"): "… its robot models",
    ("hidex/scenario/checks.py", "hidex.search"): "… and its Task (whether anything can hold the object at the start)",
    ("hidex/scenario/reference.py", "hidex.scene"): "a reference contact file's points off a primitive move onto it "
                                                    "by the scene's own signed distance",
}


def package_of(module: str) -> str | None:
    parts = module.split(".")
    if parts[0] != "hidex":
        return None
    return "hidex" if len(parts) == 1 else f"hidex.{parts[1]}"


def source_package(prefix: str, folder: Path, path: Path) -> str:
    if prefix != "hidex":
        return prefix
    parts = path.relative_to(folder).with_suffix("").parts
    return "hidex" if parts == ("__init__",) else f"hidex.{parts[0]}"


def imports() -> list[tuple[str, str, str, int, bool]]:
    """(file, from package, to package, line, at module level) for every import of another package."""
    out = []
    for prefix, name in FOLDERS.items():
        folder = REPO / name
        for path in sorted(folder.rglob("*.py")):
            src = source_package(prefix, folder, path)
            tree = ast.parse(path.read_text(), str(path))
            top = {id(node) for node in tree.body}
            for node in ast.walk(tree):
                if isinstance(node, ast.Import):
                    targets = [alias.name for alias in node.names]
                elif isinstance(node, ast.ImportFrom):
                    assert node.level == 0, f"{path}:{node.lineno}: relative import"
                    targets = [node.module or ""]
                else:
                    continue
                for target in targets:
                    dst = package_of(target)
                    if dst is not None and dst != src:
                        out.append((str(path.relative_to(REPO)), src, dst, node.lineno, id(node) in top))
    return out


def test_every_package_has_a_layer():
    found = {src for _, src, _, _, _ in imports()} | {dst for _, _, dst, _, _ in imports()}
    assert found <= set(RANK), f"packages missing from LAYERS: {sorted(found - set(RANK))}"


def test_packages_import_only_from_the_layers_below():
    wrong = [f"{file}:{line}: {src} imports {dst} ({'module level' if top else 'in a function'})"
             for file, src, dst, line, top in imports()
             if RANK[dst] >= RANK[src] and (top or (file, dst) not in UPWARD)]
    assert not wrong, "\n".join(wrong)


def test_no_two_packages_import_each_other():
    """Implied by the layers; checked on its own so a cycle is named as one."""
    edges = defaultdict(set)
    for file, src, dst, _, top in imports():
        if top:
            edges[src].add(dst)

    def reaches(a: str, b: str) -> bool:
        seen, todo = set(), [a]
        while todo:
            for nxt in edges.get(todo.pop(), ()):
                if nxt == b:
                    return True
                if nxt not in seen:
                    seen.add(nxt)
                    todo.append(nxt)
        return False

    cycles = sorted(f"{a} ↔ {b}" for a in list(edges) for b in edges[a] if reaches(b, a))
    assert not cycles, cycles


def test_the_allowed_upward_imports_are_still_there():
    """An exception no longer needed is removed from ``UPWARD``."""
    used = {(file, dst) for file, src, dst, _, top in imports() if not top and RANK[dst] >= RANK[src]}
    assert set(UPWARD) <= used, sorted(set(UPWARD) - used)
