"""The "w/o relocation selection" Level 2 of paper Fig. 5 (docs/algorithm.md §9.7).

The common practice HiDex compares against: plan a finger set for *every* timestep. A
node (t, F) holds the fingers F during the motion from t to t + 1; every action advances
one timestep (the root sits at t = −1 with the scenario's initial fingers, so the first
action places the fingers for t = 0). New actions are the first of ≤ ``level2_candidates`` uniform finger
sets that passes the same predicates as HiDex's Level 2 (``finger_valid`` at the new
timestep, ``transition_valid`` from the parent's fingers), so both variants search the
same feasible space and only the action structure differs. Terminal at t = T − 1; the
reward is σ(10.80772595·x − 4.59511985) with x = total finger change / T.

How long it searches: the reference stops it early once a terminal path changes fingers
less than 1.1 times (a single placement, the optimum) and its ``max_time`` is a no-op
(shadowed), so in effect it runs until it finds the optimum. Here ``search`` grows the
tree from the root (MCTS iterations in rounds of the given budgets) until that optimum
appears or the task's clock runs out, and returns the best terminal node found: its
planning time is the time to reach the plan quality HiDex's relocation Level 2 gets on
the same trajectory, which is what paper Fig. 5 compares.

Subclassing ``Level2`` keeps the memoised predicates, the UCB selection and the
grow/search skeleton identical between the two variants.
"""

from __future__ import annotations

from dataclasses import replace

from hidex.search import rewards
from hidex.search.fingers import FingerSet
from hidex.search.level2 import L2Node, Level2
from hidex.search.states import ObjectState, SearchSettings
from hidex.search.task import Task

BASELINE_ETA = 0.2  # the η of the paper's Fig. 5 experiment
OPTIMAL_CHANGE = 1.1  # total finger change below this = one placement, nothing better exists


class Level2Baseline(Level2):
    def __init__(self, task: Task, trajectory: list[ObjectState], settings: SearchSettings):
        # One tree level per timestep: the depth cap must not cut a path short.
        depth = max(settings.level2_max_depth, len(trajectory) + 1)
        super().__init__(task, trajectory, replace(settings, level2_max_depth=depth))
        self.root = L2Node(t=-1, fingers=task.initial_fingers)
        self.optimal_found = False

    # A node's fingers are only claimed for its own timestep.
    def t_max(self, n: L2Node) -> int:
        return n.t

    def terminal(self, n: L2Node) -> bool:
        return n.t >= self.T - 1

    def sample_action(self, n: L2Node) -> tuple[int, FingerSet] | None:
        t = n.t + 1
        free = self.free_positions([(m.t, m.fingers) for m in n.path()])
        for f in self.task.uniform.draw_many(self.rng, self.s.level2_candidates):
            if self.finger_valid(f, t) and self.transition_valid(n.fingers, f, t, free):
                return t, f
        return None

    def score(self, path: list[L2Node]) -> float:
        return rewards.baseline_level2(self.total_finger_change(path) / self.T)

    def evaluate(self, n: L2Node) -> float:
        r = super().evaluate(n)
        if r > 0 and self.total_finger_change(n.path()) < OPTIMAL_CHANGE:
            self.optimal_found = True
        return r

    def grow(self, start: L2Node, budget: int) -> None:
        for _ in range(budget):
            if self.optimal_found:
                return
            super().grow(start, 1)

    def search(self, first_budget: int, budget: int, start: L2Node | None = None) -> L2Node:
        root = start or self.root
        self.grow(root, first_budget)
        while not self.optimal_found and not self.task.clock.out_of_time():
            self.grow(root, budget)
        return self._best_terminal(root)

    def _best_terminal(self, root: L2Node) -> L2Node:
        best, best_score = root, 0.0
        stack = [root]
        while stack:
            n = stack.pop()
            stack.extend(n.children.values())
            if self.terminal(n) and n.value > best_score:
                best, best_score = n, n.value
        return best


def baseline_settings(settings: SearchSettings | None = None) -> SearchSettings:
    """The Fig. 5 baseline's knobs: η = 0.2, per-timestep mode."""
    return replace(settings or SearchSettings(), eta_level2=BASELINE_ETA)
