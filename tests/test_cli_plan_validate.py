"""``hidex-plan --list``, ``--validate`` and ``--verify`` as a user runs them (a real subprocess)."""

from __future__ import annotations

import os
import subprocess
import sys

from hidex.scenario.shipped import shipped_names, shipped_path
from tests.conftest import FOLDERS, YCB_ASSETS


def hidex_plan(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    environment = {k: v for k, v in os.environ.items() if k != "HIDEX_ASSETS"} | (env or {})
    return subprocess.run(
        [sys.executable, "-m", "hidex.cli.plan", *args], capture_output=True, text=True, env=environment, timeout=60
    )


def test_list_prints_every_shipped_scenario_with_robot_and_description():
    run = hidex_plan("--list")
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert [line.split()[0] for line in lines] == shipped_names()
    card = next(line for line in lines if line.startswith("pick_card "))
    assert card.split()[1] == "free_spheres" and "card" in card.split(maxsplit=2)[2]


def test_validate_prints_a_one_line_summary():
    run = hidex_plan("occluded_grasp", "--validate")
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == (
        "ok: occluded_grasp: robot ddhand (2 fingers), units cm, object box 3.4x3.4x1, "
        "30 surface points, 2 environment parts, quasistatic"
    )


def test_validate_a_reference_format_folder_and_a_ycb_variant_with_assets():
    run = hidex_plan(str(FOLDERS / "delta_push"), "--validate")
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == (
        "ok: delta_push: robot delta_array (6 fingers), units cm, object box 6x2x2, "
        "22 surface points, 1 environment part, quasistatic"
    )
    run = hidex_plan("inhand_5_hammer", "--validate", "--assets", str(YCB_ASSETS))
    assert run.returncode == 0, run.stderr
    assert "object mesh hammer.stl x0.6, 100 surface points" in run.stdout


def test_validate_a_reference_folder(reference_data):
    assert hidex_plan(str(reference_data / "delta_array_tasks" / "passage"), "--validate").returncode == 0


def test_bad_input_exits_2_with_one_line_and_no_traceback(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("format: hidex/1\nobject:\n  shape: {box: {size: [2, 2, -1]}}\n")
    run = hidex_plan(str(bad), "--validate")
    assert run.returncode == 2
    assert run.stderr == f"error: {bad}: object.shape.box.size[2]: must be > 0, got -1\n"
    assert run.stdout == ""


def test_the_ycb_variants_validate_with_the_shipped_assets():
    run = hidex_plan("inhand_4_mug", "--validate")  # no --assets, no HIDEX_ASSETS: ${assets} is the shipped folder
    assert run.returncode == 0, run.stderr
    assert "object mesh mug.stl" in run.stdout


def test_missing_assets_folder_is_explained(tmp_path):
    run = hidex_plan("inhand_4_mug", "--validate", env={"HIDEX_ASSETS": str(tmp_path / "nowhere")})
    assert run.returncode == 2
    assert run.stderr.startswith("error: inhand_4_mug.yaml: object.shape.mesh.file: the assets folder ")
    assert run.stderr.endswith(f"{tmp_path / 'nowhere'} does not exist\n")



def test_a_plan_of_ones_own_scenario_file_is_verified_against_that_file(tmp_path):
    """Without SCENARIO, --verify looks up the plan's scenario among the shipped ones; a plan of a
    user's own file says so instead of 'no such scenario'."""
    own = tmp_path / "my_card.yaml"
    own.write_text(shipped_path("pick_card").read_text().replace("name: pick_card", "name: my_card"))
    plan = tmp_path / "plan.json"
    assert hidex_plan(str(own), "--seed", "1", "--out", str(plan)).returncode == 0
    run = hidex_plan("--verify", str(plan))
    assert run.returncode == 2
    assert run.stderr == (f"error: {plan} was made for scenario 'my_card', which is not a shipped one: "
                          "give its YAML file or task folder as SCENARIO\n")
    run = hidex_plan(str(own), "--verify", str(plan))
    assert run.returncode == 0, run.stderr
    assert run.stdout.startswith(f"valid: {plan} (")


def test_a_negative_seed_is_bad_input_not_a_traceback():
    run = hidex_plan("pick_card", "--seed", "-1")
    assert run.returncode == 2
    assert run.stderr == "error: --seed: must be ≥ 0, got -1\n"


def test_a_keyframe_file_pillow_cannot_write_is_refused_before_planning():
    run = hidex_plan("pick_card", "--render", "keyframes.txt")
    assert run.returncode == 2
    assert run.stderr == "error: --render keyframes.txt: the file must end in .png, .jpg, .jpeg\n"


def test_the_plan_file_goes_into_a_folder_that_does_not_exist_yet(tmp_path):
    out = tmp_path / "new" / "deeper" / "plan.json"
    run = hidex_plan("pick_card", "--seed", "1", "--out", str(out))
    assert run.returncode == 0, run.stderr
    assert out.is_file() and out.read_text().startswith("{")


def test_the_cmgmp_baseline_plans_through_the_same_command(tmp_path):
    out = tmp_path / "cmgmp.json"
    run = hidex_plan("bookshelf", "--seed", "0", "--planner", "cmgmp", "--out", str(out))
    assert run.returncode == 0, run.stderr
    assert out.is_file()
    bad = hidex_plan("bookshelf", "--planner", "rrt")
    assert bad.returncode == 2 and "rrt" in bad.stderr and "Traceback" not in bad.stderr
