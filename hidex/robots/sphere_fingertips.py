"""Sphere fingertips, shared by the free-sphere robot and the delta array.

Convention (kept identical for the planner and execution): the fingertip sphere of radius r
sits *outside* the object, tangent to it at the contact point, so its centre — the point the
robot drives — is p + r·(outward normal) = p − r·n with n the inward normal. (The reference
centres the sphere on the contact point itself, docs/robots.md.) The sphere is collided with
the environment and the object; it is queried with a radius shrunk by ``TOUCH_TOLERANCE`` so
the intended touch at p is not a collision.
"""

from __future__ import annotations

import numpy as np

from hidex.robots.assignment import TOUCH_TOLERANCE, active_fingers, as_batch, pose_frame
from hidex.robots.base import FEASIBLE, Feasibility, RobotBase, SceneQueries
from hidex.robots.contact_patches import expand_contacts
from hidex.robots.paths import FREE_CLEARANCE, LIFT_FRACTIONS


class SphereFingertips:
    """Geometry, collision and contact model of n sphere fingertips of one radius."""

    def __init__(self, count: int, radius: float, patch_contact: bool, centred: bool = False):
        """``centred``: the reference's clearance model — the sphere is centred on the contact point
        (overlapping the object by construction) and collided with the environment only."""
        self.count = count
        self.radius = float(radius)
        self.patch_radius = self.radius if patch_contact else None
        self._query_radius = self.radius * (1.0 - TOUCH_TOLERANCE)
        self.offset = 0.0 if centred else self.radius
        self.checks_object = not centred

    def centres(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """World sphere centres (…, n, 3) of an assignment; NaN rows for free fingers."""
        active = active_fingers(points, normals)
        R, t = pose_frame(pose)
        # Free rows are NaN in the output whatever they hold; zeroing them (not nan_to_num, 3× dearer)
        # leaves every active row's arithmetic as it was.
        on = active[..., None]
        centres = (np.where(on, points, 0.0) - self.offset * np.where(on, normals, 0.0)) @ R.T + t
        return np.where(on, centres, np.nan)

    def collide(self, scene: SceneQueries, pose: np.ndarray, centres: np.ndarray, check_object: bool = True) -> np.ndarray:
        """(k,) bool: which world sphere centres (k, 3) hit the environment (and the object)."""
        if len(centres) == 0:
            return np.zeros(0, dtype=bool)
        check_object = check_object and self.checks_object
        return np.asarray(scene.spheres_collide(pose, centres, self._query_radius, check_object), dtype=bool)

    def free_collide(self, scene: SceneQueries, pose: np.ndarray, centres: np.ndarray) -> np.ndarray:
        """(k,) bool: spheres off the object at world ``centres`` (k, 3) within ``FREE_CLEARANCE`` of anything."""
        centres = np.asarray(centres, dtype=float).reshape(-1, 3)
        if len(centres) == 0:
            return np.zeros(0, dtype=bool)
        radius = self.radius * (1.0 + FREE_CLEARANCE)
        return np.asarray(scene.spheres_collide(pose, centres, radius, self.checks_object), dtype=bool)

    def collision_feasibility(
        self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray, scene: SceneQueries
    ) -> Feasibility:
        centres = self.centres(pose, points, normals)
        active = np.flatnonzero(np.isfinite(centres[:, 0]))
        hits = self.collide(scene, pose, centres[active])
        if not hits.any():
            return FEASIBLE
        k = int(np.argmax(hits))
        what = "the environment" if self.collide(scene, pose, centres[active[k : k + 1]], False)[0] else "the object"
        return Feasibility(False, f"finger {active[k] + 1}: fingertip sphere collides with {what}")

    def collision_feasibility_many(
        self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray, scene: SceneQueries
    ) -> np.ndarray:
        """(B,) bool for a batch (B, n, 3): every active sphere of the batch in one scene query."""
        points, normals = as_batch(points, normals, self.count)
        centres = self.centres(pose, points, normals)
        active = np.isfinite(centres[..., 0])
        ok = np.ones(len(points), dtype=bool)
        hits = self.collide(scene, pose, centres[active])
        ok[np.nonzero(active)[0][hits]] = False
        return ok

    def point_contacts(self, points: np.ndarray, normals: np.ndarray):
        """Point or 3-point patch contacts (radius r) of the active fingers, object frame."""
        active = np.flatnonzero(active_fingers(points, normals))
        return expand_contacts(points[active], normals[active], active, self.patch_radius)

    def lift_off(
        self, pose: np.ndarray, start: tuple[np.ndarray, np.ndarray], distance: float, allowed, scene: SceneQueries
    ) -> np.ndarray | None:
        """[centre, backed-off centre] in the world: the longest back-off (≤ ``distance``) that is
        collision-free and passes ``allowed`` (world centres (k, 3) → (k,) bool); None if none does."""
        p, n = (np.asarray(v, dtype=float) for v in start)
        R, t = pose_frame(pose)
        outward = -(R @ n)
        centre = R @ (p - self.offset * n) + t
        backed = centre + (distance * LIFT_FRACTIONS)[:, None] * outward
        clear = allowed(backed) & ~self.collide(scene, pose, backed)
        if not clear.any():
            return None
        return np.stack((centre, backed[int(np.argmax(clear))]))


class SphereFingertipRobot(RobotBase):
    """The planner answers shared by robots whose fingertips are spheres (free spheres, delta array)."""

    contacts_depend_on_orientation = False  # patches lie in the contact's tangent plane
    contact_overlap = 0.0  # the sphere centre sits r outside the contact: tangent when driven there
    motion_plane_normal = None  # spheres move objects in 3-D

    tips: SphereFingertips

    @property
    def fingertip_radius(self) -> float:
        return self.tips.radius

    def fingertip_positions(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        return self.tips.centres(pose, points, normals)

    def collision_feasibility(self, pose, points, normals, scene: SceneQueries) -> Feasibility:
        return self.tips.collision_feasibility(pose, points, normals, scene)

    def collision_feasibility_many(self, pose, points, normals, scene: SceneQueries) -> np.ndarray:
        return self.tips.collision_feasibility_many(pose, points, normals, scene)

    def point_contacts(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray):
        return self.tips.point_contacts(points, normals)

    def free_finger_collides(self, pose: np.ndarray, finger: int, positions: np.ndarray, scene: SceneQueries) -> np.ndarray:
        """(k,) bool: the sphere of a finger off the object, centred at world ``positions``, hits something."""
        return self.tips.free_collide(scene, pose, positions)
