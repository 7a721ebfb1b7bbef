"""The task mechanics as a strategy, chosen once from the scenario's ``dynamics``.

Level 1, the RRT, Level 2, Level 3's margins and the verifier ask the model questions —
does this finger set hold the object in this mode, may the others relocate, which mode does
a step's check use, how does a rollout end at the goal — instead of comparing the
``dynamics`` string, so a new model is one class here (docs/architecture.md, "Adding a
mechanics model"). The checks assemble their wrench generators from the ``Task`` (memoised
there); the solvers are in ``hidex.mechanics``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from hidex.geometry.pose import limit_step
from hidex.mechanics.constraints import Generators
from hidex.mechanics.forces import H_TIME, ForceProblem, balances, balances_within, force_closure, quasidynamic_with
from hidex.mechanics.margins import quasistatic_holds
from hidex.scene.types import Contacts

if TYPE_CHECKING:  # the Task chooses its model: a runtime import would be a cycle
    from hidex.search.fingers import FingerSet
    from hidex.search.task import Task

RELOCATION_H_TIME = 1.0  # the quasidynamic relocation check's time step (s)
MIN_CHECK_TWIST = 1e-6  # weighted norm below which a desired twist is "at rest" and left as it is
AT_REST = 1e-6  # a step's twist shorter than this is a step at rest: its check is the quasistatic one


def finger_columns(widths: list[int]) -> list[slice]:
    """Each finger's columns in a generator stack of blocks this wide: the environment's first, then
    one per held finger (the groups a finger force bound sums over)."""
    ends = np.cumsum(widths)
    return [slice(int(a), int(b)) for a, b in zip(ends[:-1], ends[1:])]


def sticking(contacts: Contacts) -> tuple[int, ...]:
    """The full mode with every environment contact sticking (a relocation's hold)."""
    return (0,) * (3 * len(contacts))


class Mechanics:
    """One mechanics model: the questions the search and the verifier ask of it.

    The defaults are a static model's (the object must be held in balance, at rest or in
    motion); the subclasses override what differs.
    """

    name: ClassVar[str]
    # False: any finger set holds the object (no force is checked, no margin is measured).
    checks_forces: ClassVar[bool] = True
    # One balance over every reachable point at once decides whether any finger set can hold the
    # object (a subset's force cone lies inside the union's): Task.pruning_check asks it first.
    prunes_by_union: ClassVar[bool] = False
    # The RRT extends a node that only grazes the goal region once more toward the goal, so the
    # plan does not end on the tolerance's edge (SearchSettings.finish_fraction).
    finishes_at_goal: ClassVar[bool] = False
    # A node can enter the goal region mid-motion, so with SearchSettings.rest_at_goal the RRT
    # asks that some finger set holds it at rest there.
    arrives_moving: ClassVar[bool] = False
    # What the wrench left over does: False, nothing (the forces must balance); True, it moves
    # the object (the verifier's relaxed balance and its motion check).
    moves_unbalanced: ClassVar[bool] = False

    def holds(self, task: Task, fingers: FingerSet, pose: np.ndarray, contacts: Contacts,
              mode: tuple[int, ...], twist: np.ndarray, h_time: float) -> bool:
        """Can ``fingers`` with the environment in ``mode`` move the object along ``twist`` at ``pose``?"""
        raise NotImplementedError

    def relocation_holds(self, task: Task, holding: FingerSet, pose: np.ndarray, contacts: Contacts,
                         next_twist: np.ndarray | None) -> bool:
        """Can the fingers ``holding`` hold the object, the environment sticking, while the others
        move? ``next_twist`` is the motion to the next step (None at the last one)."""
        return task.mechanics(holding, pose, contacts, sticking(contacts), np.zeros(6))

    def motion_mode(self, qs_mode: tuple[int, ...], qd_mode: tuple[int, ...], twist: np.ndarray) -> tuple[int, ...]:
        """The full mode a step's check uses: the conservative (quasistatic) reading of the motion."""
        return qs_mode

    def verified_modes(self, qs_mode: tuple[int, ...], qd_mode: tuple[int, ...]) -> list[tuple[int, ...]]:
        """The full modes in which the verifier accepts a step's fixed forces."""
        return [qs_mode]

    def forces_optional(self, all_missing: bool) -> bool:
        """May a plan give a held finger no force (``all_missing``: it gives none of them any)?"""
        return False

    def check_twist(self, xi: np.ndarray, step: float, length: float) -> np.ndarray:
        """A desired twist as the force checks take it: at most ``step`` long (``Task.check_twist``)."""
        return limit_step(xi, step, length)

    def friction_test(self, task: Task, g0: Generators, g1: Generators, groups: list[slice], contacts: Contacts,
                      mode: tuple[int, ...], f_ext: np.ndarray, twist: np.ndarray) -> Callable[[float], bool]:
        """Does the step's check pass with a fraction κ of friction (generators ``g0`` at κ = 0,
        ``g1`` at κ = 1)? For ``hidex.mechanics.margins.friction_margin``."""
        return quasistatic_holds(g0.wrenches, g1.wrenches, f_ext, groups, task.max_finger_force)


class Quasistatic(Mechanics):
    """The object is in balance at every instant: environment and finger forces against gravity."""

    name = "quasistatic"
    prunes_by_union = True
    finishes_at_goal = True

    def holds(self, task, fingers, pose, contacts, mode, twist, h_time):
        env = task.env_wrenches(contacts, mode, twist)
        finger_wrenches, _, _, widths = task.fingers_stack(fingers, pose)
        W, f_ext = np.hstack((env, finger_wrenches)), task.external_wrench(pose)
        if task.max_finger_force > 0 and widths:
            return balances_within(W, f_ext, finger_columns([env.shape[1], *widths]), task.max_finger_force)
        return balances(W, f_ext)


class Quasidynamic(Mechanics):
    """The wrench left over accelerates the object over one time step: the motion it gives must
    follow the desired twist (docs/mechanics.md), so the twist's length matters."""

    name = "quasidynamic"
    arrives_moving = True
    moves_unbalanced = True

    def holds(self, task, fingers, pose, contacts, mode, twist, h_time):
        gens, columns = task.all_generators(fingers, pose, contacts, mode, twist)
        return self._follows(task, gens, columns, contacts, mode, task.external_wrench(pose), twist, h_time)

    @staticmethod
    def _follows(task: Task, gens: Generators, groups: list[slice], contacts: Contacts, mode: tuple[int, ...],
                 f_ext: np.ndarray, twist: np.ndarray, h_time: float = H_TIME) -> bool:
        """The quasidynamic check of these generators (the step check and the friction margin's
        bisection both ask it)."""
        opts = task.scenario.planner.rrt
        return quasidynamic_with(gens, contacts, mode, f_ext, twist, task.scenario.object.inertia,
                                 opts.weight_translation, opts.weight_rotation, h_time, finger_groups=groups,
                                 finger_bound=task.max_finger_force)

    def relocation_holds(self, task, holding, pose, contacts, next_twist):
        if next_twist is None:  # the last timestep: nothing moves on
            return True
        return task.mechanics(holding, pose, contacts, sticking(contacts), next_twist, RELOCATION_H_TIME)

    def motion_mode(self, qs_mode, qd_mode, twist):
        return qs_mode if float(np.linalg.norm(twist)) < AT_REST else qd_mode

    def verified_modes(self, qs_mode, qd_mode):
        return list(dict.fromkeys([qs_mode, qd_mode]))

    def forces_optional(self, all_missing):
        return all_missing  # a motion under gravity alone

    def check_twist(self, xi, step, length):
        """Exactly one step long: an extension's truncated last step, or a refined state just short
        of an RRT node, would otherwise ask a slower motion than the one checked."""
        norm = float(np.linalg.norm(np.concatenate((length * xi[:3], xi[3:]))))
        if norm > MIN_CHECK_TWIST:
            return xi * (step / norm)
        return super().check_twist(xi, step, length)

    def friction_test(self, task, g0, g1, groups, contacts, mode, f_ext, twist):
        if float(np.linalg.norm(twist)) < AT_REST:
            return super().friction_test(task, g0, g1, groups, contacts, mode, f_ext, twist)

        def holds(kappa: float) -> bool:
            W = g0.wrenches + kappa * (g1.wrenches - g0.wrenches)
            gens = Generators(W, g0.forces + kappa * (g1.forces - g0.forces), g0.owner)
            return self._follows(task, gens, groups, contacts, mode, f_ext, twist)

        return holds


class ForceClosure(Mechanics):
    """The reference's force closure: the finger and environment contacts resist the object's
    weight (``hidex.mechanics.forces.force_closure``)."""

    name = "force_closure"

    def holds(self, task, fingers, pose, contacts, mode, twist, h_time):
        pts, nrm = task.robot_point_contacts(fingers, pose)
        return force_closure(
            ForceProblem(contacts, mode, pts, nrm, task.external_wrench(pose), task.mu_env, task.check_mu_robot)
        )


class NoMechanics(Mechanics):
    """Kinematics only: any finger set the robot can place holds the object."""

    name = "none"
    checks_forces = False

    def holds(self, task, fingers, pose, contacts, mode, twist, h_time):
        return True

    def relocation_holds(self, task, holding, pose, contacts, next_twist):
        return True

    def forces_optional(self, all_missing):
        return True


MODELS: dict[str, type[Mechanics]] = {m.name: m for m in (Quasistatic, Quasidynamic, ForceClosure, NoMechanics)}


def mechanics_for(dynamics: str) -> Mechanics:
    """The model of a scenario's ``dynamics`` (one of ``MODELS``)."""
    return MODELS[dynamics]()
