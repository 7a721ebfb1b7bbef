"""Level 2: robot contact relocations along a fixed object trajectory (docs/algorithm.md §9).

State (t, F): from timestep t the fingers touch the surface points F. An action
(t_c, F') relocates to F' at t_c. Feasibility predicates (kinematics, collision,
relocation, force) are memoised per trajectory: every node asks them again for the same
(F, t). ``max_forward`` gives t_max, the last timestep the current fingers can carry the
object to; new actions pick t_c ≤ t_max + 1 with the paper's eq. (6) weights.
"""

from __future__ import annotations

import math
from itertools import combinations
from dataclasses import dataclass, field

import numpy as np

from hidex.contact.modes import (
    all_sticking,
    conservative_cs,
    conservative_mode_from_velocity,
    mode_from_velocity,
    with_cs,
)
from hidex.geometry.pose import relative_twist
from hidex.mechanics.projection import project_velocity
from hidex.search import rewards
from hidex.search.fingers import FingerSet, changed_fingers, distinct, relocating, staying
from hidex.search.margins import Margins
from hidex.search.fingers import free as free_fingers
from hidex.search.rewards import Level1Features, Level2Features
from hidex.search.states import ObjectState, SearchSettings
from hidex.search.task import Task

L2_TRACK = (0.25, 0.3)  # contact tracking (distance, cos) for the conservative cs reading
GOAL_FINGER_THRESHOLD = 1.0
MIN_STEP_TWIST = 1e-6
STICKING_READ = 0.05  # a step this close (relative) to its sticking projection is a sticking step
# Robustness as an objective (``SearchSettings.robust_objective``): a relocation whose staying
# fingers hold the object still with less than this friction margin (1 − the fraction of μ they
# need, hidex.search.margins) scores less; in physics such holds let the object fall while the
# other fingers move (docs/simulation.md, robustness margins).
HOLDING_TARGET = 0.5
# ... and whose hold resists less than this disturbance (object weights, or weight × characteristic
# length), in any direction: a hold balanced on an edge tips at the first push
HOLDING_WRENCH_TARGET = 0.5
ROBUST_FLOOR = 0.25


@dataclass(eq=False)
class L2Node:
    t: int
    fingers: FingerSet
    parent: "L2Node | None" = None
    t_max: int | None = None
    reach: int = -1  # the furthest t_max in this subtree: progress where no sequence is complete yet
    exhausted: bool = False  # a full scan of its admissible timesteps found no valid action
    value: float = 0.0
    visits: int = 0
    children: dict[tuple[int, FingerSet], "L2Node"] = field(default_factory=dict)

    def path(self) -> list["L2Node"]:
        out = []
        n: L2Node | None = self
        while n is not None:
            out.append(n)
            n = n.parent
        return out[::-1]


@dataclass(frozen=True)
class _Step:
    """What the predicates need at timestep t, precomputed once per trajectory."""

    pose: np.ndarray
    next_pose: np.ndarray | None
    twist: np.ndarray
    qs_mode: tuple[int, ...]
    qd_mode: tuple[int, ...]
    next_twist: np.ndarray | None  # Δ(pose_t, pose_t+1) for the relocation check


class Level2:
    def __init__(self, task: Task, trajectory: list[ObjectState], settings: SearchSettings,
                 goal_fingertips: list[np.ndarray | None] | None = None):
        self.task = task
        self.traj = trajectory
        self.T = len(trajectory)
        self.s = settings
        self.rng = task.rng
        self.goal_fingertips = goal_fingertips
        self.steps = [self._step(t) for t in range(self.T)]
        self._valid: dict[tuple[FingerSet, int], bool] = {}
        self._transition: dict[tuple, bool] = {}
        self._releases: dict[tuple[int, int, int], np.ndarray | None] = {}
        self._clear: dict[tuple, bool] = {}
        # The fingers start where the scenario puts them (fixing B14: the reference ignores it).
        self.root = L2Node(t=0, fingers=task.initial_fingers)
        self.nodes = 1
        self.margins = Margins(self, with_wrench=False)

    # ---- per-timestep data (§9.5 finger_valid: the pose, the mode and the twist) ----
    def _step(self, t: int) -> _Step:
        s = self.traj[t]
        k = len(s.contacts)
        if t < self.T - 1:
            nxt = self.traj[t + 1]
            # The state's mode is the one its edge was integrated and checked in; the reference
            # reads a contact as separating only where contact tracking also sees it leave, which
            # asks a sliding contact the RRT never had (block_flip: a third of its paths failed so).
            ref = s.mode
            if ref is None:
                ref = (0,) * k
            elif self.s.reference_refined_modes:
                ref = conservative_cs(ref, _cs_from_tracking(s.contacts, nxt.contacts))
            target = nxt.path[1] if len(nxt.path) > 1 else nxt.pose
            twist = relative_twist(s.pose, target)
            next_pose, next_twist = nxt.pose, relative_twist(s.pose, nxt.pose)
            if not self.s.reference_check_twists:
                twist, next_twist = self._check_twists(s, ref, twist, next_twist)
        else:
            ref, twist, next_pose, next_twist = (0,) * k, np.zeros(6), None, None
        qs = conservative_mode_from_velocity(s.contacts, ref, twist)
        qd = with_cs(mode_from_velocity(s.contacts, twist), ref)
        return _Step(s.pose, next_pose, twist, qs, qd, next_twist)

    def _check_twists(self, s: ObjectState, ref: tuple[int, ...], twist: np.ndarray,
                      next_twist: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The step's twists as the RRT asked them. The integrator moved along the mode's velocity
        cone and corrected drift off the held contacts afterwards; the pose difference carries that
        correction, which reads as separating or turns sliding into sticking, so take the cone's
        motion; and both at the force checks' length (``Task.check_twist``)."""
        if len(s.contacts):
            # A motion the RRT integrated sticking differs from its sticking projection by the drift
            # correction only; read it as sticking, else rounding flags a "sliding" contact.
            stick = project_velocity(twist, s.contacts, all_sticking(ref))
            along = project_velocity(twist, s.contacts, ref)
            size = float(np.linalg.norm(twist))
            if float(np.linalg.norm(stick - twist)) <= STICKING_READ * size and float(np.linalg.norm(stick)) > MIN_STEP_TWIST:
                twist = stick
            elif float(np.linalg.norm(along)) > MIN_STEP_TWIST:
                twist = along
        if float(np.linalg.norm(twist)) > MIN_STEP_TWIST:
            twist = self.task.check_twist(twist)
        return twist, self.task.check_twist(next_twist)

    # ---- predicates ----
    def finger_valid(self, fingers: FingerSet, t: int) -> bool:
        """Can ``fingers`` hold the object during the motion from t to t + 1?"""
        key = (fingers, t)
        hit = self._valid.get(key)
        if hit is not None:
            return hit
        st = self.steps[t]
        task = self.task
        ok = task.robot_feasible(fingers, st.pose) and (
            st.next_pose is None or task.robot_feasible(fingers, st.next_pose)
        )
        if ok:
            contacts = self.traj[t].contacts
            mode = task.mechanics_model.motion_mode(st.qs_mode, st.qd_mode, st.twist)
            ok = task.mechanics(fingers, st.pose, contacts, mode, st.twist)
        self._valid[key] = ok
        return ok

    def max_forward(self, fingers: FingerSet, t: int) -> int:
        """The last timestep τ ≥ t such that ``fingers`` are valid at every u in t..τ (t - 1 if none)."""
        u = t
        while u < self.T and self.finger_valid(fingers, u):
            u += 1
        return u - 1

    def transition_valid(self, before: FingerSet, after: FingerSet, t: int,
                         free: tuple[np.ndarray | None, ...] | None = None) -> bool:
        """Relocation at t: the staying fingers hold the object (env sticking) and movers have a path.

        ``free`` gives each free finger's world position (``free_positions``); a finger arriving
        starts from there, exactly as the execution moves it. None: free fingers are parked.
        """
        leaving = relocating(before, after)
        # Fingers placed at t = 0 are there before the motion starts (the execution's lead-in brings
        # them); a finger arriving later flies in from where it is.
        arriving = [k for k, (a, b) in enumerate(zip(before, after)) if a < 0 <= b] if t > 0 else []
        if not leaving and not (arriving and self.s.check_relocation_paths):
            return True
        starts = tuple(None if free is None or free[k] is None else tuple(np.round(free[k], 9)) for k in arriving)
        key = (before, after, t, starts)
        hit = self._transition.get(key)
        if hit is not None:
            return hit
        st = self.steps[t]
        ok = True
        if leaving:
            ok = self.task.relocation_feasible(staying(before, after), st.pose, self.traj[t].contacts, st.next_twist)
        if ok and self.s.check_relocation_paths:
            ok = self._paths_exist(before, after, t, free)
        self._transition[key] = ok
        return ok

    def _paths_exist(self, before: FingerSet, after: FingerSet, t: int, free) -> bool:
        """Every finger that changes has a free-space path (the robot model's, as the execution plans it)."""
        pose = self.steps[t].pose
        return all(
            self.task.finger_moves(pose, k, a, b, None if free is None else free[k])
            for k, (a, b) in enumerate(zip(before, after))
            if a != b and not (a < 0 and t == 0)
        )

    def free_positions(self, history: list[tuple[int, FingerSet]]) -> tuple[np.ndarray | None, ...]:
        """Where each finger is after the actions ``history`` [(t, fingers), …]: for a free finger the
        end of its last release path (it holds that world position while the object moves), None if
        it never touched the object (parked) or is on the object now."""
        task = self.task
        out: list[np.ndarray | None] = [None] * task.n_fingers
        for (_, a), (t, b) in zip(history, history[1:]):
            for k in range(task.n_fingers):
                if a[k] >= 0 > b[k]:
                    out[k] = self._release_end(k, a[k], t)
                elif b[k] >= 0:
                    out[k] = None
        return tuple(out)

    def free_positions_at(self, n: L2Node) -> tuple[np.ndarray | None, ...]:
        """``free_positions`` after the actions that lead to ``n``."""
        return self.free_positions([(0, free_fingers(self.task.n_fingers))] + [(m.t, m.fingers) for m in n.path()])

    def _release_end(self, finger: int, point: int, t: int) -> np.ndarray | None:
        key = (finger, point, t)
        if key not in self._releases:
            self._releases[key] = self.task.release_end(self.steps[t].pose, finger, point)
        return self._releases[key]

    # ---- node helpers ----
    def t_max(self, n: L2Node) -> int:
        if n.t_max is None:
            n.t_max = self.max_forward(n.fingers, n.t)
            if self.s.check_free_fingers and n.t_max >= n.t:
                n.t_max = self._free_fingers_clear_until(n, n.t_max)
        return n.t_max

    def _free_fingers_clear_until(self, n: L2Node, tau: int) -> int:
        """``tau`` cut where a finger off the object — held where its release left it, or parked —
        is in the moving object's way (the execution's pre-flight refuses such a plan)."""
        free = self.free_positions_at(n)
        parks = self.task.park_positions
        for k in range(self.task.n_fingers):
            if n.fingers[k] >= 0:
                continue
            where = free[k] if free[k] is not None else (None if parks is None else parks[k])
            if where is None:
                continue
            for u in range(n.t, min(tau, self.T - 2) + 1):
                if not self._stays_clear(k, where, u):
                    tau = u - 1
                    break
        return tau

    def _stays_clear(self, finger: int, where: np.ndarray, u: int) -> bool:
        """The free finger at world ``where`` misses the object along the motion u → u + 1."""
        key = (finger, tuple(np.round(where, 9)), u)
        hit = self._clear.get(key)
        if hit is None:
            hit = not any(self.task.free_finger_collides(pose, finger, where) for pose in self.traj[u + 1].path)
            self._clear[key] = hit
        return hit

    def terminal(self, n: L2Node) -> bool:
        if n.t >= self.T - 1:
            return True
        if n.parent is not None and self.t_max(n) < n.t:
            # invalid: its fingers cannot carry the object from its own timestep (§9.5); relocating
            # again at that timestep would hide a relocation nobody checked (release + arrival
            # instead of the contact-to-contact move the execution makes)
            return True
        if self.t_max(n) == self.T - 1:
            return self.goal_fingertips is None or self._goal_distance(n.fingers) < GOAL_FINGER_THRESHOLD
        return False

    def reached_end(self, n: L2Node) -> bool:
        return self.t_max(n) == self.T - 1

    # ---- weights (§9.3) ----
    def grasp_measure(self, fingers: FingerSet, t: int) -> float:
        return float(self._grasp_measures([fingers], t)[0])

    def _goal_distance(self, fingers: FingerSet) -> float:
        return float(self._goal_distances([fingers])[0])

    def _points_of(self, sets: list[FingerSet]) -> tuple[np.ndarray, np.ndarray]:
        """(S, n, 3) surface points of each set's fingers (0 for free ones) and the (S, n) active mask."""
        idx = np.asarray(sets, dtype=int).reshape(len(sets), self.task.n_fingers)
        on = idx >= 0
        return np.where(on[..., None], self.task.surface_points[np.maximum(idx, 0)], 0.0), on

    def _grasp_measures(self, sets: list[FingerSet], t: int) -> np.ndarray:
        """Distance of the centroid of each set's finger points and the env contacts at t from the
        object origin, over the grasp measure length (0 with no point at all)."""
        pts, on = self._points_of(sets)
        env = self.traj[t].contacts.points
        count = on.sum(axis=1) + len(env)
        centroid = (pts.sum(axis=1) + env.sum(axis=0)) / np.maximum(count, 1)[:, None]
        length = self.task.scenario.planner.grasp_measure_length
        return np.where(count > 0, np.linalg.norm(centroid, axis=1) / length, 0.0)

    def _goal_distances(self, sets: list[FingerSet]) -> np.ndarray:
        """Mean distance of each set's finger points (a free finger: the origin) from the reference fingertips."""
        pts, _ = self._points_of(sets)
        total = np.zeros(len(sets))
        for k, g in enumerate(self.goal_fingertips or []):
            if g is not None:
                total += np.linalg.norm(pts[:, k] - g, axis=1)
        return total / self.task.n_fingers

    def weights(self, sets: list[FingerSet], t: int) -> np.ndarray:
        """The eq. (6)/(7) weight of each candidate set at t, vectorised: Level 2 weighs hundreds
        of candidates per draw."""
        if self.goal_fingertips is not None:
            return rewards.sigma_many(4.48413179 * self._goal_distances(sets) - 2.2420659)
        if self.task.scenario.planner.grasp_measure_length <= 0 or t < 0:
            return np.ones(len(sets))
        return rewards.grasp_terms(self._grasp_measures(sets, t))

    # ---- action sampling (§9.4) ----
    def _sample_timestep(self, n: L2Node) -> int:
        tau = self.t_max(n)
        span = tau + 1 - n.t
        if self.rng.random() > 0.5 or span <= 1:
            tc = tau + 1
        else:
            tc = n.t + 1 + int(self.rng.integers(span))
        return min(max(tc, 0), self.T - 1)

    def _candidates(self, n: L2Node, tc: int) -> list[FingerSet]:
        count = self.s.level2_candidates
        if self.task.scenario.planner.level_2_sampler == "inhand":
            return self._inhand_candidates(n.fingers, tc, count)
        if self.s.reference_uniform_draws:
            return self.task.uniform.draw_many(self.rng, count)
        # is_finger_valid asks reach at t and t + 1 first: draw only among what passes it.
        return self.task.uniform.draw_within(self.rng, count, self._reach_through(tc))

    def _reach_through(self, t: int) -> np.ndarray:
        """(fingers, points) bool: finger k can touch point i at step t and at t + 1."""
        st = self.steps[t]
        reach = self.task.reach(st.pose)
        return reach if st.next_pose is None else reach & self.task.reach(st.next_pose)

    def _inhand_candidates(self, current: FingerSet, tc: int, count: int) -> list[FingerSet]:
        """The reference's in-hand sampler (§9.3): keep a subset that can hold, move the others."""
        task = self.task
        nf = task.n_fingers
        pose = self.traj[tc].pose
        nxt = self.traj[min(tc + 1, self.T - 1)].pose
        reach = []
        for k in range(nf):
            a = set(task.points_in_workspace(pose, k).tolist())
            b = set(task.points_in_workspace(nxt, k).tolist())
            reach.append(np.array(sorted(a & b), dtype=int))
        contacts = self.traj[tc].contacts
        sticking = (0,) * (3 * len(contacts))

        def holds(fs: FingerSet) -> bool:
            return task.mechanics(fs, pose, contacts, sticking, np.zeros(6))

        reach_sets = [set(r.tolist()) for r in reach]
        keepers = []
        for size in range(nf):
            for subset in _subsets(nf, size):
                if all(current[k] >= 0 and current[k] in reach_sets[k] for k in subset):
                    kept = tuple(current[k] if k in subset else -1 for k in range(nf))
                    if holds(kept):
                        keepers.append(subset)
        out: list[FingerSet] = []
        rng = self.rng
        for _ in range(count):
            if keepers:
                subset = keepers[int(rng.integers(len(keepers)))]
                draw = []
                for k in range(nf):
                    if k in subset:
                        draw.append(current[k])
                    elif len(reach[k]) == 0 or rng.random() < 0.3:
                        draw.append(-1)
                    else:
                        draw.append(int(reach[k][rng.integers(len(reach[k]))]))
                fs = tuple(draw)
                if distinct(fs):
                    out.append(fs)
                continue
            draw, holding = [], []
            for k in range(nf):
                pts = reach[k]
                if len(pts) == 0:
                    draw.append(-1)
                    holding.append(-1)
                    continue
                c = current[k]
                if c < 0:
                    if rng.random() < 0.8:
                        p = int(pts[rng.integers(len(pts))])
                        draw.append(p)
                        holding.append(p)
                    else:
                        draw.append(-1)
                        holding.append(-1)
                elif c not in reach_sets[k]:
                    if rng.random() < 0.7:
                        draw.append(int(pts[rng.integers(len(pts))]))
                    else:
                        draw.append(-1)
                    holding.append(c)
                else:
                    u = rng.random()
                    if u < 0.7:
                        draw.append(c)
                    elif u < 0.94:
                        draw.append(int(pts[rng.integers(len(pts))]))
                    else:
                        draw.append(-1)
                    holding.append(c)
            fs, hs = tuple(draw), tuple(holding)
            if distinct(fs) and distinct(hs) and holds(fs) and holds(hs):
                out.append(fs)
        return out

    def sample_action(self, n: L2Node) -> tuple[int, FingerSet] | None:
        """A new valid action: the timestep drawn by eq. (6), and when no finger set can relocate
        there, the other admissible timesteps from the latest down (the reference gives up).
        A node where that whole scan found nothing is not scanned again (a dead end costs one
        scan, not one per visit)."""
        if n.exhausted:
            return None
        first = self._sample_timestep(n)
        lowest = 0 if n.parent is None else n.t + 1
        latest = min(self.t_max(n) + 1, self.T - 1)
        for tc in [first] + [u for u in range(latest, lowest - 1, -1) if u != first]:
            action = self._sample_at(n, tc)
            if action is not None:
                return action
        n.exhausted = True
        return None

    def _sample_at(self, n: L2Node, tc: int) -> tuple[int, FingerSet] | None:
        valid = self._valid_actions(n, tc, self.s.level2_reach_candidates)
        if not valid:
            return None
        def rank(f: FingerSet) -> tuple[bool, bool, int]:
            tau = self.max_forward(f, tc)
            holds = not self.s.robust_objective or self.holding_margin(n.fingers, f, tc) >= HOLDING_TARGET
            return self._hands_over(f, tc, tau), holds, tau

        # Of the first valid candidates (in the weighted draw's order), one that can hand the object
        # over where it stops carrying it, then (robust_objective) one whose staying fingers hold the
        # object with margin while the others move here, and of those the one that carries it
        # furthest: fewer relocations and fewer dead ends follow (1 = the reference: the first valid one).
        return tc, max(valid, key=rank)

    def _hands_over(self, fingers: FingerSet, tc: int, tau: int) -> bool:
        """Can ``fingers``, placed at tc and carrying the object to ``tau``, be relocated there?

        At the step where they fail, or the one before, the fingers whose points stay in reach
        must hold the object while the others move. Without this the furthest-reaching set was
        often one that only held with a finger about to leave its workspace, and the committed
        path ended there (Table II, seeds 0–9: 101 of 110 solved, 108 with it).
        """
        if tau >= self.T - 1:
            return True
        for t in (tau + 1, tau):
            if t <= tc:
                continue
            reach = self._reach_through(t)
            staying = tuple(i if i >= 0 and reach[k, i] else -1 for k, i in enumerate(fingers))
            st = self.steps[t]
            if self.task.relocation_feasible(staying, st.pose, self.traj[t].contacts, st.next_twist):
                return True
        return False

    def _valid_actions(self, n: L2Node, tc: int, limit: int) -> list[FingerSet]:
        """Up to ``limit`` valid finger sets to relocate to at tc, in the order of a weighted draw."""
        cands = self._candidates(n, tc)
        if not cands:
            return []
        w = self.weights(cands, tc)
        if not np.all(np.isfinite(w)) or w.sum() <= 0:
            w = np.ones(len(cands))
        order = self.rng.choice(len(cands), size=len(cands), p=w / w.sum())
        tried = list(dict.fromkeys(cands[int(j)] for j in order))
        self._prefetch_reach(tried, tc)
        free = self.free_positions_at(n)
        valid: list[FingerSet] = []
        for f in tried:
            if f != n.fingers and self.finger_valid(f, tc) and self.transition_valid(n.fingers, f, tc, free):
                valid.append(f)
                if len(valid) >= limit:
                    break
        return valid

    def _prefetch_reach(self, sets: list[FingerSet], t: int) -> None:
        """Batch the robot reach/collision checks ``finger_valid`` will ask at t (and t + 1)."""
        unknown = [f for f in sets if (f, t) not in self._valid]
        if not unknown:
            return
        st = self.steps[t]
        self.task.robot_feasible_many(unknown, st.pose)
        if st.next_pose is not None:
            self.task.robot_feasible_many(unknown, st.next_pose)

    # ---- MCTS (§9.4, §9.6) ----
    def select(self, n: L2Node) -> tuple[int, FingerSet] | None:
        eta = self.s.eta_level2
        best, u_max = None, -1.0
        root_n = math.sqrt(n.visits)
        for action, c in n.children.items():
            u = (c.value * c.visits) / (c.visits + 1) + eta * root_n / (1 + c.visits)
            if u > u_max:
                best, u_max = action, u
        if best is not None and eta * root_n < u_max:
            return best
        new = self.sample_action(n)
        return new if new is not None else best

    def child(self, n: L2Node, action: tuple[int, FingerSet]) -> L2Node:
        c = n.children.get(action)
        if c is None:
            c = L2Node(t=action[0], fingers=action[1], parent=n)
            n.children[action] = c
            self.nodes += 1
        return c

    def evaluate(self, n: L2Node) -> float:
        if not self.terminal(n) or not self.reached_end(n):
            return 0.0
        if n.visits > 0:
            return n.value
        return self.score(n.path())

    def grow(self, start: L2Node, budget: int) -> None:
        for _ in range(budget):
            if self.task.clock.out_of_time():
                return
            n = start
            depth = 0
            while not self.terminal(n) and depth < self.s.level2_max_depth:
                depth += 1
                a = self.select(n)
                if a is None:
                    break
                n = self.child(n, a)
                self.t_max(n)
            r = self.evaluate(n)
            reach = self.t_max(n)
            m: L2Node | None = n
            while m is not None:
                m.value = (m.visits * m.value + r) / (m.visits + 1)
                m.visits += 1
                m.reach = max(m.reach, reach)
                m = m.parent

    def search(self, first_budget: int, budget: int, start: L2Node | None = None) -> L2Node:
        cur = start or self.root
        if not self.terminal(cur):
            self.grow(cur, first_budget)
            if cur.children:
                cur = _best_child(cur)
        while not self.terminal(cur):
            self.grow(cur, budget)
            if not cur.children:
                break
            cur = _best_child(cur)
        return cur

    # ---- robustness ----
    def holding_margin(self, before: FingerSet, after: FingerSet, t: int) -> float:
        """The friction margin with which the fingers that stay hold the object still while the
        others relocate from ``before`` to ``after`` at t (1 when none relocates or no force is checked)."""
        if not relocating(before, after) or not self.task.mechanics_model.checks_forces:
            return 1.0
        return self.margins.friction(staying(before, after), t, True)

    def holding_robustness(self, before: FingerSet, after: FingerSet, t: int) -> float:
        """How well the fingers that stay hold the object while the others relocate: their friction
        margin against HOLDING_TARGET and their wrench margin against HOLDING_WRENCH_TARGET, the
        weaker of the two, in [0, 1] (1 when none relocates or no force is checked)."""
        if not relocating(before, after) or not self.task.mechanics_model.checks_forces:
            return 1.0
        held = staying(before, after)
        friction = self.margins.friction(held, t, True) / HOLDING_TARGET
        return min(1.0, friction, self.margins.wrench(held, t, True) / HOLDING_WRENCH_TARGET)

    def path_margin(self, path: list[L2Node]) -> float:
        """A contact sequence's weakest hold: the least ``holding_robustness`` over its relocations."""
        return min((self.holding_robustness(a.fingers, b.fingers, b.t) for a, b in zip(path, path[1:]) if b.t > 0),
                   default=1.0)

    # ---- features and rewards (§10) ----
    def total_finger_change(self, path: list[L2Node]) -> float:
        nf = self.task.n_fingers
        return sum(changed_fingers(a.fingers, b.fingers) for a, b in zip(path, path[1:])) / nf

    def level2_features(self, path: list[L2Node]) -> Level2Features:
        t_last = max(self.t_max(path[-1]), 1)
        ratio = self.total_finger_change(path) / t_last
        if self.task.scenario.planner.grasp_measure_length > 0 and len(path) > 1:
            grasp = sum(self.grasp_measure(n.fingers, n.t) for n in path[1:]) / (len(path) - 1)
        else:
            grasp = -1.0
        goal = -1.0
        if self.goal_fingertips is not None:
            dists = [self._goal_distance(n.fingers) * self.task.n_fingers for n in path]
            goal = (sum(dists) + len(path) * dists[-1]) / self.task.n_fingers / (2 * len(path))
        return Level2Features(ratio, grasp, goal)

    def score(self, path: list[L2Node]) -> float:
        opts = self.task.scenario.planner
        l2 = self.level2_features(path)
        if self.s.reference_reward_wiring:
            l1 = level1_features(self.task, self.traj, self.total_finger_change(path) / max(self.t_max(path[-1]), 1))
            reward = rewards.reference_level2_score(opts.level_1_reward, opts.level_2_reward, l1, l2)
        else:
            reward = rewards.LEVEL2_REWARDS[opts.level_2_reward](l2)
        return reward * robust_factor(self.path_margin(path)) if self.s.robust_objective else reward


def fingers_per_step(path: list[L2Node], T: int) -> list[FingerSet]:
    """The finger set in force at each timestep: the last action with t_c ≤ t."""
    out: list[FingerSet] = []
    j = 0
    for t in range(T):
        while j + 1 < len(path) and path[j + 1].t <= t:
            j += 1
        out.append(path[j].fingers)
    return out


def robust_factor(robustness: float) -> float:
    """What a contact sequence's weakest hold (``Level2.path_margin``, in [0, 1]) does to its
    reward: full reward for a firm hold, down to ``ROBUST_FLOOR`` of it for one on the cones' edges."""
    return ROBUST_FLOOR + (1.0 - ROBUST_FLOOR) * min(1.0, max(robustness, 0.0))


def level1_features(task: Task, traj: list[ObjectState], finger_change_ratio: float) -> Level1Features:
    """Level-1 features of an object trajectory and a finger-change ratio (§10.2)."""
    poses = [s.pose for s in traj]
    travel = sum(task.metric(a, b) for a, b in zip(poses, poses[1:]))
    direct = task.metric(task.scenario.start, task.scenario.goal.pose)
    env_changes = sum(1 for a, b in zip(traj, traj[1:]) if len(a.contacts) != len(b.contacts))
    return Level1Features(travel / max(direct, 1e-9), float(len(traj)), finger_change_ratio, float(env_changes))


def tracked(a, b) -> np.ndarray:
    """(len a, len b) bool: contact i of ``a`` continues as contact j of ``b`` (Level 2's tracking)."""
    close = np.linalg.norm(a.points[:, None, :] - b.points[None, :, :], axis=2) < L2_TRACK[0]
    return close & (a.normals @ b.normals.T > L2_TRACK[1])


def _cs_from_tracking(a, b) -> tuple[int, ...]:
    """Per contact of ``a``: 0 if it is still there in ``b``, else 1."""
    if len(a) == 0:
        return ()
    if len(b) == 0:
        return (1,) * len(a)
    return tuple(0 if row.any() else 1 for row in tracked(a, b))


def _best_child(n: L2Node) -> L2Node:
    """The child to commit to: the best value; among equals (all 0 before any sequence is
    complete), the one whose subtree got furthest along the trajectory."""
    return max(n.children.values(), key=lambda c: (c.value, c.reach))


def _subsets(n: int, size: int) -> list[set[int]]:
    return [set(c) for c in combinations(range(n), size)]

