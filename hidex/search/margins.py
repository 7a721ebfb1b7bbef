"""Per-step robustness margins of a contact sequence along an object trajectory.

For each timestep t with finger set F (Level 2's state) the step's check is asked again with
less friction and with disturbances (``hidex.mechanics.margins``): the motion from t to t + 1
with F and the environment in the step's mode, and — where fingers relocate at t — the
holding of the object still by the fingers that stay. The plan's margin is its weakest step.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from hidex.mechanics.constraints import Generators, environment_generators, sticking_generators
from hidex.mechanics.margins import WRENCH_MARGIN_CAP, disturbance_directions, friction_margin, wrench_margin
from hidex.search.fingers import FingerSet, relocating, staying
from hidex.search.mechanics_model import finger_columns


@dataclass(frozen=True)
class StepMargin:
    """How much one step tolerates; ``holding_*`` are None where no finger relocates at the step."""

    friction: float
    wrench: float
    holding_friction: float | None = None
    holding_wrench: float | None = None

    @property
    def weakest_friction(self) -> float:
        return self.friction if self.holding_friction is None else min(self.friction, self.holding_friction)

    @property
    def weakest_wrench(self) -> float:
        return self.wrench if self.holding_wrench is None else min(self.wrench, self.holding_wrench)


@dataclass(frozen=True)
class PlanMargin:
    """The weakest step's margins (friction, wrench), and at which steps they are."""

    friction: float
    wrench: float
    friction_step: int
    wrench_step: int

    def to_json(self) -> dict:
        return asdict(self)


def weakest(margins: list[StepMargin]) -> PlanMargin:
    f = [m.weakest_friction for m in margins]
    w = [m.weakest_wrench for m in margins]
    i, j = int(np.argmin(f)), int(np.argmin(w))
    return PlanMargin(float(f[i]), float(w[j]), i, j)


class Margins:
    """The margins of finger sets along one Level-2 trajectory, memoised per (fingers, t, holding).

    The friction margin costs a few NNLS problems, the wrench margin one LP over twelve
    directions, so Level 2 asks the first of every candidate relocation and the second only of
    the relocations of complete contact sequences. ``with_wrench=False``: ``step`` reports no
    wrench margin (0) and never solves for one.
    """

    def __init__(self, l2, with_wrench: bool = True):
        self.l2 = l2
        self.task = l2.task
        self.with_wrench = with_wrench
        weight = float(np.linalg.norm(self.task.scenario.object.weight[:3])) or 1.0
        self.directions = disturbance_directions(weight, self.task.characteristic_length)
        self._friction: dict[tuple, float] = {}
        self._wrench: dict[tuple, float] = {}

    # ---- generators with a fraction κ of friction ----
    def _columns(self, fingers: FingerSet, pose: np.ndarray, contacts, mode, twist,
                 kappa: float) -> tuple[Generators, list[slice]]:
        task = self.task
        along = task.sliding_twist(mode, twist, len(contacts))
        parts = [environment_generators(contacts, mode, task.mu_env, kappa * task.mu_env, along)]
        for k, i in enumerate(fingers):
            if i >= 0:
                p, n = task.finger_contacts(k, i, pose)
                parts.append(sticking_generators(p, n, kappa * task.mu_robot))
        offset, owners = len(contacts), [parts[0].owner]
        for g in parts[1:]:
            owners.append(g.owner + offset)
            offset += int(g.owner.max()) + 1 if len(g.owner) else 0
        gens = Generators(np.hstack([g.wrenches for g in parts]), np.vstack([g.forces for g in parts]),
                          np.concatenate(owners))
        return gens, finger_columns([g.wrenches.shape[1] for g in parts])

    def _question(self, t: int, holding: bool):
        """(contacts, mode, twist, external wrench) of step t's check: its motion, or holding the
        object still with the environment sticking."""
        task, st = self.task, self.l2.steps[t]
        contacts = self.l2.traj[t].contacts
        if holding:
            mode, twist = (0,) * (3 * len(contacts)), np.zeros(6)
        else:
            mode, twist = task.mechanics_model.motion_mode(st.qs_mode, st.qd_mode, st.twist), st.twist
        return contacts, mode, twist, task.external_wrench(st.pose)

    def friction(self, fingers: FingerSet, t: int, holding: bool) -> float:
        """The friction margin of ``fingers`` at step t (in motion, or ``holding`` it still)."""
        key = (fingers, t, holding)
        hit = self._friction.get(key)
        if hit is not None:
            return hit
        task, pose = self.task, self.l2.steps[t].pose
        contacts, mode, twist, f_ext = self._question(t, holding)
        g0, groups = self._columns(fingers, pose, contacts, mode, twist, 0.0)
        g1, _ = self._columns(fingers, pose, contacts, mode, twist, 1.0)
        holds = task.mechanics_model.friction_test(task, g0, g1, groups, contacts, mode, f_ext, twist)
        self._friction[key] = hit = friction_margin(holds)
        return hit

    def wrench(self, fingers: FingerSet, t: int, holding: bool) -> float:
        """The wrench margin of ``fingers`` at step t (in motion, or ``holding`` it still), weights."""
        key = (fingers, t, holding)
        hit = self._wrench.get(key)
        if hit is not None:
            return hit
        contacts, mode, twist, f_ext = self._question(t, holding)
        g1, groups = self._columns(fingers, self.l2.steps[t].pose, contacts, mode, twist, 1.0)
        self._wrench[key] = hit = wrench_margin(g1.wrenches, f_ext, self.directions, groups,
                                                self.task.max_finger_force)
        return hit

    def step(self, fingers: FingerSet, t: int, before: FingerSet | None) -> StepMargin:
        """The margins of step t held by ``fingers``, having come from ``before`` (None: no change)."""
        if not self.task.mechanics_model.checks_forces:
            return StepMargin(1.0, WRENCH_MARGIN_CAP)

        def both(f: FingerSet, holding: bool) -> tuple[float, float]:
            return self.friction(f, t, holding), self.wrench(f, t, holding) if self.with_wrench else 0.0

        fm, wm = both(fingers, False)
        if before is None or not relocating(before, fingers):
            return StepMargin(fm, wm)
        return StepMargin(fm, wm, *both(staying(before, fingers), True))

    def along(self, fingers_per_step: list[FingerSet], initial: FingerSet) -> list[StepMargin]:
        out = []
        for t, f in enumerate(fingers_per_step):
            before = fingers_per_step[t - 1] if t > 0 else initial
            out.append(self.step(f, t, before if f != before else None))
        return out
