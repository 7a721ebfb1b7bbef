"""Fingertip contact models: one finger contact → the frictional point contacts of the force checks.

A *patch* (docs/algorithm.md §6.4) is three point contacts on a circle of radius r
in the contact's tangent plane at 0°, 120° and 240°, all with the finger's normal; it gives a
fingertip torsional and tilting resistance. The tangent frame is the minimal rotation taking
+z onto the normal (``hidex.geometry.rotation.rotation_to_align_z``), vectorised here because
Level 2 asks for it for every candidate. We use the exact sin 60° (the reference uses 0.865).
"""

from __future__ import annotations

import math

import numpy as np

SIN_60 = math.sqrt(3.0) / 2.0
# Directions of the three patch points in the contact frame's x–y plane (0°, 120°, 240°).
PATCH_DIRECTIONS = np.array([[1.0, 0.0], [-0.5, SIN_60], [-0.5, -SIN_60]])
ANTIPODAL = 1e-6  # |n_xy| below this: n is ±z (same threshold as rotation_to_align_z)


def tangent_frames(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First two columns (m, 3) each of the minimal rotation taking +z onto each unit normal (m, 3).

    Closed form of Rodrigues' formula for the axis e_z × n, with 1/(1 + n_z) written as
    (1 − n_z)/(n_x² + n_y²) on the lower half so it stays accurate next to −z; for n = −z
    it is the 180° turn about y, matching ``rotation_to_align_z``.
    """
    n = np.asarray(normals, dtype=float)
    nx, ny, nz = n[:, 0], n[:, 1], n[:, 2]
    sideways2 = nx * nx + ny * ny
    flipped = (sideways2 < ANTIPODAL**2) & (nz < 0.0)
    one_plus_nz = np.where(nz >= 0.0, 1.0 + nz, sideways2 / np.maximum(1.0 - nz, 1.0))
    k = 1.0 / np.where(flipped, 1.0, one_plus_nz)
    t1 = np.stack((1.0 - nx * nx * k, -nx * ny * k, -nx), axis=1)
    t2 = np.stack((-nx * ny * k, 1.0 - ny * ny * k, -ny), axis=1)
    if flipped.any():
        t1[flipped] = (-1.0, 0.0, 0.0)
        t2[flipped] = (0.0, 1.0, 0.0)
    return t1, t2


def patch_points(points: np.ndarray, normals: np.ndarray, radius: float) -> np.ndarray:
    """The three patch points of each contact: (m, 3) centres → (3m, 3), grouped per contact."""
    t1, t2 = tangent_frames(normals)
    offsets = (
        PATCH_DIRECTIONS[None, :, 0, None] * t1[:, None, :] + PATCH_DIRECTIONS[None, :, 1, None] * t2[:, None, :]
    )
    return (np.asarray(points, dtype=float)[:, None, :] + radius * offsets).reshape(-1, 3)


def expand_contacts(
    points: np.ndarray, normals: np.ndarray, fingers: np.ndarray, patch_radius: float | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Point contacts (points, normals, finger index) of finger contacts; ``None`` radius = point model."""
    if patch_radius is None:
        return np.array(points, dtype=float), np.array(normals, dtype=float), np.asarray(fingers, dtype=int)
    return (
        patch_points(points, normals, patch_radius),
        np.repeat(np.asarray(normals, dtype=float), 3, axis=0),
        np.repeat(np.asarray(fingers, dtype=int), 3),
    )
