"""Bad input never gets through (issue 26): every file a command reads ends in one ``error:`` line
naming the file and the field, exit 2, no traceback — unreadable files, folders, special files,
bombs, huge counts, wrong types, contradictions."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import pytest

from hidex import files
from hidex.cli import calibrate as calibrate_cli
from hidex.cli import plan as plan_cli
from hidex.cli import run as run_cli
from hidex.hardware.config import RigError, load_rig
from hidex.plan import Plan, PlanFormatError
from hidex.scenario.shipped import shipped_path

DDHAND_RIG = "robot: ddhand\ncan: {}\n"
DELTA_RIG = "robot: delta_array\nserial: {port: /dev/ttyUSB0}\n"


def bad_input(capsys, main, *argv) -> str:
    """Run a CLI in-process; it must exit 2 with exactly one error line and no traceback."""
    code = main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err, err
    return err


def write(tmp_path: Path, name: str, text: str | bytes) -> Path:
    path = tmp_path / name
    (path.write_bytes if isinstance(text, bytes) else path.write_text)(text)
    return path


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory) -> Path:
    from test_hw_support import ddhand_plan

    path = tmp_path_factory.mktemp("plan") / "plan.json"
    ddhand_plan()[2].write(path)
    return path


# ---- files that cannot be read ---------------------------------------------------------------


def test_read_bytes_refuses_folders_special_files_and_large_files(tmp_path):
    os.mkfifo(tmp_path / "fifo")
    cases = {tmp_path: "is a folder, not a file", tmp_path / "fifo": "is not a regular file",
             Path("/dev/zero"): "is not a regular file", tmp_path / "none": "no such file"}
    for path, message in cases.items():
        with pytest.raises(files.UnreadableFile, match=message):
            files.read_bytes(path)
    big = write(tmp_path, "big", b"x" * 2000)
    with pytest.raises(files.UnreadableFile, match="at most 1000 bytes is read"):
        files.read_bytes(big, limit=1000)
    if Path("/proc/self/mem").exists():
        with pytest.raises(files.UnreadableFile, match="cannot read it"):
            files.read_bytes("/proc/self/mem")


@pytest.fixture
def unreadable(monkeypatch):
    """Files named ``*locked*`` raise PermissionError as for a non-root user (tests run as root)."""
    real_open = open

    def fake_open(path, *args, **kwargs):
        if "locked" in str(path):
            raise PermissionError(13, "Permission denied", str(path))
        return real_open(path, *args, **kwargs)

    monkeypatch.setattr(files, "open", fake_open, raising=False)


def test_unreadable_scenario_mesh_points_and_rig_files_are_named(tmp_path, capsys, unreadable, plan_file):
    locked = write(tmp_path, "locked.yaml", shipped_path("pick_card").read_text())
    assert "locked.yaml: cannot read it (permission denied)" in bad_input(capsys, plan_cli.main, locked, "--validate")
    write(tmp_path, "locked_points.csv", "0,0,0,1,0,0\n")
    text = shipped_path("pick_card").read_text()
    start, end = text.index("    points:\n"), text.index("  weight:")
    scenario = write(tmp_path, "card.yaml", text[:start] + "    file: locked_points.csv\n" + text[end:])
    err = bad_input(capsys, plan_cli.main, scenario, "--validate")
    assert "object.surface_points.file: " in err and "locked_points.csv: cannot read it (permission denied)" in err
    mesh = write(tmp_path, "locked.stl", b"solid x\nendsolid x\n")
    mesh_scenario = write(tmp_path, "mesh.yaml", "format: hidex/1\nobject:\n  shape: {mesh: {file: locked.stl}}\n")
    err = bad_input(capsys, plan_cli.main, mesh_scenario, "--validate")
    assert f"object.shape.mesh.file: mesh {mesh}: cannot read it (permission denied)" in err
    rig = write(tmp_path, "locked_rig.yaml", DDHAND_RIG)
    err = bad_input(capsys, run_cli.main, "--robot", "ddhand", "--plan", plan_file, "--rig", rig, "--no-physics")
    assert "locked_rig.yaml: cannot read it (permission denied)" in err
    err = bad_input(capsys, plan_cli.main, "--verify", write(tmp_path, "locked.json", "{}"))
    assert "locked.json: cannot read it (permission denied)" in err


def test_folders_are_refused_as_plan_rig_and_mesh(tmp_path, capsys, plan_file):
    folder = tmp_path / "folder.json"
    folder.mkdir()
    assert "folder.json: is a folder, not a file" in bad_input(capsys, plan_cli.main, "--verify", folder)
    err = bad_input(capsys, run_cli.main, "--robot", "ddhand", "--plan", plan_file, "--rig", folder, "--no-physics")
    assert "is a folder, not a file" in err
    err = bad_input(capsys, calibrate_cli.main, "perturb", "--rig", folder, "--out", tmp_path / "out.yaml")
    assert "is a folder, not a file" in err and not (tmp_path / "out.yaml").exists()
    (tmp_path / "m.stl").mkdir()
    scenario = write(tmp_path, "s.yaml", "format: hidex/1\nobject:\n  shape: {mesh: {file: m.stl}}\n")
    assert "object.shape.mesh.file: " in bad_input(capsys, plan_cli.main, scenario, "--validate")


def test_a_fifo_scenario_is_refused_without_blocking(tmp_path, capsys):
    os.mkfifo(tmp_path / "fifo.yaml")
    assert "is not a regular file" in bad_input(capsys, plan_cli.main, tmp_path / "fifo.yaml", "--validate")


# ---- YAML bombs, nesting, encodings ----------------------------------------------------------

BOMB = "".join(f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]\n" for i in range(1, 9))


def test_alias_bombs_are_refused_in_rigs_and_scenarios(tmp_path, capsys):
    anchors = "[&a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1], " + ", ".join(
        f"&a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 9)) + "]"
    rig = write(tmp_path, "bomb.yaml", DELTA_RIG + f"stream: {{module_ids: {anchors}}}\n")
    with pytest.raises(RigError, match="aliases expand to more than 1,000,000 values"):
        load_rig(rig)
    scenario = write(tmp_path, "bomb_scenario.yaml", "a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + BOMB)
    assert "aliases expand" in bad_input(capsys, plan_cli.main, scenario, "--validate")


def test_a_value_containing_itself_is_refused(tmp_path):
    with pytest.raises(RigError, match="contains itself"):
        load_rig(write(tmp_path, "loop.yaml", DDHAND_RIG + "can: &x {options: {a: *x}}\n".replace("can", "grip")))


def test_a_rig_that_is_not_utf8_is_named(tmp_path):
    with pytest.raises(RigError, match="not a UTF-8 text file"):
        load_rig(write(tmp_path, "rig.yaml", b"robot: ddhand\ncan: {\xff\xfe}\n"))


# ---- rig values: types, wire-format ranges, contradictions -----------------------------------


@pytest.mark.parametrize("text, field, message", [
    (DDHAND_RIG.replace("{}", "{nominal_bitrate: [1, 2]}"), "can.nominal_bitrate", "expected a number, got a list"),
    (DDHAND_RIG + "stream: {queue_capacity: 1000000000000}\n", "stream.queue_capacity", "at most 65535"),
    (DDHAND_RIG + "stream: {stream_lead: 5000}\n", "stream.stream_lead", "queue_capacity 1024"),
    (DDHAND_RIG + "grip: {min_force: 5, max_force: 1}\n", "grip.min_force", "above grip.max_force"),
    (DDHAND_RIG + "grip: {stiffness: .nan}\n", "grip.stiffness", "NaN"),
    (DDHAND_RIG + "stream: {feedback_divisor: 100000}\n", "stream.feedback_divisor", "feedback_timeout_s"),
    (DDHAND_RIG + "stream: {heartbeat_hz: 10}\n", "stream.heartbeat_hz", "device_watchdog_s"),
    (DDHAND_RIG + "limits: {velocity: [1, 2, 3]}\n", "limits.velocity", "4 (one per DDHand joint)"),
    (DDHAND_RIG + "limits: {velocity: [[1], 2, 3, 4]}\n", "limits.velocity[0]", "got a list"),
    (DDHAND_RIG.replace("{}", "{data_bitrate: 500000}"), "can.data_bitrate", "below can.nominal_bitrate"),
    (DELTA_RIG + "stream: {module_ids: [1, 1]}\n", "stream.module_ids[1]", "listed twice"),
    (DELTA_RIG + "stream: {module_ids: [255]}\n", "stream.module_ids[0]", "at most 254"),
    (DELTA_RIG + "stream: {chunk_capacity: 300}\n", "stream.chunk_capacity", "at most 255"),
    (DELTA_RIG + "stream: {waypoints_per_chunk: 33}\n", "stream.waypoints_per_chunk", "at most 32"),
    (DELTA_RIG + "stream: {stream_lead_chunks: 8}\n", "stream.stream_lead_chunks", "chunk_capacity 8"),
    (DELTA_RIG + "stream: {robots_per_module: 5}\n", "stream.robots_per_module", "at most 4"),
    (DELTA_RIG + "stream: {poll_hz: 1}\n", "stream.poll_hz", "feedback_timeout_s"),
    ("robot: [ddhand]\ncan: {}\n", "robot", "got a list of 1"),
    ("- robot\n", "", "expected a mapping at the top level"),
])
def test_rig_values_are_checked_against_their_range_and_each_other(tmp_path, text, field, message):
    with pytest.raises(RigError, match=re.escape(message)) as caught:
        load_rig(write(tmp_path, "rig.yaml", text))
    assert caught.value.field == field


def test_a_contradictory_rig_is_refused_by_hidex_run_with_exit_2_and_nothing_written(tmp_path, capsys, plan_file):
    rig = write(tmp_path, "rig.yaml", DELTA_RIG + "stream: {module_ids: [1, 1]}\n")
    log = tmp_path / "run.mcap"
    err = bad_input(capsys, run_cli.main, "--robot", "delta_array", "--plan", plan_file, "--rig", rig,
                    "--no-physics", "--log", log)
    assert "stream.module_ids[1]: module id 1 is listed twice" in err and not log.exists()


def test_too_few_module_ids_for_the_robots_is_a_clear_error():
    from hidex.errors import HidexError
    from hidex.hardware.config import ChunkStream
    from hidex.hardware.serial_layout import module_layout

    with pytest.raises(HidexError, match="6 delta robots at 4 per module need 2 modules, only 1 module ids"):
        module_layout(18, ChunkStream(module_ids=(3,)))


# ---- plans -------------------------------------------------------------------------------------


def plan_doc(plan_file: Path) -> dict:
    return json.loads(plan_file.read_text())


def test_a_deeply_nested_plan_is_refused(tmp_path, capsys):
    deep = write(tmp_path, "deep.json", "[" * 100_000 + "]" * 100_000)
    assert "nested deeper than 32 levels" in bad_input(capsys, plan_cli.main, "--verify", deep)
    deep = write(tmp_path, "deep2.json", json.dumps({"schema": "hidex.plan/1", "planner": [[[[[[[[]]]]]]]] * 1}
                                                    ).replace("[]", "[" * 40 + "]" * 40))
    with pytest.raises(PlanFormatError, match="nested deeper"):
        Plan.read(deep)


@pytest.mark.parametrize("edit, message", [
    (lambda d: d["steps"][1]["path"][0].__setitem__(slice(3, 7), [0, 0, 0, 0]),
     r"steps\[1\].path\[0\]: the quaternion \[qx, qy, qz, qw\] is zero"),
    (lambda d: d["steps"][2]["path"][0].__setitem__(3, float("nan")), r"steps\[2\].path\[0\]: .* a NaN"),
    (lambda d: d["steps"][0].__setitem__("pose", [0, 0, 0, 0, 0, 0, 0]), r"steps\[0\].pose: the quaternion .* zero"),
    (lambda d: d["robot"].__setitem__("finger_count", True), r"robot.finger_count: expected a whole number"),
    (lambda d: d["robot"].__setitem__("finger_count", 0), r"robot.finger_count: expected 1..1000"),
    (lambda d: d.__setitem__("seed", -1), r"seed: expected a whole number 0"),
    (lambda d: d["steps"].__setitem__(0, [1]), r"steps\[0\]: expected an object, got a list"),
    (lambda d: d["steps"][0]["fingers"].__setitem__(0, 3), r"steps\[0\].fingers\[0\]: expected an object"),
    (lambda d: d["steps"][0]["fingers"][0].__setitem__("normal", [0, 0, 0]), r"fingers\[0\].normal: .* zero"),
    (lambda d: d["steps"][0]["path"].clear(), r"steps\[0\].path: expected at least one pose"),
    (lambda d: d["steps"][0]["env_contacts"].append({"point": [0, 0, 0]}), r"env_contacts\[0\]: missing field"),
    (lambda d: d["steps"][0]["pose"].__setitem__(0, 10 ** 400), r"steps\[0\].pose: .* too large"),
    (lambda d: d["steps"][0]["pose"].__setitem__(0, "1"), r"steps\[0\].pose: .* not all numbers"),
    (lambda d: d.__setitem__("statistics", []), r"statistics: expected an object"),
])
def test_plan_fields_are_checked_at_every_depth(plan_file, edit, message):
    doc = plan_doc(plan_file)
    edit(doc)
    with pytest.raises(PlanFormatError, match=message):
        Plan.from_json(json.loads(json.dumps(doc)))


def test_nan_constants_in_a_plan_file_are_named(tmp_path, plan_file):
    path = write(tmp_path, "nan.json", plan_file.read_text().replace("1.0", "NaN", 1))
    with pytest.raises(PlanFormatError, match="NaN is not a number JSON allows"):
        Plan.read(path)


# ---- scenarios: counts, inertia, start support, the goal and the sampling box ----------------

FUZZ = Path(__file__).parent / "data" / "fuzz"


def card(tmp_path: Path, old: str, new: str) -> Path:
    text = shipped_path("pick_card").read_text()
    assert old in text
    return write(tmp_path, "card.yaml", text.replace(old, new))


@pytest.mark.parametrize("count", [10 ** 9, 2 ** 63, 10_001])
def test_sampled_surface_point_counts_are_bounded(tmp_path, capsys, count):
    text = shipped_path("pick_card").read_text()
    start, end = text.index("    points:\n"), text.index("  weight:")
    path = write(tmp_path, "card.yaml", text[:start] + f"    sample: {{count: {count}}}\n" + text[end:])
    err = bad_input(capsys, plan_cli.main, path, "--validate")
    assert "object.surface_points.sample.count: must be ≤ 10,000" in err


def test_a_points_file_with_more_points_than_allowed_needs_a_maximum(tmp_path, capsys):
    rows = "".join(f"{i * 1e-5:.5f},0,0.25,0,0,-1\n" for i in range(10_001))
    write(tmp_path, "many.csv", rows)
    text = shipped_path("pick_card").read_text()
    start, end = text.index("    points:\n"), text.index("  weight:")
    path = write(tmp_path, "card.yaml", text[:start] + "    file: many.csv\n" + text[end:])
    err = bad_input(capsys, plan_cli.main, path, "--validate")
    assert "object.surface_points: 10,001 surface points are left; at most 10,000 are allowed" in err


@pytest.mark.parametrize("matrix, message", [
    ("[1, 0.5, 0, 0, 0, 0,  0, 1, 0, 0, 0, 0,  0, 0, 1, 0, 0, 0,  0, 0, 0, 1, 0, 0,  0, 0, 0, 0, 1, 0,  "
     "0, 0, 0, 0, 0, 1]", "it is not symmetric (row 1, column 2 is 0.5 but row 2, column 1 is 0)"),
    ("[-1, 0, 0, 0, 0, 0,  0, 1, 0, 0, 0, 0,  0, 0, 1, 0, 0, 0,  0, 0, 0, 1, 0, 0,  0, 0, 0, 0, 1, 0,  "
     "0, 0, 0, 0, 0, 1]", "it has an eigenvalue -1 ≤ 0 (indefinite or singular)"),
    ("[" + ", ".join(["0"] * 36) + "]", "it is zero"),
])
def test_a_reference_folder_inertia_must_be_symmetric_positive_definite(tmp_path, capsys, matrix, message):
    import shutil

    folder = tmp_path / "task"
    shutil.copytree(FUZZ / "card_task", folder)
    text = (folder / "setup.yaml").read_text()
    start, end = text.index("object_inertia:"), text.index("free_sphere_robot:")
    (folder / "setup.yaml").write_text(text[:start] + f"object_inertia: {matrix}\n\n" + text[end:])
    err = bad_input(capsys, plan_cli.main, folder, "--validate")
    assert "setup.yaml: object_inertia: must be symmetric positive definite; " + message in err


def test_a_start_under_the_table_is_refused(tmp_path, capsys):
    path = card(tmp_path, "start: [0, 0, 0.25, 0, 0, 0, 1]", "start: [0, 0, -1, 0, 0, 0, 1]")
    err = bad_input(capsys, plan_cli.main, path, "--validate")
    assert "start: the object starts below environment part 'table', touching no part" in err


def test_a_start_nothing_can_hold_is_refused_with_the_planners_own_mechanics(tmp_path, capsys):
    """The delta array reaches a few centimetres above its base: a block 30 cm up falls."""
    text = shipped_path("passage_6").read_text().replace("start: [4.3301, -6.8349, 1.5,", "start: [4.3301, -6.8349, 31.5,")
    path = shipped_path("passage_6").parent / "zz_test_floating_passage.yaml"  # next to its assets
    try:
        path.write_text(text)
        err = bad_input(capsys, plan_cli.main, path, "--validate")
    finally:
        path.unlink()
    assert "start: the object would fall at the start: no environment contact holds it and no finger" in err


def test_a_floating_start_a_robot_can_grasp_is_warned_of(tmp_path, capsys):
    path = card(tmp_path, "start: [0, 0, 0.25, 0, 0, 0, 1]", "start: [0, 0, 3, 0, 0, 0, 1]")
    assert plan_cli.main([str(path), "--validate"]) == 0
    err = capsys.readouterr().err
    assert err.startswith("warning: start: the object touches no environment part at the start")


def test_a_goal_far_outside_the_sampling_box_is_warned_of_and_one_just_outside_is_not(tmp_path, capsys):
    assert plan_cli.main(["pick_card", "--validate"]) == 0  # 1 above the box: one extension step away
    assert capsys.readouterr().err == ""
    path = card(tmp_path, "goal: {pose: [2.5, 0, 1.5,", "goal: {pose: [50, 0, 1.5,")
    assert plan_cli.main([str(path), "--validate"]) == 0
    err = capsys.readouterr().err
    assert err.startswith("warning: goal.pose: the goal position [50, 0, 1.5] lies 45") and \
        "outside the RRT's sampling box planner.rrt.sampling ([-1, -1, 0] … [5, 1, 0.5])" in err


def test_a_goal_inside_a_part_and_a_start_already_at_the_goal_are_warned_of(tmp_path, capsys):
    path = card(tmp_path, "goal: {pose: [2.5, 0, 1.5,", "goal: {pose: [0, 0, -0.1,")
    assert plan_cli.main([str(path), "--validate"]) == 0
    assert "warning: goal.pose: the goal pose lies" in capsys.readouterr().err
    path = card(tmp_path, "goal: {pose: [2.5, 0, 1.5, 0, -0.7071, 0, 0.7071]", "goal: {pose: [0, 0, 0.3, 0, 0, 0, 1]")
    assert plan_cli.main([str(path), "--validate"]) == 0
    assert "warning: goal.pose: the start already lies within the goal tolerance 0.35" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["a" * 5000, "a" * 5000 + ".yaml", "a\x00b.yaml"])
def test_paths_the_system_cannot_look_up_are_named_not_raised(tmp_path, capsys, name):
    scenario = write(tmp_path, "s.yaml", f"extends: {json.dumps(name)}\n")
    assert "s.yaml: extends: " in bad_input(capsys, plan_cli.main, scenario, "--validate")
    mesh = write(tmp_path, "m.yaml", f"format: hidex/1\nobject:\n  shape: {{mesh: {{file: {json.dumps(name)}}}}}\n")
    assert "m.yaml: object.shape.mesh.file: " in bad_input(capsys, plan_cli.main, mesh, "--validate")
    assert "cannot read it" in bad_input(capsys, plan_cli.main, "--verify", tmp_path / name)
    assert "--out" in bad_input(capsys, plan_cli.main, "pick_card", "--out", tmp_path / (name + ".json"))


def test_per_joint_limits_that_do_not_fit_the_plans_robot_are_named_with_the_rig(tmp_path, capsys):
    from test_hw_support import delta_plan

    plan = tmp_path / "delta.json"
    delta_plan()[2].write(plan)
    rig = write(tmp_path, "rig.yaml", DELTA_RIG + "limits: {velocity: [0.01, 0.02, 0.03]}\n")
    err = bad_input(capsys, run_cli.main, "--robot", "delta_array", "--plan", plan, "--rig", rig, "--no-physics",
                    "--log", tmp_path / "run.mcap")
    assert f"{rig}: limits.velocity: 3 values for a robot of 18 joints" in err and not (tmp_path / "run.mcap").exists()
