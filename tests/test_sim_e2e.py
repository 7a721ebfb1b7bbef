"""End to end in physics: hidex-run --sim streams a plan over the wire into pybullet and judges the outcome.

A DDHand run plans first (plan → IK → retiming → CAN FD → physics); a delta-array run executes
a short hand-made pinch-and-push over the pty serial link. Longer sweeps are marked slow.
"""

import json

import numpy as np
import pytest
from PIL import Image

from hidex.cli.plan import main as plan_main
from hidex.cli.run import main as run_main
from recorded_plans import unverified  # noqa: F401 (a fixture)
from test_hw_support import plan_step


def passage_push(travel_cm: float = 1.0):
    """passage_2's two robots pinch the block's side faces and push it ``travel_cm`` along -y."""
    from hidex.plan import FingerContact, Plan
    from hidex.robots import make_robot
    from hidex.scenario import load

    s = load("passage_2")
    robot = make_robot(s)
    held = [FingerContact(np.array([-4.5, -2.0, 0.0]), np.array([1.0, 0.0, 0.0])),
            FingerContact(np.array([4.5, -2.0, 0.0]), np.array([-1.0, 0.0, 0.0]))]
    x0 = s.start.copy()
    x1 = x0.copy()
    x1[1] -= travel_cm
    return Plan(s.name, s.content_hash, "delta_array", s.units, 2, 0,
                [plan_step(robot, x0, held), plan_step(robot, x1, held, x0)])

PHYSICS_KEYS = {"reached_goal", "goal_metric", "goal_tolerance", "failure", "max_plan_deviation",
                "real_time_factor", "physics_hz", "object_final_pose"}


def _run(capsys, *args):
    code = run_main(list(args) + ["--json"])
    out = capsys.readouterr()
    return code, json.loads(out.out), out.err


def test_ddhand_plans_and_runs_in_physics(tmp_path, capsys):
    code, report, err = _run(capsys, "--robot", "ddhand", "peg_in_hole_upward", "--seed", "1", "--time-limit", "20",
                             "--sim", "--log", str(tmp_path / "run.mcap"), "--render", str(tmp_path / "keys.png"))
    assert code == 0, err
    physics = report["physics"]
    assert PHYSICS_KEYS <= physics.keys() and physics["physics_hz"] == 12_000
    assert report["reached_goal"] == (physics["goal_metric"] <= physics["goal_tolerance"])
    assert report["object_final_position_error"] == pytest.approx(physics["object_final_position_error"])
    assert (physics["failure"] is None) == report["reached_goal"]
    image = Image.open(tmp_path / "keys.png")
    assert image.width > 4 * image.height  # a strip of keyframes
    assert len({tuple(p) for p in np.asarray(image.convert("RGB")).reshape(-1, 3)[::97]}) > 20  # not blank


def test_delta_pinch_and_push_follows_the_plan_in_physics(tmp_path, capsys, unverified):
    passage_push().write(tmp_path / "delta.json")
    code, report, err = _run(capsys, "--robot", "delta_array", "--plan", str(tmp_path / "delta.json"),
                             "--log", str(tmp_path / "run.mcap"), "--video", str(tmp_path / "run.gif"))
    assert code == 1, err  # the block followed the push, the goal is 8 cm on: a miss
    physics = report["physics"]
    assert physics["physics_hz"] == 1000 and physics["grip"] == {"stiffness": 660.0, "min_force": 0.8, "max_force": 2.0,
                                                                    "hold_margin": 0.2}
    # The goal is 8 cm further on; the block must have followed the 1 cm push it was given.
    assert not report["reached_goal"] and physics["failure"] == "drift"
    assert physics["max_plan_deviation"] < physics["goal_tolerance"]
    assert Image.open(tmp_path / "run.gif").n_frames > 10


def test_without_grip_the_delta_pinch_leaves_the_block_behind(tmp_path, capsys, unverified):
    passage_push().write(tmp_path / "delta.json")
    code, report, _ = _run(capsys, "--robot", "delta_array", "--plan", str(tmp_path / "delta.json"),
                           "--log", str(tmp_path / "run.mcap"), "--no-grip")
    assert code == 1
    assert report["physics"]["failure"] in ("slip", "lost contact (finger 1)", "lost contact (finger 2)")


def test_render_and_video_need_physics(tmp_path, capsys, unverified):
    passage_push().write(tmp_path / "delta.json")
    code = run_main(["--robot", "delta_array", "--plan", str(tmp_path / "delta.json"), "--no-physics",
                     "--render", str(tmp_path / "k.png")])
    assert code == 2 and "need the physics simulation" in capsys.readouterr().err
    code = run_main(["--robot", "delta_array", "--plan", str(tmp_path / "delta.json"), "--video",
                     str(tmp_path / "run.avi")])
    assert code == 2 and "must end in .mp4 or .gif" in capsys.readouterr().err


def test_hidex_plan_renders_the_plan_keyframes(tmp_path, capsys):
    code = plan_main(["peg_in_hole_upward", "--seed", "1", "--time-limit", "20", "--render", str(tmp_path / "p.png")])
    assert code == 0, capsys.readouterr().err
    image = Image.open(tmp_path / "p.png")
    assert image.height == 300 and image.width > 4 * 300


@pytest.mark.slow
def test_open_loop_success_sweep_runs_every_task(tmp_path):
    from hidex.sim.success import DDHAND_TASKS, DELTA_TASKS, main

    assert main(["--tasks", *DDHAND_TASKS[:1], *DELTA_TASKS[:1], "--seeds", "1", "--json",
                 str(tmp_path / "rows.json")]) == 0
    rows = json.loads((tmp_path / "rows.json").read_text())
    assert len(rows) == 2 and all("cause" in r for r in rows)


def test_the_sweep_re_executes_saved_plans_only_when_asked(tmp_path, capsys):
    from hidex.sim.success import main

    # no saved plan for seeds 3-4: counted as "no plan" without planning (instant)
    assert main(["--tasks", "passage_2", "--seeds", "2", "--first-seed", "3", "--plan-dir", str(tmp_path),
                 "--saved-only", "--json", str(tmp_path / "rows.json")]) == 0
    rows = json.loads((tmp_path / "rows.json").read_text())
    assert [(r["seed"], r["cause"]) for r in rows] == [(3, "no plan"), (4, "no plan")]
    assert "| passage_2 | 2 | 0/2 (0%) | 0%–66% | no plan: 2 |" in capsys.readouterr().out


def test_the_table_gives_each_count_its_wilson_interval():
    from hidex.sim.success import table

    rows = [{"task": "cube_reorient", "reached_goal": i < 8, "cause": "reached" if i < 8 else "slip"} for i in range(10)]
    rows += [{"task": "passage_6", "reached_goal": True, "cause": "reached"} for _ in range(10)]
    lines = table(rows).splitlines()
    assert lines[2] == "| cube_reorient | 10 | 8/10 (80%) | 49%–94% | slip: 2 |"
    assert lines[3] == "| passage_6 | 10 | 10/10 (100%) | 72%–100% | — |"


def test_the_sweep_names_a_bad_task_before_running_anything(tmp_path, capsys):
    from hidex.sim.success import main

    assert main(["--tasks", "occluded_grasp,passage_2", "--seeds", "1", "--jobs", "2",
                 "--json", str(tmp_path / "rows.json")]) == 2
    assert "occluded_grasp,passage_2: no such file, folder or shipped scenario" in capsys.readouterr().err
    assert not (tmp_path / "rows.json").exists()


def test_scenario_errors_cross_process_boundaries():
    import pickle

    from hidex.errors import ScenarioError

    error = pickle.loads(pickle.dumps(ScenarioError("task.yaml", "goal.tolerance", "must be > 0")))
    assert (error.file, error.field, str(error)) == ("task.yaml", "goal.tolerance", "task.yaml: goal.tolerance: must be > 0")


def test_an_mp4_video_with_the_video_extra(tmp_path, capsys, unverified):
    pytest.importorskip("imageio_ffmpeg")
    passage_push(0.3).write(tmp_path / "delta.json")
    code, _, err = _run(capsys, "--robot", "delta_array", "--plan", str(tmp_path / "delta.json"),
                        "--log", str(tmp_path / "run.mcap"), "--video", str(tmp_path / "run.mp4"))
    assert code == 1, err  # the 3 mm push misses the goal
    assert (tmp_path / "run.mp4").stat().st_size > 1000


def _delta_rig(tmp_path, robot1_offset_m: float):
    """A two-robot passage_2 rig whose robot 1 carriages read ``robot1_offset_m`` high."""
    offsets = [robot1_offset_m] * 3 + [0.0] * 3
    path = tmp_path / "rig.yaml"
    path.write_text("robot: delta_array\nserial: {port: /dev/null}\n"
                    f"joints: {{sign: [1, 1, 1, 1, 1, 1], zero_offset: {offsets}}}\n")
    return path


def test_sim_with_a_rig_executes_what_the_host_believes_against_the_nominal_robot(tmp_path, capsys, unverified):
    """--sim --rig: the host applies the rig's calibration, the simulated robot is the scenario's nominal one."""
    passage_push().write(tmp_path / "delta.json")
    runs = {}
    for offset in (0.0, 0.025):  # robot 1's fingertip 2.5 cm higher than the host believes: over the block
        code, report, err = _run(capsys, "--robot", "delta_array", "--plan", str(tmp_path / "delta.json"), "--sim",
                                 "--rig", str(_delta_rig(tmp_path, offset)), "--log", str(tmp_path / "run.mcap"))
        assert code == 1, err  # a 1 cm push: short of the goal either way
        runs[offset] = report["physics"]
    assert runs[0.0]["failure"] == "drift"  # a nominal rig follows the 1 cm push as without one
    assert runs[0.025]["failure"] != "drift" and runs[0.025]["max_plan_deviation"] > runs[0.0]["max_plan_deviation"]


def test_true_encoder_offsets_move_the_physics_and_a_rig_that_knows_them_cancels_them(tmp_path):
    from hidex.calibration.adapter import calibrated_robot
    from hidex.hardware.config import default_config, load_rig
    from hidex.hardware.prepare import prepare_plan
    from hidex.robots import make_robot
    from hidex.scenario import load
    from hidex.scene.scene import Scene
    from hidex.sim.outcome import judge
    from hidex.sim.simulation import simulate

    scenario, plan = load("passage_2"), passage_push()
    truth = load_rig(_delta_rig(tmp_path, 0.025), "delta_array").calibration
    config = default_config("delta_array")
    failures = {}
    for name, believed in (("nominal", None), ("calibrated", truth)):
        robot = calibrated_robot(scenario, believed)
        prepared = prepare_plan(plan, scenario, robot, config, Scene.from_scenario(scenario), config.grip,
                                verify=False)
        run = simulate(prepared, scenario, config, robot, true_robot=make_robot(scenario), true_joints=truth.joints)
        failures[name] = judge(run.report, run.recording, prepared, plan, scenario).failure
    assert failures["nominal"] != "drift"  # the drive reads 2.5 cm high: robot 1 is really 2.5 cm lower
    assert failures["calibrated"] == "drift"  # the host that knows the offsets follows the plan


@pytest.mark.slow
def test_the_hold_margin_keeps_a_plate_up_while_a_finger_relocates(tmp_path, capsys):
    """occluded_grasp seed 2's plan (tests/data/physics): its plate, leaning on the block and a little
    off its planned pose, fell while finger 1 relocated until the staying finger pressed
    ``grip.hold_margin`` above its holding force (docs/execution.md, Grip)."""
    from pathlib import Path

    plan = Path(__file__).parent / "data" / "physics" / "occluded_grasp-2.json"
    code, report, err = _run(capsys, "--robot", "ddhand", "--plan", str(plan))
    assert code == 0 and report["reached_goal"], err
    rig = tmp_path / "rig.yaml"
    rig.write_text("robot: ddhand\ncan: {}\ngrip: {hold_margin: 0}\n")
    code, report, err = _run(capsys, "--robot", "ddhand", "--plan", str(plan), "--rig", str(rig))
    assert code == 1 and report["physics"]["failure"].startswith("lost contact"), err
