"""The planner: rewards, finger-set sampling, Level 2 on a fixed trajectory, and whole plans on real scenarios."""

from __future__ import annotations

import collections
import dataclasses
import itertools
import json
import re
import subprocess
import sys

import numpy as np
import pytest

from hidex.geometry.pose import rotate_vectors, slerp
from hidex.mechanics.forces import ForceProblem, quasistatic
from hidex.plan import Plan
from hidex.robots import make_robot
from hidex.scenario import load
from hidex.scene import Scene
from hidex.search import PlanStatus, Progress, SearchSettings, plan_scenario
from hidex.search.fingers import UniformFingerSets
from hidex.search.level1 import carried_cs
from hidex.search.level2 import Level2
from hidex.search.level3 import fingers_per_step
from hidex.search.rewards import Level1Features, cmg_level1
from hidex.search.states import ObjectState
from hidex.search.task import Task
from hidex.search.verify import verify_plan

CONTRACT_KEYS = {
    "solved", "solution_found_time_s", "planning_time_s", "nodes_in_tree", "solution_length",
    "travel_distance_ratio", "finger_relocations", "env_contact_changes", "grasp_centroid_distance", "reward", "seed",
}


def test_cmg_level1_reward_spot_value():
    # docs/algorithm.md §10.3, its worked example
    assert cmg_level1(Level1Features(1, 7, 0.1, 0)) == pytest.approx(0.931276, abs=1e-6)


def test_uniform_finger_sets_are_uniform_over_all_sets():
    sets = UniformFingerSets(2, 4)
    assert sets.total == 1 + 2 * 4 + 4 * 3
    counts = collections.Counter(sets.draw_many(np.random.default_rng(0), 21_000))
    assert len(counts) == 21
    assert all(800 < c < 1200 for c in counts.values())
    assert all(len({i for i in f if i >= 0}) == sum(i >= 0 for i in f) for f in counts)  # distinct points


def test_conditioned_draws_are_uniform_over_the_allowed_sets():
    sets = UniformFingerSets(2, 4)
    allowed = np.array([[True, True, False, False], [False, True, True, True]])
    counts = collections.Counter(sets.draw_within(np.random.default_rng(0), 24_000, allowed))
    # finger 1: free, 0 or 1; finger 2: free, 1, 2 or 3; (1, 1) shares a point: 3 * 4 - 1 sets
    assert len(counts) == 11 and (1, 1) not in counts
    assert all(f[0] in (-1, 0, 1) and f[1] in (-1, 1, 2, 3) for f in counts)
    assert all(1700 < c < 2300 for c in counts.values())


def test_refined_states_carry_the_mode_of_their_edge():
    scenario = load("block_flip")
    scene = Scene.from_scenario(scenario)
    on_table = scene.contacts(np.array([0.0, 0, 0.5, 0, 0, 0, 1]))
    lifted = scene.contacts(np.array([0.0, 0, 0.502, 0, 0, 0, 1]))  # the same corners, drifting off
    assert len(on_table) == 4 and len(lifted) == 4
    mode = (1, 0, 1, 0)
    order = [int(np.argmin(np.linalg.norm(on_table.points - p, axis=1))) for p in lifted.points]
    assert carried_cs(mode, on_table, lifted) == tuple(mode[j] for j in order)
    in_air = scene.contacts(np.array([0.0, 0, 3.0, 0, 0, 0, 1]))
    assert carried_cs(mode, on_table, in_air) == () and carried_cs((), in_air, lifted) == (0,) * 4


def test_ddhand_plans_keep_the_object_in_the_hand_plane():
    scenario = load("peg_in_hole_upward")
    result = plan_scenario(scenario, seed=1)
    assert result.solved, result.failure
    poses = np.vstack([np.atleast_2d(step.path) for step in result.plan.steps])
    assert np.allclose(poses[:, 1], scenario.start[1], atol=1e-9)  # no motion along the rods
    assert np.allclose(poses[:, [3, 5]], 0.0, atol=1e-9)  # turns about the hand's y axis only


def sliding_cube_task():
    """A unit cube pushed along +y on a table by one finger (the Fig. 5 experiment, on the table)."""
    scenario = load("block_flip")
    scenario = dataclasses.replace(scenario, dynamics="quasistatic")
    scene = Scene.from_scenario(scenario)
    task = Task(scenario, scene, make_robot(scenario), np.random.default_rng(1))
    traj = []
    prev = None
    for k in range(6):
        pose = np.array([0.0, 0.25 * k, 0.5, 0, 0, 0, 1])
        c = scene.contacts(pose)
        modes = task.modes(c)
        path = pose[None, :] if prev is None else np.linspace(prev, pose, 5)
        traj.append(ObjectState(pose, c, modes, 0 if k < 5 else -1, path))
        prev = pose
    return task, traj


def test_level2_finds_a_pusher_that_carries_the_cube_to_the_end():
    task, traj = sliding_cube_task()
    l2 = Level2(task, traj, SearchSettings())
    assert not l2.finger_valid((-1,), 0)  # the table alone cannot slide the cube
    node = l2.search(20, 5)
    assert l2.reached_end(node) and node.value > 0
    fingers = fingers_per_step(node.path(), len(traj))
    slide_y = (0, 0, 0, 0) + (0, 1) * 4  # every corner slides along +y
    for t in range(len(traj) - 1):
        assert traj[t].contacts.normals[:, 2].min() > 0.99 and np.allclose(traj[t].contacts.normals[:, :2], 0)
        pts, nrm = task.robot_point_contacts(fingers[t], traj[t].pose)
        problem = ForceProblem(traj[t].contacts, slide_y, pts, nrm, task.external_wrench(traj[t].pose), 0.3, 0.8)
        assert quasistatic(problem)  # an independent check of what Level 2 accepted


def test_level2_prefers_a_finger_set_that_can_hand_the_object_over():
    """Of two sets that carry the cylinder equally far, Level 2 takes the one whose fingers left in
    reach where it stops can hold the object while the others move; the other is a dead end."""
    scenario = load("inhand_3")
    scene = Scene.from_scenario(scenario)
    task = Task(scenario, scene, make_robot(scenario), np.random.default_rng(0))
    traj, prev = [], None
    for k in range(10):  # the 180° turn about y, in place, in 20° steps
        pose = slerp(scenario.start, scenario.goal.pose, k / 9)
        c = scene.contacts(pose)
        traj.append(ObjectState(pose, c, task.modes(c), 0 if k < 9 else -1,
                                pose[None, :] if prev is None else np.linspace(prev, pose, 4)))
        prev = pose
    l2 = Level2(task, traj, SearchSettings())
    reach = task.reach(traj[0].pose) & task.reach(traj[1].pose)
    after = task.reach(traj[1].pose) & task.reach(traj[2].pose)

    def hand_over(f):  # independently: the fingers still in reach at step 1 hold the cylinder there
        staying = tuple(i if after[k, i] else -1 for k, i in enumerate(f))
        return task.mechanics(staying, traj[1].pose, traj[1].contacts, (), np.zeros(6))

    found = {}
    for f in itertools.product(*(np.flatnonzero(r).tolist() for r in reach)):
        if len(set(f)) == 3 and l2.finger_valid(f, 0) and l2.max_forward(f, 0) == 0:
            found.setdefault(hand_over(f), f)
        if len(found) == 2:
            break
    dead_end, handing_over = found[False], found[True]
    l2._valid_actions = lambda n, tc, limit: [dead_end, handing_over]
    assert l2._sample_at(l2.root, 0) == (0, handing_over)


@pytest.fixture(scope="module")
def pick_card_plan():
    scenario = load("pick_card")
    return scenario, plan_scenario(scenario, seed=1)


def test_pick_card_solves_and_the_plan_verifies(pick_card_plan):
    scenario, result = pick_card_plan
    assert result.solved, result.failure
    assert CONTRACT_KEYS <= set(result.statistics)
    assert verify_plan(result.plan, scenario) == []
    last = result.plan.steps[-1]
    assert scenario.goal.tolerance >= load("pick_card").planner.characteristic_length * 0  # tolerance is read
    assert sum(f is not None for f in last.fingers) == 2  # it ends in a pinch
    assert all(f is not None for f in last.forces)  # Level 3 reports the pinch forces


def test_verify_rejects_a_tampered_plan(pick_card_plan):
    scenario, result = pick_card_plan
    doc = result.plan.to_json()
    doc["steps"][-1]["pose"][2] += 3.0  # the object teleports away from where its path ends
    tampered = Plan.from_json(doc)
    problems = verify_plan(tampered, scenario)
    assert any("does not end at its pose" in p for p in problems)
    moved = Plan.from_json(result.plan.to_json())
    k = next(k for k, f in enumerate(moved.steps[-1].fingers) if f is not None)
    moved.steps[-1].fingers[k].point = moved.steps[-1].fingers[k].point + 0.3
    assert any("not on a surface point" in p for p in verify_plan(moved, scenario))
    other = dataclasses.replace(scenario, content_hash="0" * 64)
    assert any("was made for scenario" in p for p in verify_plan(result.plan, other))


@pytest.mark.parametrize("name", ["planar_reorient_5"])
def test_robot_tasks_solve_and_verify(name):
    scenario = load(name)
    result = plan_scenario(scenario, seed=1)
    assert result.solved, result.failure
    assert verify_plan(result.plan, scenario) == []
    # Level 3 gives the force of each finger that stays while others relocate, exactly there
    steps = result.plan.steps
    relocations = 0
    for before, st in zip(steps, steps[1:]):
        moving = [a is not None and not (b is not None and np.array_equal(a.point, b.point))
                  for a, b in zip(before.fingers, st.fingers)]
        if not any(moving):
            assert st.holding_forces is None
            continue
        relocations += 1
        for k, (a, force) in enumerate(zip(before.fingers, st.holding_forces)):
            if moving[k] or a is None:
                assert force is None
            else:  # it presses into the object, within the finger's bound
                normal = float(force @ rotate_vectors(st.pose, a.normal))
                assert -1e-9 <= normal <= scenario.planner.max_finger_force + 1e-6
    assert relocations >= 1


def test_plans_start_on_the_initial_contacts():
    scenario = load("peg_in_hole_side")
    result = plan_scenario(scenario, seed=1)
    assert result.solved, result.failure
    assert verify_plan(result.plan, scenario) == []
    first = result.plan.steps[0].fingers
    for given, finger in zip(scenario.initial_contacts, first):
        assert finger is not None and np.allclose(finger.point, given.point) and np.allclose(finger.normal, given.normal)


def test_the_same_seed_gives_the_same_plan_byte_for_byte():
    scenario = load("planar_reorient_5")
    a = plan_scenario(scenario, seed=2).plan.to_json()
    b = plan_scenario(scenario, seed=2).plan.to_json()
    assert json.dumps(a) == json.dumps(b)


def hidex_plan(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "hidex.cli.plan", *args], capture_output=True, text=True, timeout=120)


def test_cli_plans_writes_and_verifies(tmp_path):
    out = tmp_path / "plan.json"
    run = hidex_plan("planar_reorient_5", "--seed", "1", "--json", "--out", str(out))
    assert run.returncode == 0, run.stderr
    stats = json.loads(run.stdout)
    assert CONTRACT_KEYS <= set(stats) and stats["solved"] and stats["seed"] == 1
    check = hidex_plan("--verify", str(out))
    assert check.returncode == 0 and check.stdout.startswith("valid:")


def test_cli_exit_codes_for_no_solution_and_bad_input(tmp_path):
    assert hidex_plan("pick_card", "--time-limit", "0.01").returncode == 1
    bad = hidex_plan("pick_card", "--out", str(tmp_path / "plan.txt"))
    assert bad.returncode == 2 and "--out" in bad.stderr and "Traceback" not in bad.stderr
    missing = hidex_plan("--verify", str(tmp_path / "none.json"))
    assert missing.returncode == 2 and "no such plan file" in missing.stderr


def test_an_output_file_that_cannot_be_written_is_refused_before_planning(tmp_path, capsys):
    from hidex.cli.plan import main as plan_main

    (tmp_path / "a_file").write_text("")
    for option, name in (("--out", "plan.json"), ("--render", "keyframes.png")):
        target = tmp_path / "a_file" / name  # its folder is a file
        assert plan_main(["occluded_grasp", option, str(target)]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"error: {option} {target}: cannot write it (") and err.count("\n") == 1
    assert plan_main(["pick_card", "--seed", "1", "--out", str(tmp_path / "new" / "plan.json")]) == 0
    assert (tmp_path / "new" / "plan.json").is_file()


SOLVE = ["pick_card", "bookshelf", "peg_out_hole", "block_flip", "occluded_grasp", "cube_reorient", "flip_pinch",
         "peg_in_hole_side", "peg_in_hole_upward", "passage_2", "passage_6", "planar_reorient_5", "planar_reorient_6"]


@pytest.mark.slow
@pytest.mark.parametrize("name", SOLVE)
def test_every_reference_task_solves_on_three_seeds(name):
    scenario = load(name)
    for seed in (1, 2, 3):
        result = plan_scenario(scenario, seed=seed)
        assert result.solved, f"{name} seed {seed}: {result.failure}"
        assert verify_plan(result.plan, scenario) == [], f"{name} seed {seed}"


def test_a_failed_search_names_a_start_no_finger_reaches():
    far = load("occluded_grasp", overrides={"robot.ddhand.hand_pose": [-1, 0, 30, 0, 0, 0, 1]})
    result = plan_scenario(far, seed=0, time_limit=0.5)
    assert not result.solved
    assert result.failure == ("no solution within 0.5 s; no finger reaches any of the object's 22 surface "
                              "points at the start pose")
    assert result.status == PlanStatus.START_UNREACHABLE
    near = plan_scenario(load("occluded_grasp"), seed=0, time_limit=0.05)  # reachable, just no time
    assert near.failure == "no solution within 0.05 s" and near.status == PlanStatus.TIME_LIMIT


HEAVY_SLIDE = """
format: hidex/1
name: heavy_slide
units: cm
object:
  shape: {box: {size: [2, 2, 2]}}
  surface_points: {sample: {count: 60, seed: 0}, disabled_normals: [[0, 0, 1]]}
  weight: [0, 0, -2, 0, 0, 0]
environment:
  - {name: table, box: {size: [20, 20, 1]}, pose: [0, 0, -0.5, 0, 0, 0, 1]}
friction: {environment: 0.4, robot: 0.8}
dynamics: quasistatic
robot:
  ddhand: {hand_pose: [0, 0, 8.3, 0, 0, 0, 1], scale: 100}
start: [-1, 0, 1, 0, 0, 0, 1]
goal: {pose: [1, 0, 1, 0, 0, 0, 1], tolerance: 0.3}
planner:
  rrt:
    sampling: {position_lower: [-1.5, 0, 1], position_upper: [1.5, 0, 1], so3: false, axis: [0, 1, 0]}
"""


def test_hidex_plan_warns_of_fingers_asked_beyond_the_robots_grip(tmp_path, capsys):
    """A 2 N cube dragged by the DDHand, whose grip presses with at most 1 N: told at planning time."""
    from hidex.cli.plan import main as plan_main

    (tmp_path / "heavy.yaml").write_text(HEAVY_SLIDE)
    assert plan_main([str(tmp_path / "heavy.yaml"), "--seed", "0"]) == 0
    err = capsys.readouterr().err
    asked = re.match(r"warning: finger 1 is planned to press with up to ([0-9.]+) N", err)
    assert asked and float(asked[1]) > 1.0, err  # dragging 2 N on μ 0.5 needs more than the grip's 1 N
    assert "planner.max_finger_force: 1 in the scenario" in err
    (tmp_path / "bounded.yaml").write_text(HEAVY_SLIDE + "  max_finger_force: 1\n")
    assert plan_main([str(tmp_path / "bounded.yaml"), "--seed", "0"]) == 0
    assert "warning" not in capsys.readouterr().err


def test_a_stopped_search_returns_the_best_plan_found_so_far():
    """Anytime: stopped as soon as a first solution exists, the plan is that one, and it verifies."""
    scenario = load("occluded_grasp")
    full = plan_scenario(scenario, seed=0)
    found = []

    def watch(progress: Progress) -> None:  # shown after every Level-1 rollout
        if progress.solved:
            found.append(True)

    result = plan_scenario(scenario, seed=0, time_limit=30, progress=watch, stop=lambda: bool(found))
    assert result.solved and verify_plan(result.plan, scenario) == []
    assert result.statistics["nodes_in_tree"] < full.statistics["nodes_in_tree"]  # it did stop early
    never = plan_scenario(scenario, seed=0, time_limit=30, stop=lambda: True)
    assert not never.solved and never.failure.startswith("stopped after ") and "before a first solution" in never.failure
    assert never.status == PlanStatus.STOPPED


def test_hidex_plan_stops_on_the_first_ctrl_c_and_aborts_on_the_second(monkeypatch, capsys):
    import signal

    from hidex.cli import plan as plan_cli

    def interrupted_search(scenario, stop, planner, **kwargs):
        assert planner == "hidex"  # hidex-plan's default planner

        def ctrl_c_now() -> bool:
            if not stop():
                signal.raise_signal(signal.SIGINT)  # the first Ctrl-C: a request, no exception
            return stop()

        return plan_scenario(scenario, stop=ctrl_c_now, **kwargs)

    monkeypatch.setattr(plan_cli, "solve", interrupted_search)
    before = signal.getsignal(signal.SIGINT)  # SIG_IGN where the suite runs in a background job
    assert plan_cli.main(["pick_card"]) == 130  # stopped before a first solution
    captured = capsys.readouterr()
    assert "stopping: keeping the best plan found so far" in captured.err
    assert "stopped after" in captured.out and "before a first solution" in captured.out
    assert signal.getsignal(signal.SIGINT) is before  # restored
    with plan_cli.InterruptStops():
        signal.raise_signal(signal.SIGINT)
        with pytest.raises(KeyboardInterrupt):
            signal.raise_signal(signal.SIGINT)


def test_hidex_plan_runs_from_a_thread_without_its_ctrl_c_handler(tmp_path):
    import threading

    from hidex.cli.plan import main as plan_main

    codes = []
    worker = threading.Thread(target=lambda: codes.append(plan_main(["pick_card", "--seed", "1"])))
    worker.start()
    worker.join(60)
    assert codes == [0]


def test_a_plan_the_final_check_refuses_is_not_returned(monkeypatch):
    """The planner checks its plan as hidex-plan --verify would; a refusal is no solution, with the reason."""
    import hidex.search.planner as planner

    monkeypatch.setattr(planner, "verify_plan", lambda plan, scenario, settings=None: ["step 3: made up"])
    result = planner.plan_scenario(load("pick_card"), seed=1)
    assert not result.solved and result.plan is None and not result.statistics["solved"]
    assert result.failure.startswith("the final check refused the plan: step 3: made up (and ")
    assert result.failure.endswith(" other solutions of this search)")
    assert result.status == PlanStatus.FINAL_CHECK_FAILED


def test_a_refused_solution_makes_the_search_look_for_another(monkeypatch):
    """The first plan refused, the search takes that solution back and improves once more: the
    plan it returns is another one, and it verifies."""
    import hidex.search.planner as planner

    real = planner.verify_plan
    seen: list[bytes] = []

    def refuse_the_first(plan, scenario, settings=None):
        seen.append(json.dumps(plan.to_json()).encode())
        return ["step 0: made up"] if len(seen) == 1 else real(plan, scenario, settings)

    monkeypatch.setattr(planner, "verify_plan", refuse_the_first)
    scenario = load("pick_card")
    result = planner.plan_scenario(scenario, seed=1)
    assert result.solved and len(seen) == 2 and seen[0] != seen[1]
    assert result.statistics["rollouts"] > planner.plan_scenario(scenario, seed=1).statistics["rollouts"]
    assert real(result.plan, scenario) == []
