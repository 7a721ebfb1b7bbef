"""The planning task: one scenario's scene, robot and mechanics, behind the questions the search asks.

Levels 1 and 2 never touch the scene, the robot model or the force checks directly;
they ask this object "which contacts here", "can finger set F hold the object in this
mode", "can these fingers hold it while the others relocate". Answers that repeat
(the same finger set at the same pose) are memoised, since Level 2 asks them again
and again along one object trajectory.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hidex.contact.modes import CsMode, cs_modes, has_sliding, mode_from_velocity, with_cs
from hidex.geometry.pose import PoseMetric, world_wrench_in_object
from hidex.geometry.rotation import quat_to_rot
from hidex.geometry.shapes import face_edge_distance
from hidex.mechanics.constraints import Generators, environment_generators, sticking_generators
from hidex.mechanics.forces import BALANCE_TOL, H_TIME
from hidex.mechanics.integrate import IntegrationSettings, Integrator
from hidex.mechanics.nnls import nnls
from hidex.robots.base import RobotModel
from hidex.scenario.model import Scenario
from hidex.scene.types import Contacts
from hidex.search.fingers import FingerSet, UniformFingerSets, distinct_rows, is_free
from hidex.search.mechanics_model import Mechanics, finger_columns, mechanics_for
from hidex.search.states import Clock

PRUNING_SAMPLES = 100  # finger sets tried by the relaxation "exists a feasible robot contact"
CONTACT_KEY_MEMO = 65536  # poses whose robot contact key is remembered
UNION_MEMO = 1024
STACK_MEMO = 16384  # finger sets whose stacked generators are remembered  # finger stacks of the union balance remembered (up to ~50 kB each) before the memo starts over


@dataclass(frozen=True)
class Assignment:
    """A finger set as the robot model's arrays: object-frame points (NaN when free) and normals."""

    points: np.ndarray
    normals: np.ndarray


class Task:
    def __init__(self, scenario: Scenario, scene, robot: RobotModel, rng: np.random.Generator,
                 clock: Clock | None = None, use_initial_contacts: bool = True, free_motion: bool = False):
        self.scenario = scenario
        self.clock = clock or Clock()
        self.scene = scene
        self.robot = robot
        self.rng = rng
        opts = scenario.planner
        self.metric = PoseMetric(opts.characteristic_length, opts.rrt.weight_translation, opts.rrt.weight_rotation)
        # The robot's full (force) re-check along an extension runs at least as often as Level 2 will
        # check the refined trajectory, so the RRT does not hand Level 2 states no finger can hold.
        recheck = min(IntegrationSettings.recheck_distance, opts.refine_distance) if opts.refine_enabled else None
        integration = IntegrationSettings() if recheck is None else IntegrationSettings(recheck_distance=recheck)
        # The quasidynamic check depends on the desired twist's length (gravity against ξ_b), and the
        # RRT's twists (to the extension target) are far longer than Level 2's (refined steps): both
        # ask with twists of one refinement step (check_twist), else the RRT accepts, e.g., a block
        # carried through the air that Level 2 then rejects.
        self.check_step = recheck
        self.plane_normal = None if free_motion else robot.motion_plane_normal  # world frame
        # Every planar motion turns the start about the normal, so in the object's frame the normal
        # is the start's view of it, whatever the start's own turn (a cube yawed on the table).
        body_normal = None if self.plane_normal is None else quat_to_rot(scenario.start[3:]).T @ self.plane_normal
        self.integrator = Integrator(scene.contacts, self.metric, opts.characteristic_length, integration,
                                     body_normal)
        self.characteristic_length = opts.characteristic_length
        self.surface_points, self.surface_normals = self._candidate_points()
        self.n_fingers = robot.finger_count
        self.n_points = len(self.surface_points)
        self.uniform = UniformFingerSets(self.n_fingers, self.n_points)
        self.initial_fingers = self._initial_fingers() if use_initial_contacts else (-1,) * self.n_fingers
        self.mechanics_model: Mechanics = mechanics_for(scenario.dynamics)  # chosen once, asked by every level
        self.mu_env = scenario.friction.environment
        self.mu_robot = scenario.friction.robot
        self.max_finger_force = scenario.planner.max_finger_force  # ≤ 0: unbounded (the reference)
        # The checks let sticking contacts use only this fraction of μ, so a plan keeps a margin
        # from slipping that the execution's real friction and errors can eat (1: the reference).
        margin = scenario.planner.friction_margin
        self.check_mu_robot = margin * self.mu_robot
        self.check_mu_env_sticking = margin * self.mu_env
        # Coulomb: a sliding contact's friction opposes its own velocity, not the quadrant of its signs.
        self.coulomb_sliding = scenario.planner.sliding_friction == "coulomb"
        self._robot_memo: dict[tuple, bool] = {}
        self._mechanics_memo: dict[tuple, bool] = {}
        self._contact_memo: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}
        self._wrench_memo: dict[tuple, np.ndarray] = {}
        self._env_memo: dict[tuple, np.ndarray] = {}
        self._union_memo: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}
        self._stack_memo: dict[tuple, tuple] = {}
        self._contact_keys: dict[bytes, bytes] = {}
        self._reach_memo: dict[bytes, np.ndarray] = {}
        self._move_memo: dict[tuple, bool] = {}
        park = robot.park_positions()  # where fingers that never touched the object wait
        self.park_positions: np.ndarray | None = None if park is None else np.asarray(park, dtype=float)

    def check_twist(self, xi: np.ndarray) -> np.ndarray:
        """A desired twist as the force checks take it: at most one refinement step long, whatever
        produced it (the RRT's extension target, the integrator's adaptive step, a refined state's
        distance to the next), so the RRT and Level 2 ask the same question. The quasidynamic
        check depends on the length, so there every twist is exactly one step long: an
        extension's truncated last step, or a refined state just short of an RRT node, would
        otherwise ask a slower motion than the one checked (block_flip: Level 2 accepts 29 of 30
        paths instead of 31 of 37)."""
        xi = np.asarray(xi, dtype=float)
        if self.check_step is None:
            return xi
        return self.mechanics_model.check_twist(xi, self.check_step, self.characteristic_length)

    def _candidate_points(self) -> tuple[np.ndarray, np.ndarray]:
        """The object's surface points a finger may use: with ``planner.edge_clearance``, those
        at least that many fingertip radii inside their face's edges (a fingertip centred nearer
        rolls over the edge in execution); the initial contacts always stay."""
        surface = self.scenario.object.surface
        points, normals = surface.points, surface.normals
        clearance = self.scenario.planner.edge_clearance * self.robot.fingertip_radius
        if clearance <= 0:
            return points, normals
        keep = face_edge_distance(self.scenario.object.shape, points, normals) >= clearance
        for c in self.scenario.initial_contacts or ():
            if c is not None:
                keep |= np.all(np.isclose(points, c.point), axis=1) & np.all(np.isclose(normals, c.normal), axis=1)
        return points[keep], normals[keep]

    def _initial_fingers(self) -> FingerSet:
        """The surface points the fingers start on (``Scenario.initial_contacts``), -1 for free fingers.

        The loaders append each initial contact to the candidate points, so each has an index.
        """
        out = [-1] * self.n_fingers
        for k, c in enumerate(self.scenario.initial_contacts or ()):
            if c is None:
                continue
            d = np.linalg.norm(self.surface_points - c.point, axis=1) + np.linalg.norm(self.surface_normals - c.normal,
                                                                                       axis=1)
            out[k] = int(np.argmin(d))
        return tuple(out)

    # ---- geometry ----
    def contacts(self, pose: np.ndarray) -> Contacts:
        return self.scene.contacts(pose)

    def modes(self, contacts: Contacts) -> list[CsMode]:
        return cs_modes(contacts)

    def external_wrench(self, pose: np.ndarray) -> np.ndarray:
        return world_wrench_in_object(pose, self.scenario.object.weight)

    def assignment(self, fingers: FingerSet) -> Assignment:
        idx = np.asarray(fingers)
        on = idx >= 0
        points = np.full((self.n_fingers, 3), np.nan)
        normals = np.zeros((self.n_fingers, 3))
        points[on] = self.surface_points[idx[on]]
        normals[on] = self.surface_normals[idx[on]]
        return Assignment(points, normals)

    # ---- robot ----
    def robot_feasible(self, fingers: FingerSet, pose: np.ndarray) -> bool:
        """Kinematics and collision of finger set ``fingers`` at ``pose`` (memoised)."""
        if is_free(fingers):
            return True
        key = (fingers, pose.tobytes())
        hit = self._robot_memo.get(key)
        if hit is not None:
            return hit
        a = self.assignment(fingers)
        kinematic = bool(self.robot.kinematic_ok(pose, a.points, a.normals))
        ok = kinematic and bool(self.robot.collision_feasibility(pose, a.points, a.normals, self.scene))
        self._robot_memo[key] = ok
        return ok

    def robot_feasible_many(self, sets: list[FingerSet], pose: np.ndarray) -> np.ndarray:
        """``robot_feasible`` for many finger sets at one pose, in two batched robot calls."""
        out = np.ones(len(sets), dtype=bool)
        pose_key = pose.tobytes()
        todo = []
        for j, f in enumerate(sets):
            if is_free(f):
                continue
            hit = self._robot_memo.get((f, pose_key))
            if hit is None:
                todo.append(j)
            else:
                out[j] = hit
        if todo:
            idx = np.array([sets[j] for j in todo])  # (K, n_fingers) point indices, -1 free
            on = (idx >= 0)[..., None]
            pts = np.where(on, self.surface_points[idx], np.nan)
            nrm = np.where(on, self.surface_normals[idx], 0.0)
            ok = np.asarray(self.robot.kinematic_feasibility_many(pose, pts, nrm), dtype=bool)
            reach = np.flatnonzero(ok)
            if len(reach):
                ok[reach] = self.robot.collision_feasibility_many(pose, pts[reach], nrm[reach], self.scene)
            for j, v in zip(todo, ok.tolist()):
                self._robot_memo[(sets[j], pose_key)] = v
            out[todo] = ok
        return out

    def finger_contacts(self, finger: int, point: int, pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Point contacts one finger makes on one surface point (cached; they depend on the orientation only)."""
        key = (finger, point, self._orientation_key(pose))
        hit = self._contact_memo.get(key)
        if hit is None:
            pts = np.full((self.n_fingers, 3), np.nan)
            nrm = np.zeros((self.n_fingers, 3))
            pts[finger] = self.surface_points[point]
            nrm[finger] = self.surface_normals[point]
            p, n, _ = self.robot.point_contacts(pose, pts, nrm)
            hit = (np.asarray(p, dtype=float).reshape(-1, 3), np.asarray(n, dtype=float).reshape(-1, 3))
            self._contact_memo[key] = hit
        return hit

    def _orientation_key(self, pose: np.ndarray) -> bytes:
        """What the robot's point contacts depend on at ``pose``: the robot's own key where it has one
        (the DDHand's rod axis in the object frame, bitwise the same at every pose of a planar
        motion), else the orientation (or nothing, for contacts that ignore it)."""
        if not self.robot.contacts_depend_on_orientation:
            return b""
        at = pose.tobytes()
        key = self._contact_keys.get(at)
        if key is None:
            if len(self._contact_keys) >= CONTACT_KEY_MEMO:
                self._contact_keys.clear()
            key = self._contact_keys[at] = self.robot.contact_key(pose)
        return key

    def point_contacts(self, pose: np.ndarray, points: np.ndarray,
                       normals: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The robot's point contacts of an assignment (object-frame points, normals and each one's
        finger), as Level 3's forces and the verifier's balance take them."""
        return self.robot.point_contacts(pose, points, normals)

    def fingertip_positions(self, pose: np.ndarray, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
        """World reference points (n_fingers, 3) the robot drives for an assignment, NaN for free fingers."""
        return self.robot.fingertip_positions(pose, points, normals)

    def robot_point_contacts(self, fingers: FingerSet, pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Object-frame point contacts of a finger set (the robot's contact model: point, patch or line)."""
        blocks = [self.finger_contacts(k, i, pose) for k, i in enumerate(fingers) if i >= 0]
        if not blocks:
            return np.zeros((0, 3)), np.zeros((0, 3))
        return np.vstack([b[0] for b in blocks]), np.vstack([b[1] for b in blocks])

    def _finger_generators(self, finger: int, point: int, pose: np.ndarray) -> Generators:
        """Force-cone generators of one finger on one surface point (owners are its point contacts)."""
        key = (finger, point, self._orientation_key(pose))
        hit = self._wrench_memo.get(key)
        if hit is None:
            p, n = self.finger_contacts(finger, point, pose)
            hit = sticking_generators(p, n, self.check_mu_robot)
            self._wrench_memo[key] = hit
        return hit

    def _finger_wrenches(self, finger: int, point: int, pose: np.ndarray) -> np.ndarray:
        return self._finger_generators(finger, point, pose).wrenches

    def sliding_twist(self, mode: tuple[int, ...], twist: np.ndarray, k: int) -> np.ndarray | None:
        """The twist the sliding friction depends on: with Coulomb sliding and a sliding contact in
        ``mode``, ``twist``; else None (the quadrant cones do not depend on it)."""
        if self.coulomb_sliding and has_sliding(mode, k):
            return twist
        return None

    def _env_generators(self, contacts: Contacts, mode: tuple[int, ...], twist: np.ndarray) -> Generators:
        along = self.sliding_twist(mode, twist, len(contacts))
        key = (contacts.key, mode, None if along is None else along.tobytes())
        hit = self._env_memo.get(key)
        if hit is None:
            hit = environment_generators(contacts, mode, self.mu_env, self.check_mu_env_sticking, along)
            self._env_memo[key] = hit
        return hit

    def env_wrenches(self, contacts: Contacts, mode: tuple[int, ...], twist: np.ndarray) -> np.ndarray:
        return self._env_generators(contacts, mode, twist).wrenches

    def all_generators(self, fingers: FingerSet, pose: np.ndarray, contacts: Contacts,
                        mode: tuple[int, ...], twist: np.ndarray) -> tuple[Generators, list[slice]]:
        """Env generators then each finger's, with contact owners numbered across all of them; and
        each finger's columns in them (``finger_columns``)."""
        env = self._env_generators(contacts, mode, twist)
        wrenches, forces, owners, widths = self.fingers_stack(fingers, pose)
        gens = Generators(np.hstack((env.wrenches, wrenches)), np.vstack((env.forces, forces)),
                          np.concatenate((env.owner, owners + len(contacts))))
        return gens, finger_columns([env.wrenches.shape[1], *widths])

    def fingers_stack(self, fingers: FingerSet, pose: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[int]]:
        """A finger set's generators side by side (wrenches, forces, owners numbered from 0 across
        the fingers, each finger's width), memoised by the set and the robot's contact key: the
        quasidynamic checks ask the same set again at every pose of a planar motion."""
        key = (fingers, self._orientation_key(pose))
        hit = self._stack_memo.get(key)
        if hit is None:
            parts = [self._finger_generators(k, i, pose) for k, i in enumerate(fingers) if i >= 0]
            offset, owners = 0, []
            for g in parts:
                owners.append(g.owner + offset)
                offset += int(g.owner.max()) + 1 if len(g.owner) else 0
            if parts:
                hit = (np.hstack([g.wrenches for g in parts]), np.vstack([g.forces for g in parts]),
                       np.concatenate(owners), [g.wrenches.shape[1] for g in parts])
            else:
                hit = (np.zeros((6, 0)), np.zeros((0, 3)), np.zeros(0, dtype=int), [])
            if len(self._stack_memo) >= STACK_MEMO:
                self._stack_memo.clear()
            self._stack_memo[key] = hit
        return hit

    # ---- mechanics ----
    def mechanics(
        self,
        fingers: FingerSet,
        pose: np.ndarray,
        contacts: Contacts,
        full_mode: tuple[int, ...],
        twist: np.ndarray,
        h_time: float = H_TIME,
    ) -> bool:
        """Do the task mechanics hold for these robot and environment contacts (docs/algorithm.md §6.2–§6.4)?
        The scenario's model answers (``mechanics_model``); the answer is memoised."""
        key = (fingers, pose.tobytes(), contacts.points.tobytes(), full_mode, twist.tobytes(), h_time)
        hit = self._mechanics_memo.get(key)
        if hit is None:
            hit = self._mechanics_memo[key] = self.mechanics_model.holds(self, fingers, pose, contacts, full_mode,
                                                                         twist, h_time)
        return hit

    def robot_contact_feasible(
        self, fingers: FingerSet, pose: np.ndarray, cs: CsMode, twist: np.ndarray, contacts: Contacts
    ) -> bool:
        """§6.6: robot kinematics/collision, then the mechanics with the mode read off the twist."""
        if not self.robot_feasible(fingers, pose):
            return False
        full = with_cs(mode_from_velocity(contacts, twist), cs)
        return self.mechanics(fingers, pose, contacts, full, twist)

    def relocation_feasible(
        self, holding: FingerSet, pose: np.ndarray, contacts: Contacts, next_twist: np.ndarray | None
    ) -> bool:
        """Can the fingers that stay hold the object, all env contacts sticking, while others move?

        ``next_twist`` is None at the last timestep (``Mechanics.relocation_holds``).
        """
        return self.mechanics_model.relocation_holds(self, holding, pose, contacts, next_twist)

    def finger_moves(self, pose: np.ndarray, finger: int, before: int, after: int,
                     free_position: np.ndarray | None = None) -> bool:
        """Finger ``finger`` has a free-space path at ``pose`` from point ``before`` to ``after``
        (-1: free; an arriving finger starts at ``free_position``, None = its park), as the robot
        model plans it for the execution. Memoised: the RRT and Level 2 ask it again and again."""
        start = None if before < 0 else (self.surface_points[before], self.surface_normals[before])
        end = None if after < 0 else (self.surface_points[after], self.surface_normals[after])
        origin = None if free_position is None or before >= 0 else np.asarray(free_position, dtype=float)
        key = (pose.tobytes(), finger, before, after, None if origin is None else tuple(np.round(origin, 9)))
        hit = self._move_memo.get(key)
        if hit is None:
            hit = self.robot.relocation_path(pose, finger, start, end, self.scene, free_position=origin) is not None
            self._move_memo[key] = hit
        return hit

    def release_end(self, pose: np.ndarray, finger: int, point: int) -> np.ndarray | None:
        """Where finger ``finger`` is held after releasing surface point ``point`` at ``pose`` (world:
        the end of the robot's release path), None when it has no release path."""
        lift = self.robot.relocation_path(pose, finger, (self.surface_points[point], self.surface_normals[point]),
                                          None, self.scene)
        return None if lift is None or len(lift) == 0 else np.asarray(lift[-1], dtype=float)

    def free_finger_collides(self, pose: np.ndarray, finger: int, where: np.ndarray) -> bool:
        """Finger ``finger`` off the object, its reference point at world ``where``, hits the
        environment or the object at ``pose``."""
        return bool(self.robot.free_finger_collides(pose, finger, where[None], self.scene)[0])

    # ---- the relaxation "exists any feasible robot contact" ----
    def reach(self, pose: np.ndarray) -> np.ndarray:
        """(n_fingers, n_points) bool: finger k alone can touch point i at ``pose`` (reach and collision)."""
        key = pose.tobytes()
        hit = self._reach_memo.get(key)
        if hit is not None:
            return hit
        nf, npts = self.n_fingers, self.n_points
        pts = np.full((nf * npts, nf, 3), np.nan)
        nrm = np.zeros((nf * npts, nf, 3))
        for k in range(nf):
            pts[k * npts : (k + 1) * npts, k] = self.surface_points
            nrm[k * npts : (k + 1) * npts, k] = self.surface_normals
        ok = np.asarray(self.robot.kinematic_feasibility_many(pose, pts, nrm), dtype=bool)
        idx = np.flatnonzero(ok)
        if len(idx):
            ok[idx] = self.robot.collision_feasibility_many(pose, pts[idx], nrm[idx], self.scene)
        hit = ok.reshape(nf, npts)
        self._reach_memo[key] = hit
        return hit

    def union_support(self, pose: np.ndarray, contacts: Contacts, full: tuple[int, ...], twist: np.ndarray,
                       reach: np.ndarray):
        """Quasistatic balance with *every* reachable point at once.

        None when even that union cannot balance the object: then no finger set can, since
        a subset's force cone lies inside the union's. Otherwise the points the balancing
        forces use, most loaded first.
        """
        points = np.flatnonzero(reach.any(axis=0))
        env = self.env_wrenches(contacts, full, twist)
        fingers, finger_owner = self._union_fingers(pose, points, reach.argmax(axis=0)[points])
        W = np.hstack((env, fingers))
        owner_all = np.concatenate((np.full(env.shape[1], -1), finger_owner))
        f_ext = self.external_wrench(pose)
        if W.shape[1] == 0:
            return None
        lam, res = nnls(W, -f_ext)
        if res > BALANCE_TOL * (1.0 + float(np.linalg.norm(f_ext))):
            return None
        load: dict[int, float] = {}
        used = np.flatnonzero((owner_all >= 0) & (lam > 0))  # in column order, as a scan of every column
        for i, v in zip(owner_all[used].tolist(), lam[used].tolist()):
            load[i] = load.get(i, 0.0) + v
        return sorted(load, key=lambda i: -load[i])

    def _union_fingers(self, pose: np.ndarray, points: np.ndarray, fingers: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The union's finger columns: each point's wrenches (finger ``fingers[j]`` on ``points[j]``)
        side by side, and each column's point. Memoised by what they depend on — the points, their
        fingers and the robot's contact key — so poses that differ only in position (every pose of
        a planar motion, for the DDHand) share one stack instead of rebuilding it per pose."""
        orientation = self._orientation_key(pose)
        key = (orientation, points.tobytes(), fingers.tobytes())
        hit = self._union_memo.get(key)
        if hit is None:
            blocks = [self._finger_wrenches(int(k), int(i), pose) for k, i in zip(fingers, points)]
            if blocks:
                hit = (np.hstack(blocks), np.concatenate([np.full(b.shape[1], i) for b, i in zip(blocks, points)]))
            else:
                hit = (np.zeros((6, 0)), np.zeros(0, dtype=int))
            if len(self._union_memo) >= UNION_MEMO:
                self._union_memo.clear()
            self._union_memo[key] = hit
        return hit

    def _assign(self, support: list[int], reach: np.ndarray) -> FingerSet | None:
        """Give each support point its own finger that can reach it (small backtracking search)."""
        if len(support) > self.n_fingers:
            return None
        chosen = [-1] * self.n_fingers

        def place(j: int) -> bool:
            if j == len(support):
                return True
            for k in range(self.n_fingers):
                if chosen[k] < 0 and reach[k, support[j]]:
                    chosen[k] = support[j]
                    if place(j + 1):
                        return True
                    chosen[k] = -1
            return False

        return tuple(chosen) if place(0) else None

    def pruning_check(self, pose: np.ndarray, cs: CsMode, twist: np.ndarray, contacts: Contacts) -> FingerSet | None:
        """A finger set that can hold the object moving along ``twist`` in mode ``cs``, or None.

        The paper's relaxation "there exists a feasible robot contact", decided exactly where
        the mechanics allow it: for quasistatic tasks one balance problem over every
        reachable point rejects the mode outright when even all fingers everywhere could not
        hold it, and otherwise names the points to use. Random finger sets (the reference's
        sampler, restricted to reachable points) remain the fallback.
        """
        full = with_cs(mode_from_velocity(contacts, twist), cs)
        empty = (-1,) * self.n_fingers
        if self.mechanics(empty, pose, contacts, full, twist):
            return empty
        reach = self.reach(pose)
        if self.mechanics_model.prunes_by_union:
            support = self.union_support(pose, contacts, full, twist, reach)
            if support is None:
                return None
            fingers = self._assign(support, reach)
            if fingers is not None and self.robot_feasible(fingers, pose) and self.mechanics(
                fingers, pose, contacts, full, twist
            ):
                return fingers
        sets = self._reachable_sets(list(dict.fromkeys(self.candidate_sets(pose, PRUNING_SAMPLES))), reach)
        for fingers, reachable in zip(sets, self.robot_feasible_many(sets, pose)):
            if reachable and self.mechanics(fingers, pose, contacts, full, twist):
                return fingers
        return None

    def _reachable_sets(self, sets: list[FingerSet], reach: np.ndarray) -> list[FingerSet]:
        """The sets whose every placed finger reaches its point (``reach``: (n_fingers, n_points)), in order."""
        if not sets:
            return []
        idx = np.array(sets)
        ok = ((idx < 0) | reach[np.arange(self.n_fingers), np.maximum(idx, 0)]).all(axis=1)
        return [f for f, keep in zip(sets, ok.tolist()) if keep]

    def candidate_sets(self, pose: np.ndarray, count: int) -> list[FingerSet]:
        """The empty set, then ``count`` draws from the scenario's pose-only sampler (§9.3)."""
        out: list[FingerSet] = [(-1,) * self.n_fingers]
        if self.scenario.planner.level_2_sampler == "inhand":
            out += self.inhand_draws(pose, count)
        else:
            out += self.uniform.draw_many(self.rng, count)
        return out

    def points_in_workspace(self, pose: np.ndarray, finger: int) -> np.ndarray:
        return self.robot.points_in_workspace(pose, self.surface_points, finger, self.surface_normals)

    def inhand_draws(self, pose: np.ndarray, count: int) -> list[FingerSet]:
        """Each finger active with probability 0.9 on a random point inside its workspace at ``pose``."""
        columns = []
        for k in range(self.n_fingers):
            reach = self.points_in_workspace(pose, k)
            if len(reach) == 0:
                columns.append(np.full(count, -1))
                continue
            on = self.rng.random(count) < 0.9
            columns.append(np.where(on, reach[self.rng.integers(len(reach), size=count)], -1))
        sets = np.stack(columns, axis=1)
        return [f for f, keep in zip(map(tuple, sets.tolist()), distinct_rows(sets).tolist()) if keep]
