"""Regenerate the ``assets/`` of these test task folders (points CSV files, one small STL).

The folders are task folders in the reference planner's format (``setup.yaml`` + ``assets/``),
written for the loader tests (``tests/test_scenario_reference.py`` and others); their numbers are
our own. Point files hold ``x,y,z,nx,ny,nz`` rows on a unit shape (the loader scales them by the
object's size), normals pointing into the object unless the folder negates them::

    .venv/bin/python tests/data/folders/make_assets.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

HERE = Path(__file__).parent


def write_points(path: Path, rows, header: str, extra: str = "") -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = [f"# {header}"] + [",".join(f"{v:.10g}" for v in row) for row in rows]
    path.write_text("\n".join(lines) + "\n" + extra)


def cube_grid(per_side: int) -> np.ndarray:
    """A per_side × per_side grid on every face of the unit cube (half length 0.5), inward normals."""
    s = (np.arange(per_side) + 0.5) / per_side - 0.5
    u, v = (a.ravel() for a in np.meshgrid(s, s))
    rows = []
    for axis in range(3):
        for side in (-0.5, 0.5):
            p = np.zeros((len(u), 3))
            p[:, axis] = side
            p[:, [i for i in range(3) if i != axis]] = np.stack((u, v), axis=1)
            n = np.zeros_like(p)
            n[:, axis] = -np.sign(side)
            rows.append(np.hstack((p, n)))
    return np.vstack(rows)


def xz_outline(per_side: int) -> np.ndarray:
    """Points around the unit square's outline in the x–z plane (y = 0), inward normals."""
    s = (np.arange(per_side) + 0.5) / per_side - 0.5
    rows = []
    for x in (-0.5, 0.5):
        rows += [[x, 0, z, -np.sign(x), 0, 0] for z in s]
    for z in (-0.5, 0.5):
        rows += [[x, 0, z, 0, 0, -np.sign(z)] for x in s]
    return np.array(rows)


def xy_sides(per_side: int) -> np.ndarray:
    """Points on the four side faces of the unit cube at z = 0, inward normals."""
    s = (np.arange(per_side) + 0.5) / per_side - 0.5
    rows = []
    for x in (-0.5, 0.5):
        rows += [[x, y, 0, -np.sign(x), 0, 0] for y in s]
    for y in (-0.5, 0.5):
        rows += [[x, y, 0, 0, -np.sign(y), 0] for x in s]
    return np.array(rows)


def prism() -> trimesh.Trimesh:
    """A hexagonal prism, circumradius 1, height 2, centred, axis z (20 triangles)."""
    return trimesh.creation.cylinder(radius=1.0, height=2.0, sections=6)


def prism_points(mesh: trimesh.Trimesh) -> np.ndarray:
    """Points on the prism's six side faces (three heights each) and its caps, OUTWARD normals."""
    apothem = np.cos(np.pi / 6)
    rows = []
    for k in range(6):
        # trimesh's cylinder puts vertices at angles 2πk/6; face k's centre lies halfway between
        angle = 2 * np.pi * (k + 0.5) / 6
        n = np.array([np.cos(angle), np.sin(angle), 0.0])
        for z in (-0.5, 0.0, 0.5):
            rows.append([*(apothem * n[:2]), z, *n])
    for z in (-1.0, 1.0):
        rows += [[x, y, z, 0, 0, np.sign(z)] for x, y in ((0, 0), (0.4, 0), (-0.2, 0.3), (-0.2, -0.3))]
    rows = np.array(rows)
    _, distance, _ = trimesh.proximity.closest_point(mesh, rows[:, :3])
    assert distance.max() < 1e-9, distance.max()  # on the mesh
    return rows


def well_points() -> np.ndarray:
    """Side-face points of the unit cube at two heights near the top, and one point ABOVE the top
    face (the reference takes file points as they are; the loader moves it onto the surface)."""
    rows = []
    for z in (0.3, 0.4):
        rows += [[0, 0.5, z, 0, -1, 0], [0, -0.5, z, 0, 1, 0], [0.5, 0, z, -1, 0, 0], [-0.5, 0, z, 1, 0, 0]]
    rows.append([0, 0, 1, 0, 0, -1])
    return np.array(rows, dtype=float)


def main() -> None:
    write_points(HERE / "card" / "assets" / "edge_points.csv",
                 [[0.3, 0, 0.5, 0, 0, -1], [0.3, 0, -0.5, 0, 0, 1], [0.45, 0, 0.5, 0, 0, -1], [0.45, 0, -0.5, 0, 0, 1]],
                 "four contacts near the +x edge of the unit cube, top and bottom faces",
                 extra="0.45,0,0.5\n")  # a malformed row: the reference's loader skips it, so does ours
    write_points(HERE / "shelf" / "assets" / "face_centres.csv", cube_grid(1), "the unit cube's six face centres")
    write_points(HERE / "cube" / "assets" / "cube_grid.csv", cube_grid(5), "a 5 x 5 grid on each face of the unit cube")
    for folder in ("ddhand_lift", "ddhand_peg"):
        write_points(HERE / folder / "assets" / "outline.csv", xz_outline(6),
                     "six points along each edge of the unit square in the x-z plane")
    write_points(HERE / "delta_push" / "assets" / "sides.csv", xy_sides(5),
                 "five points along each side face of the unit cube at z = 0")
    write_points(HERE / "well" / "assets" / "well_points.csv", well_points(),
                 "side points near the top of the unit cube, and one point above its top face")
    mesh = prism()
    (HERE / "prism" / "assets").mkdir(parents=True, exist_ok=True)
    mesh.export(HERE / "prism" / "assets" / "prism.stl", file_type="stl_ascii")
    write_points(HERE / "prism" / "assets" / "prism.csv", prism_points(mesh),
                 "points on the hexagonal prism's faces, OUTWARD normals (setup.yaml negates them)")


if __name__ == "__main__":
    main()
