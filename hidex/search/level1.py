"""Level 1: MCTS over object poses and environment contact modes, with the RRT as rollout (docs/algorithm.md §8).

Pose nodes choose a contact mode; mode nodes choose among the poses reached so far or
"explore new" (run the RRT from this pose in this mode), with progressive widening.
A path that reaches the goal is scored by running Level 2 on it; the Level-2 tree is
kept on the evaluated leaf so the final extraction continues the tree of the path it
returns (the reference may continue another path's tree, B13).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from hidex.contact.modes import mode_from_velocity
from hidex.geometry.pose import relative_twist
from hidex.search import rewards
from hidex.scene.types import Contacts
from hidex.search.level2 import L2Node, Level2, level1_features, robust_factor, tracked
from hidex.search.rrt import RRT
from hidex.search.result import Progress
from hidex.search.states import Clock, ObjectState, SearchSettings
from hidex.search.task import Task

GOAL_WEIGHT = 0.5  # robust_objective: a path ending on the goal region's edge is worth half one ending at the goal
# robust_objective: until a path this robust (robust factor × finish factor) is found, the search
# improves for ROBUST_EXTENSION times planner.mcts.improve_rollouts rollouts instead of once that many
ROBUST_ENOUGH = 0.8
ROBUST_EXTENSION = 3
V_EST_FEASIBLE = 0.1
V_EST_BEYOND = -0.05
SAME_POSE = 1e-6


@dataclass(eq=False)
class L1Node:
    state: ObjectState
    kind: str  # "pose" or "mode"
    rrt_index: int
    parent: "L1Node | None" = None
    action: int = -1
    children: list["L1Node"] = field(default_factory=list)
    value: float = 0.0
    visits: int = 0
    v_est: float = 0.0
    invalid_attempts: int = 0
    goal_leaf: bool = False
    level2: "Level2 | None" = None  # the Level-2 tree that scored this leaf
    level2_result: "L2Node | None" = None

    def mode_child(self, index: int) -> "L1Node | None":
        for c in self.children:
            if c.action == index:
                return c
        return None

    def chain(self) -> list["L1Node"]:
        out: list[L1Node] = []
        n: L1Node | None = self
        while n is not None:
            out.append(n)
            n = n.parent
        return out[::-1]


class Level1:
    def __init__(self, task: Task, settings: SearchSettings, clock: Clock,
                 progress: Callable[[Progress], None] | None = None):
        self.task = task
        self.s = settings
        self.clock = clock
        self.progress = progress
        self.rrt = RRT(task, task.scenario.start, settings)
        node0 = self.rrt.nodes[0]
        start_state = ObjectState(node0.pose, node0.contacts, self.rrt.modes(node0), -1, node0.pose[None, :])
        self.root = L1Node(start_state, "pose", 0)
        self.node_count = 1
        self.best_reward = 0.0
        self.robust_found = False
        if settings.robust_objective and math.isfinite(clock.improve_rollouts):
            clock.improve_rollouts = ROBUST_EXTENSION * task.scenario.planner.mcts.improve_rollouts
        self.opts = task.scenario.planner

    # ---- tree structure ----
    def terminal(self, n: L1Node) -> bool:
        if n.kind == "mode" or n is self.root:
            return False
        return n.goal_leaf or not n.children

    def _actions(self, n: L1Node) -> int:
        return len(n.state.modes) if n.kind == "pose" else len(n.children)

    def _prior(self, n: L1Node, action: int, k: int) -> float:
        if self.s.level1_selection != "paper" or n.kind != "pose" or k <= 1:
            return 1.0 / k
        prev = n.parent.state.mode if n.parent is not None else None
        return 0.5 if prev is not None and n.state.modes[action] == prev else 0.5 / (k - 1)

    def _q(self, c: L1Node | None) -> float:
        if c is None:
            return 0.0
        if self.s.level1_selection == "paper":
            lam = 1.0 if self.best_reward > 0 else 0.0
            return lam * c.value + (1 - lam) * c.v_est
        return c.value + c.v_est

    def select_mode(self, n: L1Node) -> L1Node:
        k = self._actions(n)
        eta = self.s.eta_level1
        best, u_max = 0, -1.0
        for a in range(k):
            c = n.mode_child(a)
            visits = c.visits if c is not None else 0
            u = self._q(c) + eta * self._prior(n, a, k) * math.sqrt(n.visits) / (1 + visits)
            if u > u_max:
                best, u_max = a, u
        child = n.mode_child(best)
        if child is None:
            child = L1Node(replace(n.state, mode_index=best), "mode", n.rrt_index, n, best)
            n.children.append(child)
            self.node_count += 1
        return child

    def _best_pose_child(self, n: L1Node) -> tuple[L1Node | None, float]:
        k = len(n.children)
        eta = self.s.eta_level1
        best, u_max = None, -1.0
        for c in n.children:
            u = self._q(c) + eta * (1.0 / k) * math.sqrt(n.visits) / (1 + c.visits)
            if u > u_max:
                best, u_max = c, u
        return best, u_max

    def wants_new(self, n: L1Node) -> bool:
        if not n.children:
            return True
        _, u_max = self._best_pose_child(n)
        u_new = self.s.eta_level1 * (1.0 / len(n.children)) * math.sqrt(n.visits)
        widen = len(n.children) + n.invalid_attempts <= (n.visits + 1) ** self.s.widening_alpha - 1
        return u_new > u_max or widen

    def explore_new(self, n: L1Node) -> L1Node | None:
        """Run the RRT from this mode node; attach the path and return its leaf (None if nothing found)."""
        states = self.rrt.search_new_path(n.rrt_index, n.state.mode)
        if not states:
            n.invalid_attempts += 1
            return None
        parent = n
        for i, (idx, st) in enumerate(states):
            pose = L1Node(replace(st, mode_index=-1), "pose", idx, parent,
                          len(parent.children))
            parent.children.append(pose)
            self.node_count += 1
            if i == len(states) - 1:
                pose.goal_leaf = True
                return pose
            mode = L1Node(st, "mode", idx, pose, st.mode_index)
            pose.children.append(mode)
            self.node_count += 1
            parent = mode
        return None

    # ---- evaluation (§8.5) ----
    def trajectory(self, n: L1Node) -> list[ObjectState]:
        return [c.state for c in n.chain() if c.kind == "mode"] + [n.state]

    def evaluate(self, n: L1Node) -> float:
        if not self.terminal(n):
            return 0.0
        if n.visits > 0:
            return n.value
        traj = self.trajectory(n)
        refined = refine(self.task, traj, self.opts, self.s)
        l2 = Level2(self.task, refined, self.s, self.goal_fingertips())
        result = l2.search(self.opts.mcts.l2_first_iterations, self.opts.mcts.l2_iterations)
        n.level2, n.level2_result = l2, result
        self._update_value_estimates(n, refined, l2.t_max(result))
        if result.value <= 0 or not l2.reached_end(result):
            return 0.0
        path = result.path()
        ratio = l2.total_finger_change(path) / max(l2.t_max(result), 1)
        reward = rewards.LEVEL1_REWARDS[self.opts.level_1_reward](level1_features(self.task, traj, ratio))
        if not self.s.robust_objective:
            return reward
        robustness = robust_factor(l2.path_margin(path)) * self.finish_factor(traj[-1].pose)
        if robustness >= ROBUST_ENOUGH and not self.robust_found:
            self.robust_found = True
            self.clock.improve_rollouts = self.opts.mcts.improve_rollouts
        return reward * robustness

    def finish_factor(self, pose) -> float:
        """What ending at ``pose`` does to a path's value: 1 at the goal, down to 1 − GOAL_WEIGHT on
        the tolerance's edge. Open loop, a plan ending on the edge ends outside it (occluded_grasp
        plans ending 0.47–0.49 from the goal, tolerance 0.5, drifted out in physics)."""
        goal = self.task.scenario.goal
        return 1.0 - GOAL_WEIGHT * min(1.0, self.task.metric(pose, goal.pose) / goal.tolerance)

    def goal_fingertips(self):
        tips = self.task.scenario.goal.fingertips
        return None if tips is None else list(tips)

    def _update_value_estimates(self, n: L1Node, refined: list[ObjectState], t_max: int) -> None:
        feasible = [s.pose for s in refined[: max(t_max, -1) + 1]]
        flagged = False
        for m in reversed(n.chain()):
            if not flagged:
                flagged = any(float(np.linalg.norm(m.state.pose - p)) < SAME_POSE for p in feasible)
            m.v_est = V_EST_FEASIBLE if flagged else V_EST_BEYOND

    # ---- grow and search (§8.4) ----
    def grow(self, start: L1Node, budget: int) -> None:
        for _ in range(budget):
            if self.clock.out_of_time() or not self.clock.may_start_rollout():
                return
            self.clock.start_rollout()
            n = start
            while not self.terminal(n):
                if n.kind == "pose":
                    n = self.select_mode(n)
                    continue
                if self.wants_new(n):
                    leaf = self.explore_new(n)
                    if leaf is not None:
                        n = leaf
                        break
                    if not n.children:
                        break
                n = self._best_pose_child(n)[0]
            r = self.evaluate(n)
            if r > 0:
                self.clock.solution_found()
            self.best_reward = max(self.best_reward, r)
            m: L1Node | None = n
            while m is not None:
                m.value = (m.visits * m.value + r) / (m.visits + 1)
                m.visits += 1
                m = m.parent
            if self.progress is not None:
                self.progress(self.snapshot())

    def reject(self, leaf: L1Node) -> None:
        """Take a solution back: its plan failed a later check. The leaf scores 0 from now on and its
        reward leaves every ancestor's mean, so the next descent prefers another solution."""
        taken = leaf.visits * leaf.value
        m: L1Node | None = leaf
        while m is not None:
            m.value = (m.visits * m.value - taken) / m.visits if m.visits else 0.0
            m = m.parent

    def snapshot(self) -> Progress:
        """What a progress callback is shown: counts and the best value, not the tree."""
        c = self.clock
        return Progress(c.rollouts, c.first_solution is not None, self.best_reward, c.elapsed(), self.node_count)

    def search(self) -> L1Node:
        mcts = self.opts.mcts
        cur = self.root
        first = True
        while not self.terminal(cur):
            self.grow(cur, mcts.l1_first_iterations if first else mcts.l1_iterations)
            first = False
            while (self.s.persist_until_time_limit and self.best_reward <= 0 and not self.clock.out_of_time()
                   and self.clock.may_start_rollout()):
                self.grow(self.root, mcts.l1_first_iterations)
            if not cur.children:
                break
            cur = max(cur.children, key=lambda c: c.value)
            if self.clock.out_of_time() or cur.value <= 0:
                while not self.terminal(cur) and cur.children:
                    cur = max(cur.children, key=lambda c: c.value)
                break
        return cur


def refine(task: Task, traj: list[ObjectState], opts, settings: SearchSettings) -> list[ObjectState]:
    """Cut long edges so consecutive states are ≤ the refinement distance apart (§8.6)."""
    if not opts.refine_enabled:
        return traj
    step = 1.0 if settings.reference_refine_distance else opts.refine_distance
    metric = task.metric
    out = [traj[0]]
    for prev, s in zip(traj, traj[1:]):
        path = s.path
        last = path[0]
        cut = 0
        for j in range(1, len(path) - 1):
            if metric(last, path[j]) >= step:
                contacts = task.contacts(path[j])
                if settings.reference_refined_modes or prev.mode is None:
                    out.append(ObjectState(path[j], contacts, [], -1, path[cut : j + 1]))
                else:
                    cs = carried_cs(prev.mode, prev.contacts, contacts)
                    feasible = task.modes(contacts)
                    if cs not in feasible:
                        # tracking carried a mode no motion has (one contact of a face separating
                        # while three stay): the mode of the edge's own motion from here instead
                        moving = mode_from_velocity(contacts, relative_twist(path[j], path[-1]))[: len(contacts)]
                        cs = moving if moving in feasible else cs
                    out.append(ObjectState(path[j], contacts, [cs], 0, path[cut : j + 1]))
                last, cut = path[j], j
        out.append(replace(s, path=path[cut:]))
    return out


def carried_cs(mode: tuple[int, ...], before: Contacts, now: Contacts) -> tuple[int, ...]:
    """The edge's cs mode read at a state inside the edge: each contact takes the value of the
    contact it continues (Level 2's tracking), a new one is contacting.

    Without it (the reference) a refined state has no mode, so Level 2 holds every contact
    there — a block lifting off the table mid-edge cannot be carried although the RRT carried it.
    """
    if len(now) == 0:
        return ()
    if len(before) == 0:
        return (0,) * len(now)
    return tuple(int(mode[int(np.argmax(row))]) if row.any() else 0 for row in tracked(now, before))
