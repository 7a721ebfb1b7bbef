"""hidex-run as a user runs it: report keys, exit codes, one-line errors, logs."""

import json
import os
import shutil
import subprocess
import sys

import pytest

from hidex.cli import run as run_module
from hidex.cli.run import main
from recorded_plans import recorded_plan, unverified  # noqa: F401 (a fixture)
from test_hw_support import ddhand_plan, read_log

REPORT_KEYS = {"robot", "control_rate_hz", "frames_sent", "deadline_misses", "duration_s", "max_joint_tracking_error",
               "object_final_position_error", "object_final_rotation_error_rad", "reached_goal", "fault"}


@pytest.fixture(scope="module")
def plans(tmp_path_factory):
    """The planner's plans of peg_in_hole_side and passage_6 (tests/data/plans), which pass pre-flight."""
    folder = tmp_path_factory.mktemp("plans")
    shutil.copy(recorded_plan("peg_in_hole_side"), folder / "ddhand.json")
    shutil.copy(recorded_plan("passage_6"), folder / "delta.json")
    return folder


def run_json(capsys, *args):
    code = main(list(args) + ["--json", "--no-physics"])  # the stack's contract; physics: test_sim_e2e.py
    out = capsys.readouterr()
    return code, (json.loads(out.out) if out.out.strip() else None), out.err


def test_ddhand_plan_runs_in_simulation_and_reports(plans, tmp_path, capsys):
    code, report, err = run_json(capsys, "--robot", "ddhand", "--plan", str(plans / "ddhand.json"),
                                 "--log", str(tmp_path / "run.mcap"))
    assert code == 0, err
    assert REPORT_KEYS <= report.keys()
    assert report["robot"] == "ddhand" and report["control_rate_hz"] == 12_000 and report["fault"] is None
    assert report["deadline_misses"] == 0 and report["frames_sent"] > 12_000 * report["duration_s"]
    assert report["object_final_position_error"] is None and report["reached_goal"] is None  # no physics here
    summary, topics = read_log(tmp_path / "run.mcap")
    assert {"/plan", "/scene", "/tf", "/joint_targets", "/feedback", "/events", "/run/report"} <= topics.keys()


def test_a_finger_planned_beyond_the_grip_is_warned_of_on_stderr_and_in_the_report(plans, tmp_path, capsys,
                                                                                    unverified):
    """A hand-made plan: pre-flight's plan check refuses forces beyond the scenario's bound (1 N, the
    grip's); a scenario with a larger bound or none gets this warning."""
    _, _, plan = ddhand_plan()
    plan.steps[1].forces = [1.5 * plan.steps[1].fingers[0].normal, None]  # the DDHand grips with at most 1 N
    plan.write(tmp_path / "strong.json")
    code, report, err = run_json(capsys, "--robot", "ddhand", "--plan", str(tmp_path / "strong.json"),
                                 "--log", str(tmp_path / "run.mcap"))
    assert code == 0, err
    assert err.startswith("warning: finger 1 is planned to press with up to 1.5 N (step 1)")
    assert report["warnings"] == [err.removeprefix("warning: ").strip()]
    code, report, err = run_json(capsys, "--robot", "ddhand", "--plan", str(plans / "ddhand.json"),
                                 "--log", str(tmp_path / "run2.mcap"))
    assert report["warnings"] == [] and "warning" not in err


def test_delta_plan_runs_in_simulation(plans, tmp_path, capsys):
    code, report, err = run_json(capsys, "--robot", "delta_array", "--plan", str(plans / "delta.json"),
                                 "--log", str(tmp_path / "run.mcap"))
    assert code == 0, err
    assert report["control_rate_hz"] == 500 and report["fault"] is None and report["deadline_misses"] == 0


@pytest.mark.parametrize(("robot", "unit"), [("ddhand", "rad"), ("delta_array", "m")])
def test_the_text_report_gives_the_tracking_error_with_its_unit(plans, tmp_path, capsys, robot, unit):
    plan = plans / ("ddhand.json" if robot == "ddhand" else "delta.json")
    code = main(["--robot", robot, "--plan", str(plan), "--log", str(tmp_path / "run.mcap"), "--no-physics"])
    out = capsys.readouterr().out.splitlines()
    assert code == 0 and out[0] == f"{robot}: completed"
    error = out[1].rsplit("max tracking error ", 1)[1]
    assert error.endswith(f" {unit}") and float(error.split()[0]) >= 0


def test_an_injected_fault_exits_1_with_its_kind_and_an_intact_log(plans, tmp_path, capsys):
    code, report, _ = run_json(capsys, "--robot", "ddhand", "--plan", str(plans / "ddhand.json"),
                               "--log", str(tmp_path / "run.mcap"), "--inject-fault", "bus-off@0.2")
    assert code == 1 and report["fault"] == "bus-off" and report["injected_fault"] == "bus-off"
    assert read_log(tmp_path / "run.mcap")[1]["/run/report"][0]["fault"] == "bus-off"


def test_sigint_is_a_controlled_stop_with_exit_130(plans, tmp_path, capsys):
    code, report, _ = run_json(capsys, "--robot", "ddhand", "--plan", str(plans / "ddhand.json"),
                               "--log", str(tmp_path / "run.mcap"), "--inject-fault", "sigint@0.3")
    assert code == 130 and report["fault"] == "interrupted"
    assert 0.3 <= report["duration_s"] < report["planned_duration_s"]


@pytest.mark.parametrize(
    "args, message",
    [
        (["--robot", "delta_array", "--plan", "{ddhand}"], "made for robot 'ddhand', not 'delta_array'"),
        (["--robot", "ddhand", "--plan", "{ddhand}", "--inject-fault", "meteor"], "unknown kind 'meteor'"),
        (["--robot", "ddhand", "--plan", "{ddhand}", "--inject-fault", "bus-off@soon"], "'soon' is not a number"),
        (["--robot", "ddhand", "--plan", "{ddhand}", "--hardware"], "--hardware needs --rig"),
        (["--robot", "ddhand", "--plan", "{ddhand}", "--hardware", "--rig", "{rig}", "--inject-fault", "bus-off"],
         "simulation drill"),
        (["--robot", "ddhand", "--plan", "{ddhand}", "--hardware", "--rig", "{badrig}"], "can.chanel: unknown key"),
        (["--robot", "ddhand", "--plan", "{notjson}"], "not JSON"),
        (["--robot", "ddhand", "passage_6", "--plan", "{ddhand}"], "its robot is 'delta_array'"),
        (["--robot", "ddhand"], "give a SCENARIO"),
        # refused before planning (it took 8 s of planning to say so)
        (["--robot", "delta_array", "occluded_grasp"], "scenario 'occluded_grasp' is for the ddhand (--robot ddhand)"),
        (["--robot", "ddhand", "pick_card"], "scenario 'pick_card' has free sphere fingertips"),
        (["--robot", "ddhand", "occluded_grasp", "--seed", "-1"], "--seed: must be ≥ 0, got -1"),
        (["--robot", "ddhand", "occluded_grasp", "--time-limit", "0"], "--time-limit: must be > 0, got 0"),
        (["--robot", "ddhand", "--plan", "{ddhand}", "--trials", "1", "--trial-seed", "-2"], "--trial-seed: must be ≥ 0"),
        (["--robot", "ddhand", "--plan", "{ddhand}", "--render", "keyframes.txt"], "the file must end in .png"),
        (["--robot", "ddhand", "--plan", "{ddhand}", "--log", "{notjson}/run.mcap"], "/run.mcap: cannot write it ("),
    ],
)
def test_bad_input_exits_2_with_one_line(plans, tmp_path, capsys, args, message):
    (tmp_path / "rig.yaml").write_text("robot: ddhand\ncan: {interface: virtual, channel: x}\n")
    (tmp_path / "bad.yaml").write_text("robot: ddhand\ncan: {chanel: can0}\n")
    (tmp_path / "plan.txt").write_text("not a plan")
    paths = {"ddhand": plans / "ddhand.json", "rig": tmp_path / "rig.yaml", "badrig": tmp_path / "bad.yaml",
             "notjson": tmp_path / "plan.txt"}
    code = main([a.format(**paths) for a in args])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith("error: ") and err.count("\n") == 1 and message in err


@pytest.mark.parametrize("rig, robot, scenario, message", [
    ("robot: ddhand\ncan: {interface: socketcan, channel: hidex-no-such-can}\n", "ddhand", "occluded_grasp",
     "--hardware: cannot open CAN socketcan:hidex-no-such-can: "),
    ("robot: delta_array\nserial: {port: /dev/hidex-no-such-port}\n", "delta_array", "passage_6",
     "--hardware: cannot open serial port '/dev/hidex-no-such-port': no such device; nothing was planned or moved"),
])
def test_a_missing_link_is_refused_before_planning(tmp_path, capsys, monkeypatch, rig, robot, scenario, message):
    (tmp_path / "rig.yaml").write_text(rig)

    def planned(args):
        raise AssertionError("the scenario was loaded and planned before the link was tried")

    monkeypatch.setattr(run_module, "_scenario_and_planner", planned)
    code = main(["--robot", robot, scenario, "--hardware", "--rig", str(tmp_path / "rig.yaml")])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error: " + message) and err.count("\n") == 1


def test_console_script(plans, tmp_path):
    script = os.path.join(os.path.dirname(sys.executable), "hidex-run")
    done = subprocess.run([script, "--robot", "ddhand", "--plan", str(plans / "ddhand.json"), "--json",
                           "--log", str(tmp_path / "run.mcap"), "--no-physics"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["fault"] is None


@pytest.mark.slow
def test_module_entry_point_and_a_default_log_under_runs(plans, tmp_path):
    done = subprocess.run([sys.executable, "-m", "hidex.cli.run", "--robot", "ddhand", "--plan",
                           str(plans / "ddhand.json"), "--no-physics"], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "ddhand: completed" in done.stdout
    (log,) = (tmp_path / "runs").glob("ddhand-peg_in_hole_side-*.mcap")
    assert read_log(log)[1]["/run/report"][0]["fault"] is None


def test_a_plan_beyond_the_hand_is_refused_before_anything_starts(tmp_path, capsys, unverified):
    """Pre-flight runs before the device is touched: exit 2, one line, no log, no stream (a hand-made
    plan, past the plan check, so that reach refuses it)."""
    from test_hw_support import plan_step

    _, robot, plan = ddhand_plan()
    pose = plan.steps[-1].pose.copy()
    pose[0] += 4.0  # 4 cm sideways: finger 2 would need a joint angle past its limit
    plan.steps.append(plan_step(robot, pose, plan.steps[-1].fingers, plan.steps[-1].pose))
    plan.write(tmp_path / "far.json")
    code = main(["--robot", "ddhand", "--plan", str(tmp_path / "far.json"), "--log", str(tmp_path / "run.mcap")])
    err = capsys.readouterr().err
    assert code == 2 and "plan step 4" in err and "unreachable" in err and err.count("\n") == 1
    assert not (tmp_path / "run.mcap").exists()


def test_the_run_log_draws_the_executed_fingertip_paths(plans, tmp_path, capsys):
    code, _, _ = run_json(capsys, "--robot", "ddhand", "--plan", str(plans / "ddhand.json"),
                          "--log", str(tmp_path / "run.mcap"))
    assert code == 0
    static = read_log(tmp_path / "run.mcap")[1]["/scene"][0]["entities"]
    paths = next(e for e in static if e["id"] == "fingertip_paths")
    assert len(paths["lines"]) == 2 and all(len(line["points"]) > 10 for line in paths["lines"])
