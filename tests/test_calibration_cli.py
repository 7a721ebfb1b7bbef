"""hidex-calibrate end to end against the mock peers, and the rig files it writes run on hidex-run --hardware.

Each pipeline starts from a nominal rig, hides a perturbed truth in the mock devices
(``perturb``), recovers it (joint zeros / carriage offsets, record, frames), checks it on a
fresh session at the plan's start pose (``verify``) and shows what the calibration buys
(``simulate``: the nominal rig misplaces the DDHand's fingertips by more than 1 mm, the
calibrated one by a small fraction of it). Finally ``hidex-run --hardware --rig`` executes a
plan with the written rig against a mock device listening on the rig's own link.
"""

import io
import json
from contextlib import redirect_stderr, redirect_stdout

import numpy as np
import pytest
import yaml

from hidex.calibration.adapter import calibrated_robot
from hidex.calibration.kinematics import rig_kinematics
from hidex.cli.calibrate import main as calibrate
from hidex.cli.run import main as run  # at import: its progress bar binds sys.stderr then
from hidex.hardware.config import default_config, load_rig
from hidex.hardware.prepare import prepare_plan
from hidex.hardware.protocol_can import ANGLE_MAX
from hidex.scene.scene import Scene
from hidex.sim.peers.harness import simulated_ddhand, simulated_delta
from test_calibration_rig import RIGS
from recorded_plans import plan_check_skipped, unverified  # noqa: F401 (a fixture)
from test_hw_support import ddhand_plan, delta_plan


def cli(*args) -> tuple[int, dict | None, str]:
    """Run hidex-calibrate in-process with --json; (exit code, the last JSON line, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = calibrate([str(a) for a in args] + ["--json"])
    lines = out.getvalue().strip().splitlines()
    return code, (json.loads(lines[-1]) if lines else None), err.getvalue()


def base_rig(tmp_path, kind: str) -> str:
    doc = yaml.safe_load((RIGS / f"{kind}.yaml").read_text())
    if kind == "ddhand":
        doc["hand"]["pose"] = [0.0, 0.0, 0.11, 0.0, 0.0, 0.0, 1.0]  # peg_in_hole_side's mounting
        doc["can"] = {"interface": "virtual", "channel": "hidex-calibration-test"}
    path = tmp_path / f"{kind}-nominal.yaml"
    path.write_text(yaml.safe_dump(doc))
    return str(path)


def pipeline(tmp_path, kind: str, plan, zero_command: str, noise: str, shift: str) -> dict:
    base = base_rig(tmp_path, kind)
    f = {name: tmp_path / f"{kind}-{name}" for name in
         ("truth.yaml", "zeros.yaml", "s.csv", "m.csv", "rig.yaml", "s2.csv", "m2.csv", "plan.json")}
    plan.write(f["plan.json"])
    sim = ["--sim", f["truth.yaml"]]
    steps = [
        ["perturb", "--rig", base, "--out", f["truth.yaml"], "--seed", "4", "--shift", shift],
        [zero_command, "--rig", base, "--out", f["zeros.yaml"], *sim, "--encoder-noise", noise, "--readings", "4"],
        ["record", "--rig", f["zeros.yaml"], "--out", f["s.csv"], *sim, "--measured-out", f["m.csv"], "--poses", "4",
         "--readings", "2", "--tracker-noise", "5e-5", "--tracker-outliers", "1", "--encoder-noise", noise],
        ["frames", "--rig", f["zeros.yaml"], "--session", f["s.csv"], "--measured", f["m.csv"], "--out", f["rig.yaml"]],
        ["record", "--rig", f["rig.yaml"], "--out", f["s2.csv"], *sim, "--measured-out", f["m2.csv"], "--plan",
         f["plan.json"], "--tracker-noise", "5e-5", "--seed", "9"],
        ["verify", "--rig", f["rig.yaml"], "--session", f["s2.csv"], "--measured", f["m2.csv"]],
        ["simulate", "--rig", base, *sim, "--plan", f["plan.json"]],
        ["simulate", "--rig", f["rig.yaml"], *sim, "--plan", f["plan.json"]],
    ]
    results = {}
    for step in steps:
        code, out, err = cli(*step)
        results.setdefault(step[0], []).append((code, out, err))
    return {"files": f, "base": base, **results}


@pytest.fixture(scope="module")
def ddhand(tmp_path_factory):
    with plan_check_skipped():  # a hand-made plan: what miscalibration does to it is the question
        return pipeline(tmp_path_factory.mktemp("ddhand"), "ddhand", ddhand_plan()[2], "joint-zeros", "2e-4", "0.003")


@pytest.fixture(scope="module")
def delta(tmp_path_factory):
    with plan_check_skipped():
        return pipeline(tmp_path_factory.mktemp("delta"), "delta_array", delta_plan()[2], "carriage-offsets", "2e-5",
                        "0.0005")


@pytest.mark.parametrize("name", ["ddhand", "delta"])
def test_every_step_succeeds_and_recovers_the_hidden_truth(request, name):
    result = request.getfixturevalue(name)
    for step in ("perturb", "joint-zeros" if name == "ddhand" else "carriage-offsets", "record", "frames", "verify"):
        for code, out, err in result[step]:
            assert code == 0, (step, err)
    f = result["files"]
    truth, rig = load_rig(f["truth.yaml"]).calibration, load_rig(f["rig.yaml"]).calibration
    assert np.array_equal(rig.joints.sign, truth.joints.sign)
    tol = truth.tolerance_m
    # offsets: 4.5 sigma of a 3-pose x 4-reading mean (noise 2e-4 rad / 2e-5 m plus the wire's quantisation)
    noise, lsb = (2e-4, 1e-4) if name == "ddhand" else (2e-5, 2e-6)
    assert np.abs(rig.joints.zero_offset - truth.joints.zero_offset).max() <= 4.5 * np.hypot(noise, lsb / 12**0.5) / 12**0.5
    frames = result["frames"][0][1]
    assert frames["passed"] and sum(r["outlier"] for r in frames["residuals"]) == 1  # the injected tracker outlier
    verify = result["verify"][0][1]
    assert verify["max_m"] < 0.2 * tol  # the start-pose check on a fresh session
    assert set(rig.records) == {"joint_zeros", "frames"}


def test_calibration_turns_a_failing_ddhand_rig_into_one_well_inside_the_paper_tolerance(ddhand):
    (nominal_code, nominal, nominal_err), (calibrated_code, calibrated, _) = ddhand["simulate"]
    assert nominal_code == 1 and not nominal["within_tolerance"] and nominal["start_error_m"] > 1e-3
    assert "misplaces the fingertips by up to" in nominal_err and nominal_err.count("\n") == 1
    assert calibrated_code == 0 and calibrated["max_error_m"] < 0.2e-3 and calibrated["fault"] is None


def test_the_delta_calibration_also_beats_the_nominal_rig(delta):
    (_, nominal, _), (code, calibrated, _) = delta["simulate"]
    assert code == 0 and calibrated["max_error_m"] < 0.1 * nominal["max_error_m"] and calibrated["max_error_m"] < 1e-3


def _run_hardware(tmp_path, rig_path, plan_path, kind, link: dict) -> tuple[int, dict]:
    doc = yaml.safe_load(rig_path.read_text())
    doc.update(link)
    doc["safety"] = {"feedback_timeout_s": 2.0}  # the mock shares this process's CPU
    hw_rig = tmp_path / f"{kind}-hw.yaml"
    hw_rig.write_text(yaml.safe_dump(doc))
    out = io.StringIO()
    with redirect_stdout(out):
        code = run(["--robot", kind, "--plan", str(plan_path), "--hardware", "--rig", str(hw_rig), "--json",
                    "--log", str(tmp_path / "run.mcap")])
    return code, json.loads(out.getvalue())


def _start(rig_path, plan, scenario, kind):
    config = load_rig(rig_path, kind)
    robot = calibrated_robot(scenario, config.calibration)
    return prepare_plan(plan, scenario, robot, config, Scene.from_scenario(scenario),
                        verify=False).trajectory.positions[0]


def test_the_written_ddhand_rig_runs_a_plan_on_hidex_run_hardware(ddhand, tmp_path, unverified):
    scenario, _, plan = ddhand_plan()
    f = ddhand["files"]
    home = _start(f["rig.yaml"], plan, scenario, "ddhand")
    wide = np.full(4, ANGLE_MAX)
    with simulated_ddhand(default_config("ddhand"), -wide, wide, home) as sim:
        code, report = _run_hardware(tmp_path, f["rig.yaml"], f["plan.json"], "ddhand",
                                     {"can": {"interface": "virtual", "channel": sim.link.channel}})
    assert code == 0 and report["fault"] is None and report["frames_sent"] > 0


def test_the_written_delta_rig_runs_a_plan_on_hidex_run_hardware(delta, tmp_path, unverified):
    scenario, _, plan = delta_plan()
    f = delta["files"]
    home = _start(f["rig.yaml"], plan, scenario, "delta_array")
    n = len(home)
    config = load_rig(f["rig.yaml"], "delta_array")
    with simulated_delta(config, np.zeros(n), np.full(n, 0.13), home) as sim:
        code, report = _run_hardware(tmp_path, f["rig.yaml"], f["plan.json"], "delta_array",
                                     {"serial": {"port": sim.port, "baudrate": 57600}})
    assert code == 0 and report["fault"] is None


@pytest.mark.parametrize(
    "args, words",
    [
        (["carriage-offsets", "--rig", "{ddhand}", "--out", "x.yaml"], "carriage-offsets calibrates a delta_array"),
        (["joint-zeros", "--rig", "{ddhand}", "--out", "x.yaml"], "needs an operator"),
        (["record", "--rig", "{ddhand}", "--out", "s.csv", "--sim", "{ddhand}"], "--measured-out"),
        (["frames", "--rig", "{ddhand}", "--session", "{session}", "--measured", "{two}", "--out", "x.yaml"],
         "hand frame: 2 measured points; a frame needs at least 3"),
        (["frames", "--rig", "{ddhand}", "--session", "{session}", "--measured", "{line}", "--out", "x.yaml"],
         "lie on one line"),
        (["frames", "--rig", "{ddhand}", "--session", "{session}", "--measured", "{stranger}", "--out", "x.yaml"],
         "point 7 is not a pose of the session"),
        (["verify", "--rig", "{ddhand}", "--session", "{session}", "--measured", "{header}"], "header: expected"),
        (["verify", "--rig", "{ddhand}", "--session", "{session}", "--measured", "{nan}"], "line 3: y_mm: must be finite"),
    ],
)
def test_bad_input_exits_2_with_one_clear_line(tmp_path, args, words):
    base = base_rig(tmp_path, "ddhand")
    kin = rig_kinematics(load_rig(base).calibration)
    x = np.array([-0.02, -0.015, -0.01, -0.005])
    joints, ok = kin.local_ik(np.stack([np.array([[v, 0, -0.065], [-v, 0, -0.065]]) for v in x]))  # on one line
    assert ok.all()
    (tmp_path / "s.csv").write_text(",".join(("point", *kin.joint_names)) + "\n" + "".join(
        f"{k},{','.join(map(str, row))}\n" for k, row in enumerate(joints)))
    files = {"ddhand": base, "session": tmp_path / "s.csv"}
    contents = {
        "two": "point,finger,x_m,y_m,z_m\n0,1,0,0,0\n1,1,0.01,0,0\n",
        "line": "point,finger,x_m,y_m,z_m\n" + "".join(f"{k},{f},{0.01 * k},0,{f}\n" for k in range(4) for f in (1, 2)),
        "stranger": "point,finger,x_m,y_m,z_m\n7,1,0,0,0\n",
        "header": "point,finger,x,y,z\n0,1,0,0,0\n",
        "nan": "point,finger,x_mm,y_mm,z_mm\n0,1,0,0,0\n1,1,0,nan,0\n",
    }
    for name, text in contents.items():
        (tmp_path / f"{name}.csv").write_text(text)
        files[name] = tmp_path / f"{name}.csv"
    code, _, err = cli(*(a.format(**files) for a in args))
    assert code == 2 and err.startswith("error: ") and err.count("\n") == 1 and words in err, err
