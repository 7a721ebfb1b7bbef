"""Planner options read generically from the ``PlannerOptions`` dataclasses in model.py.

The accepted keys, their types and defaults come from the dataclass fields, so adding
an option is one line in model.py. Ranges beyond the type live in ``LIMITS``. A source
maps an option's dotted name (``rrt.goal_bias``) to the document field holding it: our
format nests them the same way; the reference loader maps its own key names.
"""

from __future__ import annotations

import dataclasses
import typing
from collections.abc import Callable
from functools import cache
from typing import Any, Literal, Protocol

import numpy as np

from hidex.errors import ScenarioError
from hidex.scenario.fields import Field
from hidex.scenario.model import PlannerOptions, SamplingOptions

OPTION_VECTOR_LENGTH = 3  # every vector option is a 3-vector (positions, axes)
LEVEL_1_REWARDS = ("CMGLevel1Reward", "InhandLevel1Reward")
LEVEL_2_REWARDS = ("CMGLevel2Reward", "InhandLevel2Reward")


def _positive(f: Field) -> None:
    f.number(gt=0)


def _non_negative(f: Field) -> None:
    f.number(ge=0)


def _probability(f: Field) -> None:
    f.number(ge=0, le=1)


def _fraction(f: Field) -> None:
    f.number(gt=0, le=1)


def _positive_int(f: Field) -> None:
    f.integer(ge=1)


def _non_negative_int(f: Field) -> None:
    f.integer(ge=0)


# Extra range checks by dotted option name (type checks come from the dataclasses).
LIMITS: dict[str, Callable[[Field], None]] = {
    "seed": _non_negative_int,
    "characteristic_length": _positive,
    "max_finger_force": _non_negative,
    "friction_margin": _fraction,
    "edge_clearance": _non_negative,
    "refine_distance": _positive,
    "level_1_reward": lambda f: f.string(LEVEL_1_REWARDS),
    "level_2_reward": lambda f: f.string(LEVEL_2_REWARDS),
    "rrt.max_samples": _positive_int,
    "rrt.goal_bias": _probability,
    "rrt.extend_translation": _positive,
    "rrt.extend_rotation_deg": _positive,
    "rrt.weight_translation": _non_negative,
    "rrt.weight_rotation": _non_negative,
    "mcts.max_time": _positive,
    "mcts.improve_rollouts": _non_negative_int,
    "mcts.max_rollouts": _positive_int,
    "mcts.l1_first_iterations": _positive_int,
    "mcts.l1_iterations": _positive_int,
    "mcts.l2_first_iterations": _positive_int,
    "mcts.l2_iterations": _positive_int,
    "mcts.final_l2_first_iterations": _positive_int,
    "mcts.final_l2_iterations": _positive_int,
}


class OptionSource(Protocol):
    """Where the options come from: the field for a dotted option name, or None when absent."""

    def get(self, name: str) -> Field | None: ...

    def missing(self, name: str) -> ScenarioError: ...


@cache
def _hints(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def option_names(cls: type = PlannerOptions, prefix: str = "") -> dict[str, list[str]]:
    """Accepted keys per nested section: ``{"": [...], "rrt": [...], "rrt.sampling": [...]}``."""
    sections: dict[str, list[str]] = {prefix: []}
    for f in dataclasses.fields(cls):
        sections[prefix].append(f.name)
        kind = _hints(cls)[f.name]
        if dataclasses.is_dataclass(kind):
            sections.update(option_names(kind, _dotted(prefix, f.name)))
    return sections


def build(source: OptionSource, cls: type = PlannerOptions, prefix: str = "") -> Any:
    """An instance of ``cls`` with every field read from ``source`` or left at its default."""
    values = {}
    for f in dataclasses.fields(cls):
        if not f.init:
            continue
        name = _dotted(prefix, f.name)
        kind = _hints(cls)[f.name]
        if dataclasses.is_dataclass(kind):
            values[f.name] = build(source, kind, name)
            continue
        item = source.get(name)
        if item is None:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise source.missing(name)
            continue
        values[f.name] = convert(item, kind)
        if name in LIMITS:
            LIMITS[name](item)
    instance = cls(**values)
    return _checked_sampling(instance, source, prefix) if cls is SamplingOptions else instance


def convert(item: Field, kind: Any) -> Any:
    """Read ``item`` as the annotated type of an option field."""
    if kind is bool:
        return item.boolean()
    if kind is int:
        return item.integer()
    if kind is float:
        return item.number()
    if kind is str:
        return item.string()
    if typing.get_origin(kind) is Literal:
        return item.string(typing.get_args(kind))
    if kind is np.ndarray:
        return item.vector(OPTION_VECTOR_LENGTH)
    raise TypeError(f"option type {kind!r} has no reader; add one to hidex.scenario.options.convert")


def _checked_sampling(sampling: SamplingOptions, source: OptionSource, prefix: str) -> SamplingOptions:
    """Bounds in order (lower ≤ upper) and a unit rotation axis."""
    lower_field = source.get(_dotted(prefix, "position_lower"))
    for axis, lo, hi in zip("xyz", sampling.position_lower, sampling.position_upper):
        if lo > hi:
            raise lower_field.error(f"{axis} lower bound {lo:g} is above the upper bound {hi:g}")
    norm = float(np.linalg.norm(sampling.axis))
    if norm < 1e-9:
        raise (source.get(_dotted(prefix, "axis")) or lower_field).error("rotation axis must be non-zero")
    return dataclasses.replace(sampling, axis=sampling.axis / norm)


def _dotted(prefix: str, name: str) -> str:
    return f"{prefix}.{name}" if prefix else name
