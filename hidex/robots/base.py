"""The one robot interface the planner and the execution stack share.

In the spirit of OMPL's state-validity checker: the planner asks a robot model whether
a finger assignment is reachable, collision-free and relocatable, and which point
contacts it makes; the execution stack asks the same model for joint targets. What the
planner accepts is therefore exactly what the hardware is asked to do.

Conventions
- A *finger assignment* is two arrays of shape (n_fingers, 3), object frame: contact
  points and inward unit normals. A free finger has a NaN point and a zero normal.
- Planner-side methods work in scenario units (``Scenario.units``); execution-side
  methods (``inverse_kinematics``, ``forward_kinematics``) work in SI: metres, radians.
- A fingertip's *reference point* is the point the robot drives: for sphere fingertips
  the sphere centre (contact point pushed out by the radius along the outward normal),
  for the DDHand the rod contact point, for the delta array the fingertip sphere centre.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


@dataclass(frozen=True)
class Feasibility:
    """Yes/no with the reason, so a rejected assignment can be explained to a user."""

    ok: bool
    reason: str = ""

    def __bool__(self) -> bool:
        return self.ok


FEASIBLE = Feasibility(True)


@dataclass(frozen=True)
class IKResult:
    """Joint solutions for a batch of samples; ``ok[i]`` False means sample i has no valid solution."""

    joints: np.ndarray  # (T, n_joints), radians or metres per joint; undefined where not ok
    ok: np.ndarray  # (T,) bool
    reasons: tuple[str, ...]  # one per sample, "" where ok


class SceneQueries(Protocol):
    """Collision queries a robot model needs from the scene (implemented by ``hidex.scene.Scene``).

    Positions are world frame, scenario units. ``object_pose`` places the object; pass
    ``check_object=False`` to test against the environment only.
    """

    object_radius: float  # the object's bounding radius about its frame origin

    def spheres_collide(
        self, object_pose: np.ndarray, centres: np.ndarray, radius: float, check_object: bool = True
    ) -> np.ndarray:  # (N,) bool
        ...

    def cylinders_collide(
        self,
        object_pose: np.ndarray,
        centres: np.ndarray,
        axes: np.ndarray,
        radius: float,
        length: float,
        check_object: bool = True,
    ) -> np.ndarray:  # (N,) bool
        ...


class RobotModel(Protocol):
    kind: str  # "free_spheres", "ddhand", "delta_array"
    finger_count: int
    # Whether ``point_contacts`` depends on the object's orientation (the DDHand's rod axis does;
    # sphere patches lie in the surface's tangent plane and do not), so callers can cache them.
    contacts_depend_on_orientation: bool
    # How far (scenario units) the fingertip overlaps the object when its reference point is driven
    # onto a contact: 0 for spheres (the centre sits r outside), r_tip for the DDHand (the reference
    # IK drives the rod's axis onto the contact point). Execution backs a held finger off by it.
    contact_overlap: float
    # The fingertip's radius (scenario units): the DDHand's rod, the spheres. A contact nearer a
    # face's edge than this has the fingertip hanging over the edge.
    fingertip_radius: float
    # World normal of the plane the robot can move an object in (the DDHand's fingers move in its
    # x–z plane and cannot hold a motion out of it), None when it can move it in 3-D. The planner
    # keeps object motions in that plane.
    motion_plane_normal: np.ndarray | None

    # ---- planner side (scenario units, object-frame assignments) ----
    def fingertip_positions(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """World reference points (n_fingers, 3) of an assignment; NaN rows for free fingers."""
        ...

    def kinematic_feasibility(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray) -> Feasibility:
        ...

    def kinematic_feasibility_many(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """Batched ``kinematic_feasibility`` without reasons: assignments (B, n_fingers, 3) → (B,) bool."""
        ...

    def kinematic_ok(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray) -> bool:
        """``kinematic_feasibility`` of one assignment as a bool: the planner asks it for every finger
        set, so a model may answer faster without the reason (``RobotBase``: the reasoned answer)."""
        ...

    def collision_feasibility(
        self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray, scene: SceneQueries
    ) -> Feasibility:
        """Robot bodies against the environment and the object (the reference skips the object)."""
        ...

    def collision_feasibility_many(
        self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray, scene: SceneQueries
    ) -> np.ndarray:
        """Batched ``collision_feasibility`` without reasons, one scene query: (B, n_fingers, 3) → (B,) bool."""
        ...

    def point_contacts(
        self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Frictional point contacts of the assignment for the force checks.

        Returns object-frame points (m, 3), inward normals (m, 3) and the finger index of each (m,).
        """
        ...

    def contact_key(self, pose: np.ndarray) -> bytes:
        """Bytes that, with the points, determine ``point_contacts`` at ``pose``, so the planner can
        cache them across poses that share them (the DDHand's rod axis, the same at every pose of a
        planar motion). Asked only where ``contacts_depend_on_orientation`` (``RobotBase``: the
        orientation)."""
        ...

    def points_in_workspace(
        self, pose: np.ndarray, surface_points: np.ndarray, finger: int, surface_normals: np.ndarray | None = None
    ) -> np.ndarray:
        """Indices of object-frame ``surface_points`` finger ``finger`` can reach at ``pose``.

        Models whose driven point is offset from the contact (the delta array's sphere centre)
        need the inward ``surface_normals`` and raise without them.
        """
        ...

    def relocation_path(
        self,
        pose: np.ndarray,
        finger: int,
        start: tuple[np.ndarray, np.ndarray] | None,
        end: tuple[np.ndarray, np.ndarray] | None,
        scene: SceneQueries,
        free_position: np.ndarray | None = None,
    ) -> np.ndarray | None:
        """World reference-point waypoints (K, 3) moving ``finger`` from contact ``start`` to ``end``.

        ``start``/``end`` are object-frame (point, inward normal), or None for a free finger:
        ``end`` None releases the contact (the finger backs off and is held there; a delta
        fingertip also retracts); ``start`` None brings the finger from ``free_position``
        (world reference point; by default the model's own free position: the DDHand's park
        point, the delta's retracted point under the target, the free sphere's approach point).
        The first waypoint is where the finger already is. Returns None when no feasible path exists.
        """
        ...

    def free_finger_collides(self, pose: np.ndarray, finger: int, positions: np.ndarray,
                             scene: SceneQueries) -> np.ndarray:
        """(k,) bool: finger ``finger`` off the object, its reference point at world ``positions``
        (k, 3), hits the environment or the object at ``pose`` (with ``FREE_CLEARANCE`` to spare)."""
        ...

    def park_positions(self) -> np.ndarray | None:
        """World reference points (n_fingers, 3) where fingers that never touched the object wait;
        None for a robot without parks (free spheres: ``RobotBase``)."""
        ...

    # ---- execution side (SI units) ----
    joint_names: tuple[str, ...]

    def joint_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper position limits per joint (SI)."""
        ...

    def inverse_kinematics(self, fingertips: np.ndarray) -> IKResult:
        """Joint targets for world fingertip reference points (T, n_fingers, 3) in metres, vectorised."""
        ...

    def forward_kinematics(self, joints: np.ndarray) -> np.ndarray:
        """World fingertip reference points (T, n_fingers, 3) in metres for joints (T, n_joints)."""
        ...


class RobotBase:
    """The defaults of ``RobotModel``'s methods that not every robot needs its own answer to; every
    model derives from it, so the planner calls the protocol's methods without asking which exist."""

    def kinematic_ok(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray) -> bool:
        return bool(self.kinematic_feasibility(pose, points, normals))

    def contact_key(self, pose: np.ndarray) -> bytes:
        return pose[3:].tobytes()

    def park_positions(self) -> np.ndarray | None:
        return None
