"""The fixed two-finger Direct-Drive Hand (docs/robots.md, DDHand): planner checks and execution IK/FK.

Units. Planner-side methods work in scenario units; ``scale`` s is scenario units per metre,
so hand-frame coordinates are divided by s before the finger kinematics (metres) and the
finger geometry is multiplied by s. Execution-side methods work in metres: the hand origin in
metres is ``hand_pose[:3] / s``.

Reference point. The point the hand drives is the rod contact point p itself (the reference
IK uses the raw contact point; dx, dz encode the rod geometry), and what it drives there is
the rod's axis: a rod driven to a contact overlaps the object by r_tip (``contact_overlap``),
which the execution takes out, so the rod meets the object tangent at p, as the planner's
collision body (axis through p − s·r_tip·n) assumes.

Pair constraints (planner only). Two contacts must be 2.5·r_tip apart in the hand x–z plane
(the rods lie along hand y, so that is the distance that keeps them apart; the reference
measures it in 3-D, the same in every shipped task) and finger 2 must not be left of
finger 1. They are rules on contact assignments, not joint limits: the reference's own
relocation paths, executed on the hand, cross (push_reorient rows 25–48, occluded_grasp rows
20–91 of output.csv), so the execution IK checks the per-finger limits only.

Free fingers. In the planner a free finger is unconstrained (the reference). For execution a
finger with no target (a NaN row) is sent to its park point, ``DDHandGeometry.park_contact``
(not the reference's rest, which puts the rods inside occluded_grasp's block; docs/robots.md).
"""

from __future__ import annotations

import math

import numpy as np

from hidex.errors import HidexError
from hidex.geometry.pose import inverse_transform_points, transform_points
from hidex.robots.assignment import (
    BOUNDARY_TOLERANCE,
    TOUCH_TOLERANCE,
    active_fingers,
    as_batch,
    first_code,
    pose_frame,
)
from hidex.robots.base import FEASIBLE, Feasibility, IKResult, RobotBase, SceneQueries
from hidex.robots.contact_patches import expand_contacts
from hidex.robots.ddhand_kinematics import (
    CONTACTS_TOO_CLOSE,
    FINGERS_CROSS,
    OK,
    DDHandGeometry,
    DDHandMotorZero,
    base_targets,
    end_points_from_joints,
    finger_failure,
    finger_joints,
)
from hidex.robots.paths import FREE_CLEARANCE, LIFT_FRACTIONS, path_length, polylines
from hidex.robots.surface_walk import surface_walk
from hidex.robots.two_link import ELBOW_REFERENCE
from hidex.scenario.model import DDHand, SurfacePoints

DIRECTIONS = (1, -1)  # counter-clockwise and clockwise about the hand y axis
# Offsets off the surface a relocation route tries, as fractions of the relocation distance,
# down to MIN_ROUTE_OFFSET rod radii (the rod's body must stay clear of the object).
ROUTE_OFFSETS = (1.0, 0.6, 0.4)
MIN_ROUTE_OFFSET = 1.5
ROD_TILT_TOLERANCE = 0.05  # |rod axis · contact normal| a rod contact tolerates (≈ 3°; calibrated yaws ≈ 0.01)


def _finger_ok(g: DDHandGeometry, a: float, b: float, qx: float, qz: float) -> bool:
    """``finger_joints`` (through ``two_link_ik``) of one base-frame target in plain floats: OK or not."""
    rho2 = qx * qx + qz * qz
    if not (rho2 > (a - b) ** 2 and rho2 < (a + b) ** 2):
        return False
    cos_phi = min(max((rho2 - a * a - b * b) / (2.0 * a * b), -1.0), 1.0)
    phi = ELBOW_REFERENCE * math.acos(cos_phi)
    theta1 = math.atan2(qz, qx) - math.atan2(b * math.sin(phi), a + b * cos_phi)
    theta2 = math.pi - (math.pi - (theta1 + phi)) % (2.0 * math.pi)
    theta1 = theta2 - phi
    if abs(a * math.sin(theta1 - theta2)) < g.link_clearance:
        return False
    if g.distal_lever * math.sin(theta2 + g.distal_phase) < g.distal_clearance:
        return False
    return not (theta1 < g.corner_theta1 and theta2 > g.corner_theta2)


class DDHandModel(RobotBase):
    kind = "ddhand"
    contacts_depend_on_orientation = True  # the rod axis is the hand's y axis seen from the object
    finger_count = 2
    joint_names = ("finger1_theta1", "finger1_theta2", "finger2_theta1", "finger2_theta2")

    def __init__(
        self,
        spec: DDHand,
        surface: SurfacePoints | None = None,
        geometry: DDHandGeometry | None = None,
        motor_zero: DDHandMotorZero | None = None,
    ):
        self.spec = spec
        self.geometry = g = geometry or DDHandGeometry()
        self.motor_zero = motor_zero or DDHandMotorZero()
        self.surface = surface
        self.scale = s = float(spec.scale)
        self.metres_per_unit = 1.0 / s
        self._hand_rotation, self._hand_origin = pose_frame(np.asarray(spec.hand_pose, dtype=float))
        self._rod_axis = self._hand_rotation[:, 1]  # hand y in the world
        self._hand_up = self._hand_rotation[:, 2]
        self.body_radius = s * g.tip_radius
        self.contact_overlap = self.body_radius  # the rod's axis is on the driven point
        self.fingertip_radius = self.body_radius
        self.motion_plane_normal = self._rod_axis  # the fingers move in the hand's x–z plane
        self.rod_length = s * g.rod_length
        self.min_separation = s * g.min_separation
        self._offsets_x = g.end_offsets_x
        self._joint_box = g.joint_box()

    # ---------------------------------------------------------------- planner side
    def fingertip_positions(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        active = active_fingers(points, normals)
        return np.where(active[..., None], transform_points(pose, np.nan_to_num(points)), np.nan)

    def _hand_points(self, pose: np.ndarray, points: np.ndarray) -> np.ndarray:
        """Hand-frame coordinates (scenario units) of object-frame points (…, 3) at ``pose``."""
        R, t = pose_frame(pose)
        M = self._hand_rotation.T @ R
        return points @ M.T + self._hand_rotation.T @ (t - self._hand_origin)

    def _feasibility_codes(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray):
        """Per-finger limit codes (B, 2), pair codes (B,) and the IK intermediates, for a batch."""
        active = active_fingers(points, normals)
        points = np.where(active[..., None], points, 0.0)
        hand = self._hand_points(pose, points)
        end_x = hand[..., 0] / self.scale + self._offsets_x
        end_z = hand[..., 2] / self.scale + self.geometry.end_offset_z
        qx, qz = base_targets(self.geometry, end_x, end_z)
        theta1, theta2, codes = finger_joints(self.geometry, qx, qz)
        codes = np.where(active, codes, OK)
        both = active.all(axis=1)
        gap = np.hypot(hand[:, 1, 0] - hand[:, 0, 0], hand[:, 1, 2] - hand[:, 0, 2])
        pair = first_code(
            [both & (hand[:, 1, 0] < hand[:, 0, 0] - BOUNDARY_TOLERANCE), both & (gap < self.min_separation)],
            [FINGERS_CROSS, CONTACTS_TOO_CLOSE],
            OK,
        )
        return codes, pair, (qx, qz, theta1, theta2, hand, gap)

    def kinematic_feasibility_many(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """(B,) bool for a batch of assignments (B, 2, 3): IK, joint limits and pair constraints."""
        points, normals = as_batch(points, normals, 2)
        codes, pair, _ = self._feasibility_codes(pose, points, normals)
        return (codes == OK).all(axis=1) & (pair == OK)

    def kinematic_ok(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray) -> bool:
        """``kinematic_feasibility`` of one assignment (2, 3) as a bool: the hand-frame points as
        numpy computes them for a batch, the rest in plain floats (the same operations, so the
        same answers, at a third of the cost of a batch of one)."""
        active = active_fingers(points, normals).tolist()
        if not any(active):
            return True
        batch = np.where(np.array(active)[None, :, None], points[None], 0.0)  # (1, 2, 3), as a batch is
        hand = self._hand_points(pose, batch)[0].tolist()
        g = self.geometry
        a, b, c = g.proximal, g.distal, g.half_spacing
        for f, (on, offset) in enumerate(zip(active, self._offsets_x.tolist())):
            if not on:
                continue
            qx = hand[f][0] / self.scale + offset
            qx = (qx if f == 0 else -qx) + c
            qz = hand[f][2] / self.scale + g.end_offset_z
            if not _finger_ok(g, a, b, qx, qz):
                return False
        if active[0] and active[1]:
            (x0, _, z0), (x1, _, z1) = hand
            if x1 < x0 - BOUNDARY_TOLERANCE or float(np.hypot(x1 - x0, z1 - z0)) < self.min_separation:
                return False
        return True

    def kinematic_feasibility(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray) -> Feasibility:
        points, normals = as_batch(points, normals, 2)
        codes, pair, (qx, qz, t1, t2, hand, gap) = self._feasibility_codes(pose, points, normals)
        for f in (0, 1):
            if codes[0, f] != OK:
                args = (qx[0, f], qz[0, f], t1[0, f], t2[0, f])
                return Feasibility(False, finger_failure(self.geometry, int(codes[0, f]), f, *args))
        if pair[0] != OK:
            return Feasibility(False, self._pair_reason(int(pair[0]), hand[0, :, 0], gap[0]))
        return FEASIBLE

    def _pair_reason(self, code: int, hand_x: np.ndarray, gap: float) -> str:
        if code == FINGERS_CROSS:
            return f"fingers cross: finger 2 (hand x {hand_x[1]:.4g}) is left of finger 1 (hand x {hand_x[0]:.4g})"
        return (
            f"fingers 1 and 2: contacts {gap:.4g} apart in the hand x–z plane, "
            f"closer than 2.5·r_tip = {self.min_separation:.4g}"
        )

    def _bodies(self, world_points: np.ndarray, world_normals: np.ndarray, scene: SceneQueries, pose, check_object):
        """Which fingers' collision bodies (docs/robots.md, DDHand) hit the scene, for world contacts/normals (k, 3).

        The body is tangent to the object at the contact. A rod whose axis is slightly out of the
        contact's tangent plane (a hand yawed by a calibration, |axis·n| ≤ ``ROD_TILT_TOLERANCE``)
        would dig one end into the face, so it is moved out by that end's depth, L/2·|axis·n|:
        the rod then touches with one end. A steeper rod pokes into the object and collides.
        """
        return self._body_at(self._touching(world_points, world_normals), scene, pose,
                             self.body_radius * (1.0 - TOUCH_TOLERANCE), check_object)

    def _touching(self, world_points: np.ndarray, world_normals: np.ndarray) -> np.ndarray:
        """Where the body of a finger on contacts (k, 3) sits: its rod axis (vertical: sphere base)."""
        r = self.body_radius
        if self.spec.finger_type != "horizontal":
            return world_points - r * world_normals
        tilt = np.abs(world_normals @ self._rod_axis)
        depth = np.where(tilt <= ROD_TILT_TOLERANCE, 0.5 * self.rod_length * tilt, 0.0)
        return world_points - (r + depth)[:, None] * world_normals

    def _body_at(self, touch: np.ndarray, scene: SceneQueries, pose, radius: float, check_object: bool) -> np.ndarray:
        """(k,) bool: the finger bodies whose rod axis (vertical: sphere base) passes through ``touch``."""
        r = self.body_radius
        if self.spec.finger_type == "horizontal":
            axes = np.broadcast_to(self._rod_axis, touch.shape)
            return np.asarray(scene.cylinders_collide(pose, touch, axes, radius, self.rod_length, check_object))
        sphere_hit = scene.spheres_collide(pose, touch + 1.1 * r * self._hand_up, radius, check_object)
        stem = touch + 0.5 * (self.rod_length + 1.2 * r) * self._hand_up
        axes = np.broadcast_to(self._hand_up, touch.shape)
        stem_hit = scene.cylinders_collide(pose, stem, axes, radius, self.rod_length, check_object)
        return np.asarray(sphere_hit) | np.asarray(stem_hit)

    def free_finger_collides(self, pose: np.ndarray, finger: int, positions: np.ndarray, scene: SceneQueries) -> np.ndarray:
        """(k,) bool: a finger off the object, its reference point at world ``positions`` (k, 3), hits
        the environment or the object at ``pose``, with ``FREE_CLEARANCE`` to spare.

        Off the object the rod's axis is on the driven point (as in the hand itself,
        docs/simulation.md), not tangent to a contact.
        """
        positions = np.asarray(positions, dtype=float).reshape(-1, 3)
        if len(positions) == 0:
            return np.zeros(0, dtype=bool)
        return self._body_at(positions, scene, pose, self.body_radius * (1.0 + FREE_CLEARANCE), True)

    def _world_contacts(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray):
        R, t = pose_frame(pose)
        return points @ R.T + t, normals @ R.T

    def collision_feasibility(
        self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray, scene: SceneQueries
    ) -> Feasibility:
        active = np.flatnonzero(active_fingers(points, normals))
        if len(active) == 0:
            return FEASIBLE
        world_p, world_n = self._world_contacts(pose, points[active], normals[active])
        hits = self._bodies(world_p, world_n, scene, pose, True)
        if not hits.any():
            return FEASIBLE
        env_hits = self._bodies(world_p, world_n, scene, pose, False)
        k = int(np.argmax(hits))
        what = "the environment" if env_hits[k] else "the object"
        return Feasibility(False, f"finger {active[k] + 1}: {self.spec.finger_type} finger body collides with {what}")

    def collision_feasibility_many(
        self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray, scene: SceneQueries
    ) -> np.ndarray:
        """(B,) bool, all active finger bodies of the batch in one scene query."""
        points, normals = as_batch(points, normals, 2)
        active = active_fingers(points, normals)
        ok = np.ones(len(points), dtype=bool)
        if active.any():
            world_p, world_n = self._world_contacts(pose, points[active], normals[active])
            hits = self._bodies(world_p, world_n, scene, pose, True)
            ok[np.nonzero(active)[0][hits]] = False
        return ok

    def rod_axis_in_object(self, pose: np.ndarray) -> np.ndarray:
        """The hand y axis in the object frame, R_WOᵀ·R_WH·ŷ (the reference's transposed form is B22)."""
        R, _ = pose_frame(pose)
        return R.T @ self._rod_axis

    def contact_key(self, pose: np.ndarray) -> bytes:
        """Bytes that determine ``point_contacts`` at ``pose`` besides the points: the rod axis in the
        object frame (horizontal rods), nothing (vertical ones). Under the planar motion the axis is
        the plane's normal and the same at every pose, so callers cache the contacts across poses."""
        if self.spec.finger_type != "horizontal":
            return b""
        return self.rod_axis_in_object(pose).tobytes()

    def point_contacts(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray):
        """Line contact (horizontal rods): patches at p ± L/2 along the rod; vertical: one patch at p."""
        active = np.flatnonzero(active_fingers(points, normals))
        p, n = points[active], normals[active]
        if self.spec.finger_type == "horizontal":
            half = 0.5 * self.rod_length * self.rod_axis_in_object(pose)
            p = np.stack((p - half, p + half), axis=1).reshape(-1, 3)
            n = np.repeat(n, 2, axis=0)
            active = np.repeat(active, 2)
        return expand_contacts(p, n, active, self.body_radius)

    def points_in_workspace(
        self, pose: np.ndarray, surface_points: np.ndarray, finger: int, surface_normals: np.ndarray | None = None
    ) -> np.ndarray:
        """Surface points finger ``finger`` reaches within its joint limits (IK only, as the reference)."""
        return np.flatnonzero(self._single_finger_ok(pose, np.asarray(surface_points, dtype=float), finger))

    def _single_finger_ok(self, pose: np.ndarray, points: np.ndarray, finger: int) -> np.ndarray:
        """(k,) bool: object-frame points reachable by one finger within its limits."""
        hand = self._hand_points(pose, points)
        end_x = hand[:, 0] / self.scale + self._offsets_x[finger]
        end_z = hand[:, 2] / self.scale + self.geometry.end_offset_z
        qx = (1.0 if finger == 0 else -1.0) * end_x + self.geometry.half_spacing
        return finger_joints(self.geometry, qx, end_z)[2] == OK

    # ---------------------------------------------------------------- relocation
    def relocation_path(
        self,
        pose: np.ndarray,
        finger: int,
        start: tuple[np.ndarray, np.ndarray] | None,
        end: tuple[np.ndarray, np.ndarray] | None,
        scene: SceneQueries,
        free_position: np.ndarray | None = None,
    ) -> np.ndarray | None:
        """World waypoints of the rod contact point (scenario units), docs/robots.md (DDHand: Relocation).

        Contact to contact: lift off along the outward normal by ``relocation_distance``, then
        either straight across to the target's lift-off point or walk around the object at
        that offset (both directions), and approach along the normal; the shortest valid route
        wins. Arrival (``start`` None): the same from ``free_position`` — the finger's current
        free position; None means the park point (``park_positions()``), where a finger that
        never touched the object sits. Release (``end`` None): the arrival route from the park
        point reversed (lift, traverse, go to the park); when none is valid the finger backs
        off as far as is clear up to the relocation distance and is held there.

        The first waypoint is where the finger already is and is not checked. Every other is
        checked for single-finger IK and collision, straight segments every 2·r_tip: the
        contact itself with the tangent rod body, every other point with the rod's axis on the
        point (as in the hand), the final rest of a released finger with ``FREE_CLEARANCE``.
        Deterministic, and cheap enough for Level 2.
        """
        if start is None and end is None:
            return np.zeros((0, 3))
        if self.surface is None:
            raise HidexError("the DDHand relocation walk needs the object's surface points (pass surface=...)")
        if end is None:
            park = inverse_transform_points(pose, self.park_positions()[finger][None])[0]
            route = self._route(pose, finger, None, park, start, scene, arriving=False)
            if route is None:
                return self._lift_off(pose, finger, start, scene)
            return transform_points(pose, route[::-1])
        if start is None:
            origin = self.park_positions()[finger] if free_position is None else np.asarray(free_position, float)
            route = self._route(pose, finger, None, inverse_transform_points(pose, origin[None])[0], end, scene)
        else:
            route = self._route(pose, finger, start, None, end, scene)
        return None if route is None else transform_points(pose, route)

    def _route(self, pose, finger: int, start, origin: np.ndarray | None, end, scene, arriving: bool = True):
        """Object-frame corners from contact ``start`` (or the free point ``origin``) to contact ``end``.

        Candidates: straight to the target's lift-off point, and the surface walk both ways,
        at the full relocation distance off the surface; where none of them is clear (a face
        turning toward the table leaves no room to lift off by the full distance) the same at
        ``ROUTE_OFFSETS`` of it. The shortest whose checked points are all valid wins.
        ``arriving`` False checks ``origin`` (the park the finger will stay at, with clearance)
        and not the contact (where it is).
        """
        S, N = self.surface.points, self.surface.normals
        p_end, n_end = (np.asarray(v, dtype=float) for v in end)
        if start is None:
            nearest = int(np.argmin(np.linalg.norm(S - self.spec.relocation_distance * N - origin, axis=1)))
            walk_from = S[nearest]
        else:
            p_start, n_start = (np.asarray(v, dtype=float) for v in start)
            walk_from = p_start
        axis = self.rod_axis_in_object(pose)
        visits = [surface_walk(S, walk_from, p_end, axis, direction) for direction in DIRECTIONS]
        for fraction in ROUTE_OFFSETS:
            d = fraction * self.spec.relocation_distance
            if d < MIN_ROUTE_OFFSET * self.body_radius:
                break
            if start is None:
                head = [origin, S[nearest] - d * N[nearest]]
            else:
                head = [p_start, p_start - d * n_start]
            tail = [p_end - d * n_end, p_end]
            candidates = [np.array(head[:1] + tail)] if start is None else [np.array(head + tail)]
            candidates += [np.concatenate((np.array(head), S[v] - d * N[v], np.array(tail))) for v in visits]
            route = self._first_clear(pose, finger, sorted(candidates, key=path_length), origin, p_end, n_end, scene, arriving)
            if route is not None:
                return route
        return None

    def _first_clear(self, pose, finger: int, candidates: list[np.ndarray], origin, p_end, n_end, scene, arriving: bool):
        """The first of ``candidates`` (object-frame corner lists) whose checked points are all valid."""
        free = [path[1:] for path in polylines([list(c[:-1]) for c in candidates], 2.0 * self.body_radius)]  # all but the ends
        points = np.concatenate(free + [p_end[None]])
        world = transform_points(pose, points)
        if arriving:  # the contact's body is tangent there; every other point has the rod's axis on it
            world[-1] = self._touching(world[-1:], self._world_contacts(pose, p_end[None], n_end[None])[1])[0]
        ok = self._single_finger_ok(pose, points, finger) & ~self._body_at(
            world, scene, pose, self.body_radius * (1.0 - TOUCH_TOLERANCE), True)
        if not arriving:  # the park: where the released finger stays while the object moves on
            ok[-1] = bool(self._single_finger_ok(pose, origin[None], finger)[0]) and not self.free_finger_collides(
                pose, finger, transform_points(pose, origin[None]), scene)[0]
        bounds = np.cumsum([0] + [len(f) for f in free])
        for k, c in enumerate(candidates):
            if ok[bounds[k] : bounds[k + 1]].all() and ok[-1]:
                return c
        return None

    def _lift_off(self, pose, finger: int, start, scene) -> np.ndarray | None:
        """[contact, held point] in the world: the longest clear back-off up to the relocation distance."""
        p, n = (np.asarray(v, dtype=float) for v in start)
        lifted = p - (self.spec.relocation_distance * LIFT_FRACTIONS)[:, None] * n
        clear = self._single_finger_ok(pose, lifted, finger) & ~self.free_finger_collides(
            pose, finger, transform_points(pose, lifted), scene)
        if not clear.any():
            return None
        return transform_points(pose, np.stack((p, lifted[int(np.argmax(clear))])))

    def park_positions(self) -> np.ndarray:
        """World contact points (2, 3), scenario units, of the parked fingers (hand y = 0)."""
        X, Z = self.geometry.park_contact_points().T
        hand = np.stack((X, np.zeros(2), Z), axis=1) * self.scale
        return hand @ self._hand_rotation.T + self._hand_origin

    # ---------------------------------------------------------------- start-up locations
    def calibration_fingertips(self, start_pose: np.ndarray) -> np.ndarray:
        """World fingertips (2, 3) of the calibration row: finger 1 at ``calibration_location``, finger 2 parked (NaN).

        The location is an object-frame offset at the start pose (docs/robots.md, DDHand), despite
        the reference YAML's "world frame" comment.
        """
        if self.spec.calibration_location is None:
            raise HidexError("the DDHand spec has no calibration_location")
        point = transform_points(start_pose, np.asarray(self.spec.calibration_location, dtype=float)[None])[0]
        return np.stack((point, np.full(3, np.nan)))

    def default_fingertips(self, start_pose: np.ndarray) -> np.ndarray:
        """World fingertips (2, 3) at ``default_locations`` (object-frame offsets at the start pose)."""
        if self.spec.default_locations is None:
            raise HidexError("the DDHand spec has no default_locations")
        return transform_points(start_pose, np.asarray(self.spec.default_locations, dtype=float))

    # ---------------------------------------------------------------- execution side (metres)
    def joint_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Per-joint angle bounds implied by the limits; the coupled limits are checked by the IK."""
        return self._joint_box[0].copy(), self._joint_box[1].copy()

    def _hand_points_metres(self, fingertips: np.ndarray) -> np.ndarray:
        return (fingertips - self._hand_origin / self.scale) @ self._hand_rotation

    def linkage_end_points(self, fingertips: np.ndarray) -> np.ndarray:
        """(T, 4) [E1x, E1z, E2x, E2z] in metres for world fingertips (T, 2, 3); NaN rows → park."""
        hand = self._hand_points_metres(np.asarray(fingertips, dtype=float).reshape(-1, 2, 3))
        end_x = hand[..., 0] + self._offsets_x
        end_z = hand[..., 2] + self.geometry.end_offset_z
        free = ~np.isfinite(hand).all(axis=-1)
        park = self.geometry.park_end_points
        end_x = np.where(free, park[:, 0], end_x)
        end_z = np.where(free, park[:, 1], end_z)
        return np.stack((end_x[:, 0], end_z[:, 0], end_x[:, 1], end_z[:, 1]), axis=1)

    def inverse_kinematics(self, fingertips: np.ndarray) -> IKResult:
        """Joint targets for world fingertip contact points (T, 2, 3) in metres; the hand-frame y is free."""
        return self.joints_from_end_points(self.linkage_end_points(fingertips))

    def joints_from_end_points(self, end_points: np.ndarray) -> IKResult:
        """Joints for linkage end points (T, 4) [E1x, E1z, E2x, E2z] (the reference's output.csv columns)."""
        g = self.geometry
        E = np.asarray(end_points, dtype=float).reshape(-1, 4)
        qx, qz = base_targets(g, E[:, 0::2], E[:, 1::2])
        theta1, theta2, codes = finger_joints(g, qx, qz)
        ok = (codes == OK).all(axis=1)
        reasons = [""] * len(ok)
        for i in np.flatnonzero(~ok):
            f = int(np.argmax(codes[i] != OK))
            reasons[i] = finger_failure(g, int(codes[i, f]), f, qx[i, f], qz[i, f], theta1[i, f], theta2[i, f])
        joints = np.stack((theta1[:, 0], theta2[:, 0], theta1[:, 1], theta2[:, 1]), axis=1)
        return IKResult(joints=joints, ok=ok, reasons=tuple(reasons))

    def forward_kinematics(self, joints: np.ndarray) -> np.ndarray:
        """World contact points (T, 2, 3) in metres; the point on the rod's centre plane (hand y = 0)."""
        end_x, end_z = end_points_from_joints(self.geometry, joints)
        X = end_x - self._offsets_x
        Z = end_z - self.geometry.end_offset_z
        hand = np.stack((X, np.zeros_like(X), Z), axis=-1)
        return hand @ self._hand_rotation.T + self._hand_origin / self.scale
