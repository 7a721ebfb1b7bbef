"""Free sphere fingertips (docs/robots.md): N independent fingertips with optional workspace boxes.

Workspace. As in the reference, a finger's optional box [xmin, xmax, ymin, ymax, zmin, zmax]
(world, bounds inclusive) constrains its *contact point*, not the sphere centre.

Execution. A free fingertip is driven by three prismatic joints (x, y, z of its sphere centre
in the world, metres), so the IK is the identity. The joint limits are the workspace box
grown by the radius on every side (where a centre can be when its contact point is in the
box); a finger without a box is unbounded.
"""

from __future__ import annotations

import numpy as np

from hidex.geometry.pose import transform_points
from hidex.robots.assignment import BOUNDARY_TOLERANCE, active_fingers, as_batch, pose_frame
from hidex.robots.base import FEASIBLE, Feasibility, IKResult, SceneQueries
from hidex.robots.paths import LIFT_FRACTIONS, polylines
from hidex.robots.sphere_fingertips import SphereFingertipRobot, SphereFingertips
from hidex.scenario.model import FreeSpheres

AXES = "xyz"


def over_the_top(corners: list[np.ndarray], pose: np.ndarray, clearance: float) -> list[np.ndarray]:
    """A straight route's corners [first, …, approach, contact] with the middle leg lifted: up
    from the point before the approach to ``clearance`` above the object's origin (world +z,
    against gravity, the side the environment leaves open), across, down to the approach."""
    height = max(float(pose[2]) + clearance, float(corners[-3][2]), float(corners[-2][2]))
    up, down = corners[-3].copy(), corners[-2].copy()
    up[2] = down[2] = height
    return [*corners[:-2], up, down, *corners[-2:]]


class FreeSpheresModel(SphereFingertipRobot):
    kind = "free_spheres"

    def __init__(self, spec: FreeSpheres, metres_per_unit: float = 1.0, relocation_distance: float | None = None):
        """``relocation_distance``: how far a relocating sphere backs off the surface (default 2·radius)."""
        self.spec = spec
        self.finger_count = n = spec.count
        self.metres_per_unit = float(metres_per_unit)
        self.tips = SphereFingertips(n, spec.radius, spec.patch_contact, centred=spec.placement == "centred")
        self.relocation_distance = 2.0 * spec.radius if relocation_distance is None else float(relocation_distance)
        boxes = np.tile([-np.inf, np.inf], (n, 3))
        for i, box in enumerate(spec.workspaces[:n]):
            if box is not None:
                boxes[i] = np.asarray(box, dtype=float)
        self.lower = boxes[:, 0::2] - BOUNDARY_TOLERANCE  # (n, 3), inclusive bounds
        self.upper = boxes[:, 1::2] + BOUNDARY_TOLERANCE
        self.bounded = bool(np.isfinite(boxes).any())
        self.joint_names = tuple(f"finger{i + 1}_{a}" for i in range(n) for a in AXES)
        r = spec.radius
        self._joint_lower = ((self.lower - r) * self.metres_per_unit).reshape(-1)
        self._joint_upper = ((self.upper + r) * self.metres_per_unit).reshape(-1)

    # ---------------------------------------------------------------- planner side
    def _outside_boxes(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """(B, n) bool: active fingers whose world contact point is outside their box."""
        active = active_fingers(points, normals)
        R, t = pose_frame(pose)
        world = np.nan_to_num(points) @ R.T + t
        inside = ((world >= self.lower) & (world <= self.upper)).all(axis=-1)
        return active & ~inside

    def kinematic_feasibility_many(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        points, normals = as_batch(points, normals, self.finger_count)
        if not self.bounded:
            return np.ones(len(points), dtype=bool)
        return ~self._outside_boxes(pose, points, normals).any(axis=1)

    def kinematic_feasibility(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray) -> Feasibility:
        if not self.bounded:
            return FEASIBLE
        outside = self._outside_boxes(pose, points, normals)
        if not outside.any():
            return FEASIBLE
        f = int(np.argmax(outside))
        world = transform_points(pose, points[f : f + 1])[0]
        a = int(np.argmax((world < self.lower[f]) | (world > self.upper[f])))
        return Feasibility(
            False,
            f"finger {f + 1}: contact point {AXES[a]} = {world[a]:.4g} outside its workspace box "
            f"[{self.lower[f, a]:.4g}, {self.upper[f, a]:.4g}]",
        )

    def points_in_workspace(
        self, pose: np.ndarray, surface_points: np.ndarray, finger: int, surface_normals: np.ndarray | None = None
    ) -> np.ndarray:
        world = transform_points(pose, np.asarray(surface_points, dtype=float))
        inside = ((world >= self.lower[finger]) & (world <= self.upper[finger])).all(axis=1)
        return np.flatnonzero(inside)

    def relocation_path(
        self,
        pose: np.ndarray,
        finger: int,
        start: tuple[np.ndarray, np.ndarray] | None,
        end: tuple[np.ndarray, np.ndarray] | None,
        scene: SceneQueries,
        free_position: np.ndarray | None = None,
    ) -> np.ndarray | None:
        """World sphere-centre waypoints: back off along the outward normal, go straight, approach.

        Straight segments are sampled every radius and every waypoint but the first must be
        collision-free and inside the finger's joint limits; the longest back-off (up to
        ``relocation_distance``) that gives such a path is used. Where no straight route is
        clear — the line between two faces cuts through the object, or past a wall — the
        sphere rises from the backed-off point above the object (``over_the_top``) and comes
        down to the approach point; else None. Release (``end`` None) backs off and holds
        there. Arrival (``start`` None) comes from ``free_position``, or — free fingertips have
        no park point — starts at the approach point.
        """
        lower = self.lower[finger] - self.spec.radius
        upper = self.upper[finger] + self.spec.radius

        def allowed(centres: np.ndarray) -> np.ndarray:
            return ((centres >= lower) & (centres <= upper)).all(axis=1)

        if end is None:
            return np.zeros((0, 3)) if start is None else self.tips.lift_off(pose, start, self.relocation_distance, allowed, scene)
        # every back-off distance at once: one collision query instead of one per distance
        routes = [self._corners(pose, start, end, d, free_position) for d in self.relocation_distance * LIFT_FRACTIONS]
        path = self._first_clear(routes, pose, scene, allowed, start is not None or free_position is not None)
        if path is None and len(routes[0]) > 2:
            path = self._first_clear([over_the_top(c, pose, scene.object_radius + 2.0 * self.spec.radius)
                                      for c in routes], pose, scene, allowed, True)
        return path

    def _first_clear(self, routes: list[list[np.ndarray]], pose: np.ndarray, scene: SceneQueries, allowed,
                     skip_first: bool) -> np.ndarray | None:
        """The first route whose sampled waypoints (but the first, where the sphere already is)
        are collision-free and allowed, as a polyline; None if none is."""
        paths = polylines(routes, self.spec.radius)
        skip = 1 if skip_first else 0
        checked = [p[skip:] for p in paths]
        points = np.concatenate(checked)
        ok = allowed(points) & ~self.tips.collide(scene, pose, points)
        bounds = np.cumsum([0] + [len(c) for c in checked])
        for k, path in enumerate(paths):
            if ok[bounds[k] : bounds[k + 1]].all():
                return path
        return None

    def _corners(self, pose, start, end, distance: float, free_position) -> list[np.ndarray]:
        """[where the sphere is, the backed-off point (a start only), the approach point, the contact]."""
        R, t = pose_frame(pose)
        offset = self.tips.offset  # r outside the surface; 0 for the reference's centred clearance sphere

        def centre_and_approach(contact):
            p, n = (np.asarray(v, dtype=float) for v in contact)
            centre = R @ (p - offset * n) + t
            return centre, centre - distance * (R @ n)

        end_centre, end_approach = centre_and_approach(end)
        if start is not None:
            start_centre, start_backed = centre_and_approach(start)
            return [start_centre, start_backed, end_approach, end_centre]
        if free_position is not None:
            return [np.asarray(free_position, dtype=float), end_approach, end_centre]
        return [end_approach, end_centre]

    # ---------------------------------------------------------------- execution side (metres)
    def joint_limits(self) -> tuple[np.ndarray, np.ndarray]:
        return self._joint_lower.copy(), self._joint_upper.copy()

    def inverse_kinematics(self, fingertips: np.ndarray) -> IKResult:
        """Identity: joints are the sphere centres (T, n, 3) in metres, checked against the limits."""
        joints = np.asarray(fingertips, dtype=float).reshape(-1, 3 * self.finger_count)
        missing = ~np.isfinite(joints)
        outside = (joints < self._joint_lower) | (joints > self._joint_upper)
        bad = missing | outside
        ok = ~bad.any(axis=1)
        reasons = [""] * len(ok)
        for i in np.flatnonzero(~ok):
            j = int(np.argmax(bad[i]))
            name = self.joint_names[j]
            if missing[i, j]:
                reasons[i] = f"finger {j // 3 + 1}: no fingertip target"
            else:
                reasons[i] = (
                    f"finger {j // 3 + 1}: joint {name} = {joints[i, j]:.4g} m outside "
                    f"[{self._joint_lower[j]:.4g}, {self._joint_upper[j]:.4g}] m"
                )
        return IKResult(joints=np.nan_to_num(joints), ok=ok, reasons=tuple(reasons))

    def forward_kinematics(self, joints: np.ndarray) -> np.ndarray:
        return np.asarray(joints, dtype=float).reshape(-1, self.finger_count, 3).copy()
