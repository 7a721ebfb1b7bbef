"""An array of linear delta robots, one sphere fingertip each (docs/robots.md).

Workspace. Robot i's fingertip works in a vertical cylinder (``workspace_radius`` R,
``workspace_height`` H) standing on its ``location``. Unlike the reference, which tests the
contact point, we test the *sphere centre* — the point the delta drives — so that, with a rig
whose reach covers the cylinder (checked at construction), every fingertip the planner
accepts is IK-reachable. Sphere convention as for free spheres: centre = p − r·n.

Pairs. Active fingertips must be at least 3·r apart horizontally, measured between sphere
centres in world x–y (the reference uses object-frame x–y).

Execution. Joints are the three carriage heights of each robot in metres,
[robot1_carriage1..3, robot2_carriage1..3, …]; a NaN fingertip row is sent to its park point.
"""

from __future__ import annotations

import numpy as np

from hidex.errors import HidexError
from hidex.robots.assignment import BOUNDARY_TOLERANCE, as_batch, pose_frame
from hidex.robots.base import FEASIBLE, Feasibility, IKResult, SceneQueries
from hidex.robots.linear_delta import (
    CARRIAGE_HIGH,
    CARRIAGE_LOW,
    LEG_TOO_SHORT,
    OK,
    DeltaRig,
    LinearDeltaGeometry,
    default_rig,
    delta_fk,
    delta_ik,
    rig_covers_cylinder,
)
from hidex.robots.paths import LIFT_FRACTIONS, path_length, polyline
from hidex.robots.sphere_fingertips import SphereFingertipRobot, SphereFingertips
from hidex.scenario.model import DeltaArray, SurfacePoints

SEPARATION_FACTOR = 3.0  # fingertips at least 3·r apart in x–y
TRAVERSE_LEVELS = 13  # candidate traverse heights between r above the bottom and the cylinder top
LOW_PARK_HEIGHT = 1.5  # a released fingertip parked near the table sits this many radii above the bottom


class DeltaArrayModel(SphereFingertipRobot):
    kind = "delta_array"

    def __init__(
        self,
        spec: DeltaArray,
        metres_per_unit: float = 0.01,
        rigs: tuple[DeltaRig, ...] | None = None,
        geometry: LinearDeltaGeometry | None = None,
        relocation_distance: float | None = None,
        surface: SurfacePoints | None = None,
    ):
        """``relocation_distance``: how far a relocating fingertip backs off the surface (default r).
        ``surface``: the object's surface points, whose normals ``points_in_workspace`` uses
        when it is asked about exactly these points without normals."""
        self.spec = spec
        self.surface = surface
        self.finger_count = n = len(spec.locations)
        self.metres_per_unit = m = float(metres_per_unit)
        self.geometry = geometry or LinearDeltaGeometry()
        self.tips = SphereFingertips(n, spec.finger_radius, spec.patch_contact)
        self.radius = float(spec.finger_radius)
        self.relocation_distance = self.radius if relocation_distance is None else float(relocation_distance)
        self.locations = np.asarray(spec.locations, dtype=float).reshape(n, 3)
        self.workspace_radius = float(spec.workspace_radius)
        self.workspace_height = float(spec.workspace_height)
        R_m, H_m = self.workspace_radius * m, self.workspace_height * m
        self.rigs = rigs if rigs is not None else (default_rig(self.geometry, R_m, H_m),) * n
        if len(self.rigs) != n:
            raise HidexError(f"delta array: {len(self.rigs)} rigs for {n} robots")
        for i, rig in enumerate(self.rigs):
            covered = rig_covers_cylinder(self.geometry, rig, R_m, H_m)
            if not covered:
                raise HidexError(f"delta robot {i + 1}: rig does not reach its whole workspace: {covered.reason}")
        self._base = np.array([self.locations[i] * m + np.asarray(r.base_offset) for i, r in enumerate(self.rigs)])
        self._base[:, 2] += np.array([r.fingertip_length for r in self.rigs])  # platform → tip
        self.joint_names = tuple(f"robot{i + 1}_carriage{k + 1}" for i in range(n) for k in range(3))

    # ---------------------------------------------------------------- planner side
    def _within(self, rel: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Horizontal distance to the axis, height above the bottom and the inside-mask for
        centres (…, 3) relative to their cylinder's bottom centre (bounds inclusive)."""
        radial = np.hypot(rel[..., 0], rel[..., 1])
        height = rel[..., 2]
        tol = BOUNDARY_TOLERANCE
        inside = (radial <= self.workspace_radius + tol) & (height >= -tol) & (height <= self.workspace_height + tol)
        return radial, height, inside

    def _workspace_codes(self, centres: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Radial distance, height and outside-mask of active fingertip centres (…, n, 3)."""
        radial, height, inside = self._within(centres - self.locations)
        return radial, height, np.isfinite(centres[..., 0]) & ~inside

    def _inside(self, finger: int, centres: np.ndarray) -> np.ndarray:
        """(k,) bool: world centres (k, 3) inside robot ``finger``'s cylinder."""
        return self._within(centres - self.locations[finger])[2]

    def _close_pairs(self, centres: np.ndarray) -> np.ndarray:
        """(B, n, n) bool: active fingertip pairs (i < j) closer than 3·r in world x–y."""
        xy = centres[..., :2]
        gap = np.linalg.norm(xy[:, :, None, :] - xy[:, None, :, :], axis=-1)
        upper = np.triu(np.ones((self.finger_count,) * 2, dtype=bool), k=1)
        return upper & (gap < SEPARATION_FACTOR * self.radius)  # NaN gaps (free fingers) compare False

    def kinematic_feasibility_many(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        points, normals = as_batch(points, normals, self.finger_count)
        centres = self.tips.centres(pose, points, normals)
        outside = self._workspace_codes(centres)[2]
        return ~outside.any(axis=1) & ~self._close_pairs(centres).any(axis=(1, 2))

    def kinematic_feasibility(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray) -> Feasibility:
        centres = self.tips.centres(pose, points, normals)
        radial, height, outside = self._workspace_codes(centres)
        if outside.any():
            f = int(np.argmax(outside))
            if radial[f] > self.workspace_radius + BOUNDARY_TOLERANCE:
                return Feasibility(
                    False,
                    f"finger {f + 1}: fingertip {radial[f]:.4g} from the axis of its workspace cylinder "
                    f"(radius {self.workspace_radius:.4g})",
                )
            return Feasibility(
                False,
                f"finger {f + 1}: fingertip {height[f]:.4g} above its workspace cylinder's bottom, "
                f"outside [0, {self.workspace_height:.4g}]",
            )
        close = self._close_pairs(centres[None])[0]
        if close.any():
            i, j = np.argwhere(close)[0]
            gap = float(np.linalg.norm(centres[i, :2] - centres[j, :2]))
            return Feasibility(
                False,
                f"fingers {i + 1} and {j + 1}: fingertips {gap:.4g} apart in x–y, closer than "
                f"3·r = {SEPARATION_FACTOR * self.radius:.4g}",
            )
        return FEASIBLE

    def points_in_workspace(
        self, pose: np.ndarray, surface_points: np.ndarray, finger: int, surface_normals: np.ndarray | None = None
    ) -> np.ndarray:
        """Surface points whose fingertip sphere centre lies in robot ``finger``'s cylinder.

        The centre is p − r·n, so the test needs the normals: given, or those of the model's
        own surface when ``surface_points`` are its points.
        """
        if surface_normals is None:
            surface_normals = self._known_normals(surface_points)
        R, t = pose_frame(pose)
        centres = (np.asarray(surface_points) - self.radius * np.asarray(surface_normals)) @ R.T + t
        return np.flatnonzero(self._inside(finger, centres))

    def _known_normals(self, surface_points: np.ndarray) -> np.ndarray:
        known = self.surface
        if known is None or not (surface_points is known.points or np.array_equal(surface_points, known.points)):
            raise ValueError("the delta array's workspace test needs the surface normals (sphere centre = p − r·n)")
        return known.normals

    # ---------------------------------------------------------------- relocation
    def park_positions(self) -> np.ndarray:
        """World fingertip centres (n, 3), scenario units, of fingers that never touched the object:
        on the robot's axis at the top of its cylinder, above the objects of the shipped tasks (≤ 3 cm
        tall in a 6 cm cylinder), which can then move under them."""
        return self.locations + np.array([0.0, 0.0, self.workspace_height])

    def _release_options(self, pose, finger: int, contact, backed: np.ndarray) -> list[list[np.ndarray]]:
        """Where a released fingertip goes from its back-off point, in order of preference: straight up
        to the top of its cylinder; radially away from the object to the cylinder wall and down to
        near the table; nowhere (held at the back-off point)."""
        top = self.locations[finger, 2] + self.workspace_height
        options = [[np.array([backed[0], backed[1], top])]]
        R, _ = pose_frame(pose)
        away = -(R @ np.asarray(contact[1], dtype=float))[:2]
        if np.linalg.norm(away) > 1e-9:
            u = away / np.linalg.norm(away)
            rel = backed[:2] - self.locations[finger, :2]
            b = float(rel @ u)
            reach = -b + np.sqrt(max(b * b - rel @ rel + self.workspace_radius**2, 0.0))  # to the wall along u
            wall = backed[:2] + reach * u
            low = self.locations[finger, 2] + LOW_PARK_HEIGHT * self.radius
            options.append([np.array([*wall, backed[2]]), np.array([*wall, low])])
        options.append([])
        return options

    def _clear(self, pose, finger: int, moving: np.ndarray, resting: np.ndarray, scene: SceneQueries) -> bool:
        """Waypoints inside the cylinder and collision-free: ``moving`` ones may touch (the object is
        held still meanwhile), ``resting`` ones — where a released finger stays while the object
        moves on — keep ``FREE_CLEARANCE``."""
        inside = self._inside(finger, np.concatenate((moving, resting))).all()
        return bool(inside and not self.tips.collide(scene, pose, moving).any()
                    and not self.tips.free_collide(scene, pose, resting).any())

    def _blocked(self, pose, finger: int, waypoints: np.ndarray, scene: SceneQueries) -> np.ndarray:
        return self.tips.collide(scene, pose, waypoints) | ~self._inside(finger, waypoints)

    def relocation_path(
        self,
        pose: np.ndarray,
        finger: int,
        start: tuple[np.ndarray, np.ndarray] | None,
        end: tuple[np.ndarray, np.ndarray] | None,
        scene: SceneQueries,
        free_position: np.ndarray | None = None,
    ) -> np.ndarray | None:
        """World sphere-centre waypoints inside the finger's cylinder: back off, lift, traverse, lower, approach.

        Contact to contact: back off along the outward normal (the longest back-off up to
        ``relocation_distance`` that stays in the cylinder), change height to a traverse level,
        traverse, go to the target's back-off point and approach; the level is the one giving
        the shortest path (the higher one on a tie) whose waypoints (every r/2, all but the
        first) are inside the cylinder and collision-free. Release (``end`` None): back off,
        then rise straight up to the top of the cylinder, or else move radially away to the
        cylinder wall and down, or else hold at the back-off point. Arrival (``start`` None):
        from ``free_position`` — where the finger was left; None means the park point
        (``park_positions()``), where a finger that never touched the object sits — by the same
        traverse. Where a released finger stays keeps ``FREE_CLEARANCE``. None when the target
        is outside the cylinder or nothing is clear.
        """
        step = 0.5 * self.radius
        if end is None:
            if start is None:
                return np.zeros((0, 3))
            centre, backed = self._backed_off(pose, finger, start)
            if backed is None:
                return None
            for rest in self._release_options(pose, finger, start, backed):
                path = polyline([centre, backed, *rest], step)
                if self._clear(pose, finger, path[1:-1], path[-1:], scene):
                    return path
            return None
        end_centre, end_backed = self._backed_off(pose, finger, end)
        if end_backed is None:
            return None
        if start is None:
            origin = self.park_positions()[finger] if free_position is None else np.asarray(free_position, float)
            lift = origin[None]
        else:
            start_centre, start_backed = self._backed_off(pose, finger, start)
            if start_backed is None:
                return None
            lift = polyline([start_centre, start_backed], step)
        approach = polyline([end_backed, end_centre], step)[1:]
        level_from = lift[-1]
        bottom = self.locations[finger, 2] + self.radius
        top = self.locations[finger, 2] + self.workspace_height
        levels = np.unique(np.concatenate((np.linspace(bottom, top, TRAVERSE_LEVELS), [level_from[2], end_backed[2]])))
        levels = levels[(levels >= bottom) & (levels <= top)]
        middles = [polyline([level_from, np.array([*level_from[:2], z]), np.array([*end_backed[:2], z]), end_backed],
                            step)[1:] for z in levels]
        order = sorted(range(len(levels)), key=lambda k: (round(path_length(np.vstack((level_from, middles[k]))), 9),
                                                          -levels[k]))
        if not self._clear(pose, finger, np.concatenate((lift[1:], approach)), np.zeros((0, 3)), scene):
            return None
        hits = self._blocked(pose, finger, np.concatenate(middles), scene)
        bounds = np.cumsum([0] + [len(m) for m in middles])
        for k in order:
            if not hits[bounds[k] : bounds[k + 1]].any():
                return np.concatenate((lift, middles[k], approach))
        return None

    def _backed_off(self, pose, finger: int, contact) -> tuple[np.ndarray, np.ndarray | None]:
        """The contact's world sphere centre and its longest in-cylinder back-off (None if the centre is outside)."""
        p, n = (np.asarray(v, dtype=float) for v in contact)
        R, t = pose_frame(pose)
        centre = R @ (p - self.radius * n) + t
        if not self._inside(finger, centre[None])[0]:
            return centre, None
        backed = centre - (self.relocation_distance * LIFT_FRACTIONS)[:, None] * (R @ n)
        ok = self._inside(finger, backed)
        return centre, backed[int(np.argmax(ok))] if ok.any() else centre

    # ---------------------------------------------------------------- execution side (metres)
    def joint_limits(self) -> tuple[np.ndarray, np.ndarray]:
        n = 3 * self.finger_count
        return np.full(n, self.geometry.carriage_min), np.full(n, self.geometry.carriage_max)

    def inverse_kinematics(self, fingertips: np.ndarray) -> IKResult:
        """Carriage heights for world fingertip sphere centres (T, n, 3) in metres; NaN rows → park."""
        n = self.finger_count
        tips = np.asarray(fingertips, dtype=float).reshape(-1, n, 3)
        tips = np.where(np.isfinite(tips).all(axis=-1, keepdims=True), tips, self.park_positions() * self.metres_per_unit)
        platforms = tips - self._base
        heights, code, rail = delta_ik(self.geometry, platforms.reshape(-1, 3))
        code = code.reshape(-1, n)
        ok = (code == OK).all(axis=1)
        reasons = [""] * len(ok)
        for i in np.flatnonzero(~ok):
            f = int(np.argmax(code[i] != OK))
            k = int(rail.reshape(-1, n)[i, f])
            reasons[i] = self._ik_reason(int(code[i, f]), f, k, heights.reshape(-1, n, 3)[i, f, k])
        return IKResult(joints=heights.reshape(-1, 3 * n), ok=ok, reasons=tuple(reasons))

    def _ik_reason(self, code: int, finger: int, rail: int, height: float) -> str:
        g = self.geometry
        where = f"finger {finger + 1}: rail {rail + 1}"
        if code == LEG_TOO_SHORT:
            return f"{where} farther from the platform than the leg length {g.leg:.4g} m"
        if code == CARRIAGE_LOW:
            return f"{where}: carriage {height:.4g} m below its lower limit {g.carriage_min:.4g} m"
        if code == CARRIAGE_HIGH:
            return f"{where}: carriage {height:.4g} m above its upper limit {g.carriage_max:.4g} m"
        raise ValueError(f"no reason for code {code}")

    def forward_kinematics(self, joints: np.ndarray) -> np.ndarray:
        """World fingertip centres (T, n, 3) in metres; NaN where a robot's legs cannot meet."""
        n = self.finger_count
        platforms = delta_fk(self.geometry, np.asarray(joints, dtype=float).reshape(-1, 3)).reshape(-1, n, 3)
        return platforms + self._base
