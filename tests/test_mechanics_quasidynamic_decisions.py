"""The quasidynamic check decides as recorded on 5000 checks the planner asked (tests/data).

The fixture holds distinct checks from block_flip and flip_pinch runs with the answers of the
check as it was before its caches and fast paths (``record_quasidynamic_decisions.py``), so
any optimisation must keep every decision. The checks run in the planner's order (the
caches see the repeats the planner makes) and a sample again in reverse (no answer may depend on what
was asked before: the same answers as in the planner's order, exactly).

The answers were recorded on one machine. On another CPU the solvers round differently, which
can turn a decision that sits on its threshold; a recorded answer may differ only for such a
case: one whose recorded answer a perturbation of 1e-9 relative in the external wrench or the
desired twist gives back.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from hidex.mechanics.forces import ForceProblem, quasidynamic
from hidex.scene.types import Contacts

FIXTURE = Path(__file__).parent / "data" / "quasidynamic_decisions.npz"


def _split(flat: np.ndarray, counts: np.ndarray) -> list[np.ndarray]:
    return np.split(flat, np.cumsum(counts)[:-1])


@pytest.fixture(scope="module")
def cases() -> list[tuple]:
    with np.load(FIXTURE) as npz:
        d = dict(npz)
    env_p, env_n = _split(d["env_points"], d["env_count"]), _split(d["env_normals"], d["env_count"])
    rob_p, rob_n = _split(d["robot_points"], d["robot_count"]), _split(d["robot_normals"], d["robot_count"])
    modes = _split(d["modes"], d["mode_count"])
    out = []
    for i, s in enumerate(d["scenario"]):
        k = len(env_p[i])
        env = Contacts(env_p[i], env_n[i], np.zeros(k), np.zeros(k, dtype=int))
        mu_env, mu_robot = d["friction"][s]
        problem = ForceProblem(env, tuple(int(v) for v in modes[i]), rob_p[i], rob_n[i], d["f_ext"][i], mu_env, mu_robot)
        wt, wa = d["weights"][s]
        out.append(((problem, d["twist"][i], d["inertia"][s], wt, wa, float(d["h"][i])), bool(d["answer"][i])))
    return out


@pytest.fixture(scope="module")
def answers(cases) -> list[bool]:
    """Today's answers, asked in the planner's order."""
    return [quasidynamic(*args) for args, _ in cases]


PERTURBATION = 1e-9
MAX_TURNED = 5  # borderline cases tolerated (0.1 %); more would be a change of the check, not rounding


def on_its_threshold(args: tuple, recorded: bool) -> bool:
    """True when a perturbation of ``PERTURBATION`` (relative) in the external wrench or the desired
    twist gives the recorded answer back: a decision rounding can turn."""
    problem, twist, *rest = args
    for wrench_factor in (1 - PERTURBATION, 1 + PERTURBATION):
        for twist_factor in (1 - PERTURBATION, 1, 1 + PERTURBATION):
            moved = dataclasses.replace(problem, external_wrench=problem.external_wrench * wrench_factor)
            if quasidynamic(moved, twist * twist_factor, *rest) == recorded:
                return True
    return False


def test_the_fixture_covers_both_answers(cases):
    recorded = [a for _, a in cases]
    assert len(cases) == 5000 and 1000 < sum(recorded) < 4000


def test_every_recorded_decision_is_kept(cases, answers):
    wrong = [i for i, ((_, recorded), now) in enumerate(zip(cases, answers)) if now != recorded]
    turned = [i for i in wrong if not on_its_threshold(*cases[i])]
    assert turned == [], f"decisions changed (not on their threshold): cases {turned[:10]}"
    assert len(wrong) <= MAX_TURNED, f"{len(wrong)} borderline decisions turned: cases {wrong[:10]}"


def test_decisions_do_not_depend_on_what_was_asked_before(cases, answers):
    sample = range(len(cases) - 1, -1, -5)
    wrong = [i for i in sample if quasidynamic(*cases[i][0]) != answers[i]]
    assert wrong == []
