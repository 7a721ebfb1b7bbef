"""The Level-1 rollout: one RRT over object poses, guided by contact modes, shared by every rollout.

Each rollout (``search_new_path``) grows the tree from the selected Level-1 state with
the selected mode, toward the goal, and returns a path of object states when a node
within the goal tolerance appears (docs/algorithm.md §7). The tree is never cleared: nodes
used by a returned path are marked explored so later rollouts grow elsewhere.

Fixes of the reference kept here (docs/algorithm.md §13): the "random node toward the goal"
branch has a defined reference pose and draws from the subtree (B4, B6); the goal mark is
set only on a real node (B5); the duplicate test compares with siblings, not with node 0
(B27); extensions whose projected twists coincide are integrated once (§13.4).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from itertools import combinations
from dataclasses import dataclass, field

import numpy as np

from hidex.contact.modes import CsMode, all_sticking, mode_from_velocity, sliding_modes_of, with_cs
from hidex.geometry.pose import relative_twist, steer
from hidex.geometry.rotation import quat_mul, quat_normalize
from hidex.mechanics.projection import project_velocity
from hidex.scene.types import Contacts
from hidex.search.fingers import FingerSet, distinct, relocating, staying
from hidex.search.states import ObjectState, SearchSettings
from hidex.search.task import Task

RANDOM_NODE_TRIES = 50
RANDOM_NODE_MARGIN = 0.1
MIN_PROJECTED_SPEED = 1e-6
DUPLICATE_DISTANCE = 1e-2
RELOCATION_SAMPLES = 30
RELOCATION_PLACE = 0.8  # a relocating finger lands on a reachable point (else it stays free)


@dataclass(eq=False)
class RRTNode:
    index: int
    pose: np.ndarray
    contacts: Contacts
    parent: int = -1
    edge_mode: tuple[int, ...] | None = None
    edge_path: np.ndarray | None = None
    config: FingerSet | None = None  # the finger set that carried the object into this node
    modes: list[CsMode] | None = None
    extended_to_goal: bool = False
    rests: bool | None = None  # some finger set holds the object at rest here (memo of ``_rests``)
    settled: bool = False  # ``_settle`` was tried from here
    explored: bool = False
    children: list[int] = field(default_factory=list)

    def edge_cs(self, parent_contacts: int) -> tuple[int, ...]:
        return tuple(self.edge_mode[:parent_contacts]) if self.edge_mode is not None else ()


class ConfigGuard:
    """The integrator's robot check with one finger set chosen before the extension (§5.2)."""

    def __init__(self, task: Task, fingers: FingerSet, check_twist: Callable[[np.ndarray], np.ndarray]):
        self.task = task
        self.fingers = fingers
        self.check_twist = check_twist

    def start(self, pose, cs, twist, contacts) -> bool:
        return True

    def check(self, pose, cs, twist, contacts, full: bool) -> bool:
        if full:
            return self.task.robot_contact_feasible(self.fingers, pose, cs, self.check_twist(twist), contacts)
        return self.task.robot_feasible(self.fingers, pose)


class RRT:
    def __init__(self, task: Task, start: np.ndarray, settings: SearchSettings):
        self.task = task
        self.s = settings
        opts = task.scenario.planner
        self.rrt = opts.rrt
        self.goal = task.scenario.goal.pose
        self.goal_tolerance = task.scenario.goal.tolerance
        # Finishing applies to quasistatic tasks (``Mechanics.finishes_at_goal``): a quasidynamic
        # rollout already ends with a rest extension, and a further one measured worse (flip_pinch
        # seed 7: first solution 1.5 → 11 s).
        model = task.mechanics_model
        finish = settings.finish_fraction if model.finishes_at_goal else 1.0
        self.finish_radius = finish * self.goal_tolerance
        self.eps_t = self.rrt.extend_translation
        self.eps_a = self.rrt.extend_rotation_deg * (math.pi / 180.0)
        self.manipulator_config = self.rrt.search_with_manipulator_config
        self._check_rest = settings.rest_at_goal and model.arrives_moving
        self.nodes: list[RRTNode] = []
        self._poses = np.zeros((64, 7))
        initial = task.initial_fingers if any(i >= 0 for i in task.initial_fingers) else None
        self.add(start, task.contacts(start), -1, None, None, initial)

    # ---- storage ----
    def add(self, pose, contacts, parent, mode, path, config) -> RRTNode:
        i = len(self.nodes)
        if i == len(self._poses):
            self._poses = np.vstack((self._poses, np.zeros_like(self._poses)))
        self._poses[i] = pose
        node = RRTNode(i, np.asarray(pose, dtype=float), contacts, parent, mode, path, config)
        self.nodes.append(node)
        if parent >= 0:
            self.nodes[parent].children.append(i)
        return node

    def modes(self, node: RRTNode) -> list[CsMode]:
        if node.modes is None:
            node.modes = self.task.modes(node.contacts)
        return node.modes

    def distance_to_goal(self, node: RRTNode) -> float:
        return self.task.metric(node.pose, self.goal)

    # ---- queries (§7.2) ----
    def subtree(self, root: int, m_sel: CsMode) -> list[int]:
        """``root`` plus every node reached from it through a first edge in mode ``m_sel``."""
        k = len(self.nodes[root].contacts)
        out = [root]
        stack = [c for c in self.nodes[root].children if self.nodes[c].edge_cs(k) == tuple(m_sel)]
        while stack:
            i = stack.pop()
            out.append(i)
            stack.extend(self.nodes[i].children)
        return sorted(out)

    def _usable(self, root: int, subset: list[int], skip_goal_extended: bool) -> np.ndarray:
        """Mask over ``subset``: not below an explored node (strictly below root) and, optionally, not goal-extended."""
        blocked: dict[int, bool] = {root: False}
        mask = np.ones(len(subset), dtype=bool)
        for j, i in enumerate(subset):
            n = self.nodes[i]
            b = False if i == root else (n.explored or blocked.get(n.parent, False))
            blocked[i] = b
            mask[j] = not b and not (skip_goal_extended and n.extended_to_goal)
        return mask

    def nearest(self, q: np.ndarray, root: int, subset: list[int], skip_goal_extended: bool) -> int:
        """The usable node of ``subset`` nearest to ``q`` (pose metric), or -1."""
        mask = self._usable(root, subset, skip_goal_extended)
        if not mask.any():
            return -1
        idx = np.asarray(subset)[mask]
        d = self.task.metric.to_many(q, self._poses[idx])
        return int(idx[int(np.argmin(d))])

    # ---- sampling (§2.6) ----
    def sample_pose(self) -> np.ndarray:
        rng = self.task.rng
        smp = self.rrt.sampling
        out = np.empty(7)
        out[:3] = rng.random(3) * (smp.position_upper - smp.position_lower) + smp.position_lower
        plane = self.task.plane_normal
        if plane is not None:
            # The robot moves the object in its plane only: stay in the start's plane, turned
            # from the start's orientation about the normal (a start turned out of the plane,
            # e.g. a cube yawed 45° on the DDHand's table, keeps that turn, as its motions do).
            n = plane / np.linalg.norm(plane)
            start = self.nodes[0].pose
            out[:3] -= n * float(n @ (out[:3] - start[:3]))
            angle = rng.uniform(-1.0, 1.0) * math.pi
            turn = np.concatenate((n * math.sin(angle / 2), [math.cos(angle / 2)]))
            out[3:] = quat_mul(turn, start[3:])
            return out
        if smp.so3:
            while True:
                q = rng.uniform(-1.0, 1.0, 4)
                if 0 < q @ q <= 1.0:
                    break
            out[3:] = quat_normalize(q)
        else:
            angle = rng.uniform(-1.0, 1.0) * math.pi
            axis = smp.axis / np.linalg.norm(smp.axis)
            out[3:6] = axis * math.sin(angle / 2)
            out[6] = math.cos(angle / 2)
        return out

    # ---- one rollout (§7.3) ----
    def search_new_path(self, root: int, m_sel: CsMode) -> list[tuple[int, ObjectState]]:
        """(RRT node index, state) along a new path from ``root`` to the goal, root excluded; [] if none."""
        task = self.task
        rng = task.rng
        root_node = self.nodes[root]
        root_node.explored = False
        subset = self.subtree(root, m_sel)
        extend_root_first = True
        goal_node = -1
        for _ in range(self.rrt.max_samples):
            if task.clock.out_of_time():
                break
            if rng.random() > self.rrt.goal_bias:
                if rng.random() > 0.5:
                    x_rand = self.sample_pose()
                    near = self.nearest(x_rand, root, subset, False)
                else:
                    near = self._random_node_toward_goal(root, subset)
                    if near < 0:
                        continue
                    x_rand = self.goal
            else:
                x_rand = self.goal
                if extend_root_first:
                    near, extend_root_first = root, False
                else:
                    near = self.nearest(self.goal, root, subset, True)
                if near < 0:
                    continue
                self.nodes[near].extended_to_goal = True
            if near < 0:
                return []
            near_node = self.nodes[near]
            x_t = steer(near_node.pose, x_rand, self.eps_t, self.eps_a)
            snapped, _, ok = task.integrator.project_to_contact(x_t)
            if ok:
                x_t = snapped
            xi_target = relative_twist(near_node.pose, x_t)
            modes = [tuple(m_sel)] if (near == root and not extend_root_first) else self.modes(near_node)
            for m in modes:
                self.extend(near_node, m, xi_target, x_t, subset, root, m_sel)
            goal_node = self._goal_reached(root, subset, m_sel, finish=True)
            if goal_node >= 0:
                break
        if goal_node < 0:  # out of samples: a node on the goal region's edge is better than none
            goal_node = self._goal_reached(root, subset, m_sel, finish=False)
        if goal_node < 0:
            return []
        return self._states(root, goal_node)

    def check_twist(self, xi: np.ndarray) -> np.ndarray:
        """The twist the force checks get (``Task.check_twist``; the reference: the whole one)."""
        return xi if self.s.reference_check_twists else self.task.check_twist(xi)

    def _goal_reached(self, root: int, subset: list[int], m_sel: CsMode, finish: bool = False) -> int:
        """The usable node nearest the goal, within tolerance, where the object can rest, or -1.

        Level 2 asks the fingers to hold the object at rest at the last state. Under quasistatic
        mechanics every node is held at rest by the set that carried it there; under
        quasidynamic ones a node can enter the goal region mid-motion (a block still on its
        edge): it is first extended once more toward the goal itself, which usually lets it
        come to rest (``rest_at_goal``). Under quasistatic ones a node that only grazes the goal
        region (farther than ``finish_fraction`` of the tolerance) gets the same extension: a
        plan that ends on the tolerance's edge ends outside it in open-loop execution. With
        ``finish`` such a node counts only once that extension has brought it inside the finish
        radius, so the rollout keeps sampling toward the goal instead (occluded_grasp plans
        ended at 0.47–0.49 of a 0.5 tolerance, and drifted out of it in physics).
        """
        mask = self._usable(root, subset, False)
        if not mask.any():
            return -1
        idx = np.asarray(subset)[mask]
        d = self.task.metric.to_many(self.goal, self._poses[idx])
        for j in np.argsort(d, kind="stable"):
            if d[j] > self.goal_tolerance:
                break
            g = int(idx[j])
            rests = not self._check_rest or self._rests(self.nodes[g])
            if rests and d[j] <= self.finish_radius:
                return g
            s = self._settle(g, root, subset, m_sel)
            settled = s != g and (not self._check_rest or self._rests(self.nodes[s]))
            if finish and self.finish_radius < self.goal_tolerance:
                if settled and self.distance_to_goal(self.nodes[s]) <= self.finish_radius:
                    return s
                continue
            if settled:
                return s
            if rests:
                return g
        return -1

    def _rests(self, node: RRTNode) -> bool:
        if node.rests is None:
            k = len(node.contacts)
            node.rests = self.task.pruning_check(node.pose, (0,) * k, np.zeros(6), node.contacts) is not None
        return node.rests

    def _settle(self, g: int, root: int, subset: list[int], m_sel: CsMode) -> int:
        """Extend ``g`` toward the goal pose, once per node; the new node nearest the goal if nearer than ``g``."""
        node = self.nodes[g]
        if node.settled:
            return g
        node.settled = True
        before = len(self.nodes)
        xi_target = relative_twist(node.pose, self.goal)
        for m in self.modes(node):
            self.extend(node, m, xi_target, self.goal, subset, root, m_sel)
        best, best_d = g, self.distance_to_goal(node)
        for j in range(before, len(self.nodes)):
            d = self.distance_to_goal(self.nodes[j])
            if d < best_d:
                best, best_d = j, d
        return best

    def _random_node_toward_goal(self, root: int, subset: list[int]) -> int:
        ref = self.nearest(self.goal, root, subset, True)
        if ref < 0:
            return -1
        bar = self.distance_to_goal(self.nodes[ref]) + RANDOM_NODE_MARGIN
        usable = self._usable(root, subset, True)
        for _ in range(RANDOM_NODE_TRIES):
            j = int(self.task.rng.integers(len(subset)))
            if usable[j] and self.distance_to_goal(self.nodes[subset[j]]) > bar:
                return subset[j]
        return -1

    # ---- extension (§7.4) ----
    def candidate_modes(self, near: RRTNode, m: CsMode) -> list[tuple[int, ...]]:
        k = len(near.contacts)
        if k == 0:
            return [()]
        out: list[tuple[int, ...]] = [all_sticking(m), tuple(m)]
        if self.s.enumerate_sliding:
            out += [f for f in sliding_modes_of(near.contacts.points, near.contacts.normals, m) if f not in out]
        return out

    def extend(self, near: RRTNode, m: CsMode, xi_target: np.ndarray, x_t: np.ndarray,
               subset: list[int], root: int, m_sel: CsMode) -> None:
        task = self.task
        seen: list[np.ndarray] = []
        for mode in self.candidate_modes(near, m):
            xi = project_velocity(xi_target, near.contacts, mode)
            if np.linalg.norm(xi) < MIN_PROJECTED_SPEED or any(np.allclose(xi, s, atol=1e-9) for s in seen):
                continue
            seen.append(xi)
            fingers = self._robot_for_extension(near, m, self.check_twist(xi))
            if fingers is None:
                continue
            result = task.integrator.run(near.pose, x_t, near.contacts, mode, ConfigGuard(task, fingers, self.check_twist))
            path, contacts = result.path, result.contacts
            if len(path) > 2 and not task.robot_feasible(fingers, path[-1]):
                # The guard checks each pose before stepping from it, so the last one is unchecked;
                # Level 2 asks the fingers to reach it (is_finger_valid at t and t + 1).
                path = path[:-1]
                contacts = task.contacts(path[-1])
            if len(path) <= 2:
                continue
            end = path[-1]
            if self._duplicate(near, end, len(contacts)):
                continue
            node = self.add(end, contacts, near.index, mode, np.array(path), fingers)
            if near.index != root or tuple(m) == tuple(m_sel):
                subset.append(node.index)

    def _robot_for_extension(self, near: RRTNode, m: CsMode, xi: np.ndarray) -> FingerSet | None:
        """The finger set that will carry this extension.

        With ``search_with_manipulator_config`` the node's own set continues while it can.
        Otherwise (the relaxation) any feasible set may take over — but only through a
        relocation that the fingers staying can hold (the Level-2 relocation check): the
        reference ignores how the set that carried the object here hands over, so its RRT
        returns paths no contact sequence can follow.
        """
        task = self.task
        before = near.config
        if self.manipulator_config and before is not None:
            if task.robot_contact_feasible(before, near.pose, m, xi, near.contacts):
                return before
            return self._relocate(near, m, xi)
        if task.scenario.planner.transition_pruning and near.parent >= 0:
            return self._pruning_with_transition(near, m, xi)
        fingers = task.pruning_check(near.pose, m, xi, near.contacts)
        if fingers is None or before is None or not self._hands_over_by_relocation(near):
            return fingers
        if self._relocatable(before, fingers, near, xi):
            return fingers
        if task.robot_contact_feasible(before, near.pose, m, xi, near.contacts):
            return before
        return self._relocate(near, m, xi)

    def _hands_over_by_relocation(self, near: RRTNode) -> bool:
        rule = self.s.relocation_aware_rrt
        if rule == "auto":
            return len(near.contacts) > 0 or self.task.n_fingers == 1
        return rule == "always"

    def _relocatable(self, before: FingerSet, after: FingerSet, near: RRTNode, xi: np.ndarray) -> bool:
        if not relocating(before, after):
            return True  # no finger leaves its point
        return self.task.relocation_feasible(staying(before, after), near.pose, near.contacts, xi)

    def _relocate(self, near: RRTNode, m: CsMode, xi: np.ndarray) -> FingerSet | None:
        """A new finger set reachable from the node's one by a feasible relocation (fixes B8).

        Only fingers that can stay while the others move are kept (``_holders``: where none can,
        no relocation exists and nothing is sampled); the others are redrawn among the points
        they reach here.
        """
        task = self.task
        before = near.config
        holders = self._holders(near, xi)
        if not holders:
            return None
        reachable = [np.flatnonzero(row) for row in task.reach(near.pose)]
        rng = task.rng
        candidates: list[FingerSet] = []
        for _ in range(RELOCATION_SAMPLES):
            keep = holders[int(rng.integers(len(holders)))]
            draw = []
            for k, points in enumerate(reachable):
                if k in keep:
                    draw.append(before[k])
                elif len(points) and rng.random() < RELOCATION_PLACE:
                    draw.append(int(points[rng.integers(len(points))]))
                else:
                    draw.append(-1)
            if tuple(draw) != before and distinct(tuple(draw)):
                candidates.append(tuple(draw))
        candidates = list(dict.fromkeys(candidates))
        full = with_cs(mode_from_velocity(near.contacts, xi), m)
        for after, reachable in zip(candidates, task.robot_feasible_many(candidates, near.pose)):
            if reachable and task.mechanics(after, near.pose, near.contacts, full, xi):
                return after
        return None

    def _holders(self, near: RRTNode, xi: np.ndarray) -> list[frozenset[int]]:
        """The proper subsets of the node's active fingers that hold the object on their own (with
        the environment sticking) while the rest relocate."""
        before = near.config
        active = [k for k, i in enumerate(before) if i >= 0]
        out = []
        for size in range(len(active) - 1, -1, -1):
            for keep in combinations(active, size):
                holding = tuple(i if k in keep else -1 for k, i in enumerate(before))
                if self.task.relocation_feasible(holding, near.pose, near.contacts, xi):
                    out.append(frozenset(keep))
        return out

    def _pruning_with_transition(self, near: RRTNode, m: CsMode, xi: np.ndarray) -> FingerSet | None:
        """§6.6 pruning_check_w_transition: a set valid at the parent and here, relocatable here."""
        task = self.task
        parent = self.nodes[near.parent]
        xi_p = relative_twist(parent.pose, near.pose)
        m_p = tuple(mode_from_velocity(parent.contacts, xi_p)[: len(parent.contacts)])
        parents = task.candidate_sets(parent.pose, 50)
        children = task.candidate_sets(near.pose, 50)
        # Reach and collision in two batched calls (memoised for the checks below); each child's
        # own check once, not once per parent.
        task.robot_feasible_many(parents, parent.pose)
        reachable = task.robot_feasible_many(children, near.pose)
        valid = [fc for fc, ok in zip(children, reachable)
                 if ok and task.robot_contact_feasible(fc, near.pose, m, xi, near.contacts)]
        sticking = (0,) * (3 * len(near.contacts))
        for fp in parents:
            if not valid:
                return None
            if not task.robot_contact_feasible(fp, parent.pose, m_p, xi_p, parent.contacts):
                continue
            for fc in valid:
                if task.mechanics(staying(fp, fc), near.pose, near.contacts, sticking, np.zeros(6)):
                    return fc
        return None

    def _duplicate(self, near: RRTNode, pose: np.ndarray, k: int) -> bool:
        metric = self.task.metric
        return any(
            len(self.nodes[c].contacts) == k and metric(self.nodes[c].pose, pose) < DUPLICATE_DISTANCE
            for c in near.children
        )

    # ---- returned states (§7.5) ----
    def _states(self, root: int, goal: int) -> list[tuple[int, ObjectState]]:
        chain = [goal]
        while chain[-1] != root:
            chain.append(self.nodes[chain[-1]].parent)
        chain.reverse()
        for i in chain[1:]:
            self.nodes[i].explored = True
        states = []
        for j in range(1, len(chain)):
            n = self.nodes[chain[j]]
            if j + 1 < len(chain):
                modes = self.modes(n)
                nxt = self.nodes[chain[j + 1]]
                cs = nxt.edge_cs(len(n.contacts))
                mode_index = modes.index(cs) if cs in modes else -1
            else:
                modes = n.modes or []
                mode_index = -1
            states.append((n.index, ObjectState(n.pose, n.contacts, modes, mode_index, n.edge_path)))
        return states
