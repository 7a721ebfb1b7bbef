"""Benchmark runs and batches: reproducible randomisation, CSV rows, parallel = serial, resume."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from hidex.bench import batch
from hidex.bench.experiments import fig5_runs, table1_runs, table2_runs, table3_runs
from hidex.bench.runs import (
    FIELDS, POSE_STREAM, TIMING_FIELDS, Run, execute, final_fingertip_distance, randomise_start_goal,
    reference_fingertips,
)
from hidex.errors import HidexError
from hidex.plan import FingerContact, Plan, PlanStep
from hidex.scenario import load


def test_random_start_and_goal_come_from_the_seed_and_cover_so3():
    scenario = load("inhand_4")
    a = randomise_start_goal(scenario, np.random.default_rng([3, POSE_STREAM]))
    b = randomise_start_goal(scenario, np.random.default_rng([3, POSE_STREAM]))
    c = randomise_start_goal(scenario, np.random.default_rng([4, POSE_STREAM]))
    assert np.array_equal(a.start, b.start) and np.array_equal(a.goal.pose, b.goal.pose)
    assert not np.allclose(a.start, c.start)
    assert np.array_equal(a.start[:3], scenario.start[:3]) and np.array_equal(a.goal.pose[:3], scenario.goal.pose[:3])
    rng = np.random.default_rng(0)
    quats = np.array([randomise_start_goal(scenario, rng).start[3:] for _ in range(2000)])
    assert np.allclose(np.linalg.norm(quats, axis=1), 1.0)
    # Uniform on SO(3): the rotated x axis is uniform on the sphere, so each coordinate has mean 0, variance 1/3.
    x, y, z, w = quats.T
    first_column = np.column_stack((1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)))
    assert np.all(np.abs(first_column.mean(axis=0)) < 0.05)
    assert np.all(np.abs(first_column.var(axis=0) - 1 / 3) < 0.03)


def test_reference_fingertips_are_distinct_surface_points():
    scenario = load("inhand_5")
    refs = reference_fingertips(scenario, np.random.default_rng(1))
    assert len(refs) == 5
    surface = scenario.object.surface.points
    index = [int(np.argmin(np.linalg.norm(surface - r, axis=1))) for r in refs]
    assert len(set(index)) == 5 and all(np.allclose(surface[i], r) for i, r in zip(index, refs))


def _step(fingers):
    return PlanStep(np.array([0, 0, 0, 0, 0, 0, 1.0]), [], None,
                    [None if f is None else FingerContact(np.array(f, dtype=float), np.array([0, 0, 1.0]))
                     for f in fingers], [None] * len(fingers), [None] * len(fingers), np.zeros((1, 7)))


def test_final_fingertip_distance_uses_each_fingers_last_contact():
    plan = Plan("x", "0" * 64, "free_spheres", "unitless", 3, 0,
                [_step([(0, 0, 0), (1, 0, 0), None]), _step([(0, 0, 2), None, None])], {}, {})
    refs = (np.array([0, 0, 0.0]), np.array([1, 0, 1.0]), np.array([5, 5, 5.0]))
    # finger 0 ends at (0,0,2): 2; finger 1 last touched (1,0,0): 1; finger 2 never touched: left out
    assert final_fingertip_distance(plan, refs) == pytest.approx(1.5)


def test_run_lists_follow_the_protocol():
    t1 = table1_runs(3, 10, 10.0, 60.0)
    assert len(t1) == 3 * 4 * 2 and {r.seed for r in t1} == {10, 11, 12}
    hidex = next(r for r in t1 if r.variant == "hidex")
    assert json.loads(hidex.overrides) == {"planner.mcts.max_time": 10.0} and hidex.time_limit == 10.0
    assert {r.time_limit for r in t1 if r.variant == "cmgmp"} == {60.0}
    t2 = table2_runs(2, 0, 20.0, "/assets")
    assert len(t2) == 2 * 11 and [r.seed for r in t2[:11]] == [0] * 11  # seed-major: every object first
    t3 = table3_runs(1, 0, 20.0, "/assets")
    assert {(r.group, r.variant) for r in t3} == {(o, v) for o in ("hammer", "mug")
                                                  for v in ("with_fingertips", "without_fingertips")}
    f5 = fig5_runs(2, 0, 60.0, 30.0, (2, 3), (10,))
    assert len(f5) == 2 * 2 * 2 and {r.time_limit for r in f5 if r.variant == "per_timestep"} == {30.0}
    assert len({r.key for r in t1 + t2 + t3 + f5}) == len(t1 + t2 + t3 + f5)


TINY = fig5_runs(2, 0, 10.0, 10.0, (2, 3), (10,))


def test_execute_fills_every_column():
    row = execute(TINY[0])
    assert set(row) == set(FIELDS)
    assert row["key"] == TINY[0].key and row["solved"] and row["search_space_log10"] == pytest.approx(2.0)


def _stable(rows):
    return [{k: v for k, v in r.items() if k not in TIMING_FIELDS} for r in sorted(rows, key=lambda r: r["key"])]


def test_a_parallel_batch_equals_a_serial_one(tmp_path):
    serial = batch.run_batch(TINY, tmp_path / "serial.csv", workers=1, progress=False)
    parallel = batch.run_batch(TINY, tmp_path / "parallel.csv", workers=2, progress=False)
    assert len(serial) == len(TINY) and _stable(serial) == _stable(parallel)


def test_an_interrupted_batch_resumes_from_its_csv(tmp_path, monkeypatch):
    path = tmp_path / "fig5.csv"
    batch.run_batch(TINY[:3], path, workers=1, progress=False)
    with path.open("a") as f:
        f.write("fig5/T3_N10/relocation/1,fig5,T3_N10")  # a row cut short by the interruption
    done = []
    monkeypatch.setattr(batch, "execute", lambda run: done.append(run.key) or execute(run))
    rows = batch.run_batch(TINY, path, workers=1, progress=False)
    assert done == [r.key for r in TINY[3:]]
    assert sorted(r["key"] for r in rows) == sorted(r.key for r in TINY)
    with path.open() as f:
        assert len(list(csv.DictReader(f))) == len(TINY)


def test_a_foreign_csv_is_refused(tmp_path):
    path = tmp_path / "other.csv"
    path.write_text("a,b\n1,2\n")
    with pytest.raises(HidexError, match="not a hidex-bench results file"):
        batch.run_batch(TINY[:1], path, workers=1, progress=False)


def test_ray_is_reported_clearly_when_missing(tmp_path, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_ray(name, *args, **kwargs):
        if name == "ray":
            raise ImportError("no ray")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_ray)
    with pytest.raises(HidexError, match="pip install 'hidex\\[cluster\\]'"):
        batch.run_batch(TINY[:1], tmp_path / "r.csv", workers=1, ray_address="local", progress=False)


@pytest.mark.slow
def test_a_ray_batch_equals_a_local_one(tmp_path):
    pytest.importorskip("ray", reason="ray is not installed (pip install 'hidex[cluster]')")
    local = batch.run_batch(TINY, tmp_path / "local.csv", workers=2, progress=False)
    remote = batch.run_batch(TINY, tmp_path / "ray.csv", workers=2, ray_address="local", progress=False)
    assert _stable(local) == _stable(remote)


def test_runs_pickle_for_workers():
    import pickle

    run = Run("table2", "inhand_4_apple", "hidex", "inhand_4_apple", 3, 20.0, "/a", "{}")
    assert pickle.loads(pickle.dumps(run)) == run
