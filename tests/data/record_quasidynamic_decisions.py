"""Regenerate ``quasidynamic_decisions.npz``: quasidynamic checks the planner asked, with their answers.

Runs the planner on the quasidynamic scenarios up to each seed's first solution, keeps every
distinct check it asked (environment contacts, mode, robot point contacts, external wrench,
desired twist, time parameter) and stores the answer of ``quasidynamic`` on each. The file is
the oracle of ``tests/test_mechanics_quasidynamic_decisions.py``: regenerate it only from code
whose decisions are trusted, since the test then holds every later version to them.

    .venv/bin/python tests/data/record_quasidynamic_decisions.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import hidex.search.level1 as level1
from hidex.mechanics.forces import ForceProblem, quasidynamic
from hidex.scenario import load
from hidex.scene.types import Contacts
from hidex.search.planner import plan_scenario
from hidex.search.task import Task

RUNS = {"block_flip": (0, 1, 2), "flip_pinch": (0,)}
LIMIT = 2500  # distinct cases kept per scenario (evenly spaced over the runs)
OUT = Path(__file__).with_name("quasidynamic_decisions.npz")


class FirstSolution(Exception):
    pass


def record(name: str, seeds: tuple[int, ...]) -> list[tuple]:
    cases: dict[bytes, tuple] = {}
    original_mechanics, original_grow = Task.mechanics, level1.Level1.grow

    def mechanics(self, fingers, pose, contacts, full_mode, twist, h_time=10.0):
        if self.dynamics == "quasidynamic":
            pts, nrm = self.robot_point_contacts(fingers, pose)
            case = (contacts.points, contacts.normals, tuple(full_mode), pts, nrm, self.external_wrench(pose),
                    np.asarray(twist, dtype=float), float(h_time))
            key = b"".join(np.ascontiguousarray(a).tobytes() for a in case[:2] + case[3:7]) + repr(case[2::5]).encode()
            cases.setdefault(key, case)
        return original_mechanics(self, fingers, pose, contacts, full_mode, twist, h_time)

    def grow(self, start, budget):
        out = original_grow(self, start, budget)
        if self.clock.first_solution is not None:
            raise FirstSolution
        return out

    Task.mechanics, level1.Level1.grow = mechanics, grow
    try:
        for seed in seeds:
            try:
                plan_scenario(load(name), seed=seed, time_limit=10)
            except FirstSolution:
                pass
    finally:
        Task.mechanics, level1.Level1.grow = original_mechanics, original_grow
    out = list(cases.values())
    keep = np.unique(np.linspace(0, len(out) - 1, min(LIMIT, len(out))).astype(int))
    return [out[i] for i in keep]


def main() -> None:
    columns: dict[str, list] = {k: [] for k in ("env_points", "env_normals", "robot_points", "robot_normals", "modes")}
    counts: dict[str, list] = {k: [] for k in ("env", "robot", "mode")}
    rows: dict[str, list] = {k: [] for k in ("f_ext", "twist", "h", "scenario", "answer")}
    params = []
    for s, (name, seeds) in enumerate(RUNS.items()):
        scenario = load(name)
        opts = scenario.planner.rrt
        params.append((scenario.object.inertia, opts.weight_translation, opts.weight_rotation,
                       scenario.friction.environment, scenario.friction.robot))
        for points, normals, mode, pts, nrm, f_ext, twist, h in record(name, seeds):
            problem = ForceProblem(_contacts(points, normals), mode, pts, nrm, f_ext, params[-1][3], params[-1][4])
            answer = quasidynamic(problem, twist, params[-1][0], params[-1][1], params[-1][2], h)
            columns["env_points"].append(points)
            columns["env_normals"].append(normals)
            columns["robot_points"].append(pts)
            columns["robot_normals"].append(nrm)
            columns["modes"].append(np.asarray(mode, dtype=np.int8))
            counts["env"].append(len(points))
            counts["robot"].append(len(pts))
            counts["mode"].append(len(mode))
            for key, value in zip(rows, (f_ext, twist, h, s, answer)):
                rows[key].append(value)
    np.savez_compressed(
        OUT,
        **{k: np.concatenate(v) for k, v in columns.items()},
        **{f"{k}_count": np.asarray(v, dtype=np.int32) for k, v in counts.items()},
        **{k: np.asarray(v) for k, v in rows.items()},
        scenarios=np.array(list(RUNS)),
        inertia=np.stack([p[0] for p in params]),
        weights=np.array([p[1:3] for p in params]),
        friction=np.array([p[3:5] for p in params]),
    )
    print(f"{OUT}: {len(rows['answer'])} cases, {int(np.sum(rows['answer']))} accepted")


def _contacts(points, normals) -> Contacts:
    k = len(points)
    return Contacts(points, normals, np.zeros(k), np.zeros(k, dtype=int))


if __name__ == "__main__":
    main()
