"""A small fake scene (a table half-space and a box object) and reference-spec builders for the robot tests.

The fake answers the two ``SceneQueries`` calls exactly for spheres and approximates a
cylinder by spheres along its axis (a capsule, slightly larger at the ends); it exists so the
robot models can be tested before and independently of ``hidex.scene.Scene``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from hidex.geometry.pose import inverse_transform_points
from hidex.scenario.model import DDHand, DeltaArray

CYLINDER_SAMPLES = 21


class TableAndBox:
    """Environment: everything below ``table_z``. Object: a box of ``half_extents`` at the object pose."""

    def __init__(self, table_z: float = 0.0, half_extents=(1.0, 1.0, 1.0)):
        self.table_z = float(table_z)
        self.half = np.asarray(half_extents, dtype=float)
        self.object_radius = float(np.linalg.norm(self.half))
        self.calls: list[tuple[str, int, bool]] = []

    def _box_distance(self, object_pose: np.ndarray, centres: np.ndarray) -> np.ndarray:
        local = inverse_transform_points(object_pose, centres)
        outside = np.maximum(np.abs(local) - self.half, 0.0)
        inside = np.minimum(np.max(np.abs(local) - self.half, axis=-1), 0.0)
        return np.linalg.norm(outside, axis=-1) + inside

    def spheres_collide(self, object_pose, centres, radius, check_object=True):
        centres = np.asarray(centres, dtype=float).reshape(-1, 3)
        self.calls.append(("spheres", len(centres), check_object))
        hit = centres[:, 2] - radius < self.table_z
        if check_object:
            hit |= self._box_distance(object_pose, centres) < radius
        return hit

    def cylinders_collide(self, object_pose, centres, axes, radius, length, check_object=True):
        centres = np.asarray(centres, dtype=float).reshape(-1, 3)
        axes = np.asarray(axes, dtype=float).reshape(-1, 3)
        self.calls.append(("cylinders", len(centres), check_object))
        az = np.abs(axes[:, 2])
        lowest = centres[:, 2] - 0.5 * length * az - radius * np.sqrt(np.maximum(0.0, 1.0 - az * az))
        hit = lowest < self.table_z
        if check_object:
            s = np.linspace(-0.5 * length, 0.5 * length, CYLINDER_SAMPLES)
            samples = centres[:, None, :] + s[None, :, None] * axes[:, None, :]
            d = self._box_distance(object_pose, samples.reshape(-1, 3)).reshape(len(centres), -1)
            hit |= (d < radius).any(axis=1)
        return hit


def ddhand_spec_from_setup(folder: Path) -> tuple[DDHand, np.ndarray]:
    """The DDHand spec and object start pose of a reference ddhand task folder."""
    cfg = yaml.safe_load((folder / "setup.yaml").read_text())
    hand = cfg["fixed_ddhand"]
    spec = DDHand(
        hand_pose=np.array(hand["hand_pose"], dtype=float),
        finger_type=hand["finger_type"],
        scale=float(hand["scale"]),
        relocation_distance=float(hand["relocation_distance_to_surface"]),
        calibration_location=np.array(hand["calibration_location"], dtype=float),
        default_locations=np.array([hand["default_locations"]["finger_1"], hand["default_locations"]["finger_2"]]),
    )
    return spec, np.array(cfg["object_start_pose"], dtype=float)


def delta_spec_from_setup(folder: Path) -> DeltaArray:
    cfg = yaml.safe_load((folder / "setup.yaml").read_text())["delta_array"]
    return DeltaArray(
        locations=np.array(list(cfg["locations"].values()), dtype=float),
        finger_radius=float(cfg["finger_radius"]),
        workspace_radius=float(cfg["workspace_radius"]),
        workspace_height=float(cfg["workspace_height"]),
        patch_contact=bool(cfg["patch_contact"]),
    )


def test_fake_scene_answers_spheres_and_cylinders():
    scene = TableAndBox(table_z=0.0, half_extents=(1.0, 1.0, 1.0))
    pose = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0])  # box resting on the table
    hits = scene.spheres_collide(pose, np.array([[3.0, 0.0, 0.5], [3.0, 0.0, 0.2], [1.4, 0.0, 1.0]]), 0.3)
    assert hits.tolist() == [False, True, False]
    assert scene.spheres_collide(pose, np.array([[1.2, 0.0, 1.0]]), 0.3).tolist() == [True]
    assert scene.spheres_collide(pose, np.array([[1.2, 0.0, 1.0]]), 0.3, check_object=False).tolist() == [False]
    y = np.array([[0.0, 1.0, 0.0]])
    assert scene.cylinders_collide(pose, np.array([[3.0, 0.0, 0.25]]), y, 0.2, 2.0).tolist() == [False]
    assert scene.cylinders_collide(pose, np.array([[3.0, 0.0, 0.15]]), y, 0.2, 2.0).tolist() == [True]
    assert scene.cylinders_collide(pose, np.array([[1.1, 0.0, 1.0]]), y, 0.2, 2.0).tolist() == [True]
