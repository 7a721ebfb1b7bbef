"""The quasidynamic check decides as recorded on 5000 checks the planner asked (tests/data).

The fixture holds distinct checks from block_flip and flip_pinch runs with the answers of the
check as it was before its caches and fast paths (``record_quasidynamic_decisions.py``), so
any optimisation must keep every decision. The checks run in the planner's order (the
caches see the repeats the planner makes) and a sample again in reverse (no answer may depend on what
was asked before).
"""

from __future__ import annotations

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


def test_the_fixture_covers_both_answers(cases):
    answers = [a for _, a in cases]
    assert len(cases) == 5000 and 1000 < sum(answers) < 4000


def test_every_recorded_decision_is_kept(cases):
    wrong = [i for i, (args, answer) in enumerate(cases) if quasidynamic(*args) != answer]
    assert wrong == []


def test_decisions_do_not_depend_on_what_was_asked_before(cases):
    sample = cases[::-5]
    wrong = [i for i, (args, answer) in enumerate(sample) if quasidynamic(*args) != answer]
    assert wrong == []
