"""hidex-bench: tables beside the paper's values, outputs, resume, bad input, the mechanics benchmark."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hidex.bench import mechanics
from hidex.bench.experiments import TABLE1, TABLE2
from hidex.bench.report import describe, fig5_summary, format_table, summarise
from hidex.cli.bench import main

FIG5_ARGS = ["fig5", "--runs", "2", "--steps", "2,3", "--points", "10", "--workers", "1", "--quiet"]


def test_fig5_writes_csv_json_and_a_plot(tmp_path, capsys):
    assert main([*FIG5_ARGS, "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "Fig. 5" in out and "relocation" in out and "per_timestep" in out
    summary = json.loads((tmp_path / "fig5.json").read_text())
    assert [(g["steps"], g["points"]) for g in summary["grid"]] == [(2, 10), (3, 10)]
    assert summary["grid"][0]["relocation"]["runs"] == 2 and summary["settings"]["spread"].startswith("IQR")
    png = (tmp_path / "fig5.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5000
    lines = (tmp_path / "fig5.csv").read_text().splitlines()
    assert len(lines) == 1 + 2 * 2 * 2
    # started again: every run is already in the CSV, nothing is added
    assert main([*FIG5_ARGS, "--out", str(tmp_path)]) == 0
    assert (tmp_path / "fig5.csv").read_text().splitlines() == lines


@pytest.mark.parametrize("argv, message", [
    (["table1", "--runs", "0"], "--runs: must be ≥ 1"),
    (["table1", "--time-limit", "-1"], "--time-limit: must be > 0"),
    (["table1", "--workers", "0"], "--workers: must be ≥ 1"),
    (["table2", "--objects", "inhand_9_anvil", "--assets", "."], "inhand_9_anvil not in Table II"),
    (["table3", "--assets", "/no/such/folder"], "no such folder"),
    (["fig5", "--baseline-time-limit", "0"], "--baseline-time-limit: must be > 0"),
])
def test_bad_input_is_one_line_and_exit_2(argv, message, capsys, tmp_path):
    assert main([*argv, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_table2_refuses_an_assets_folder_that_does_not_exist(monkeypatch, capsys, tmp_path):
    monkeypatch.delenv("HIDEX_ASSETS", raising=False)
    assert main(["table2", "--assets", str(tmp_path / "nowhere"), "--out", str(tmp_path)]) == 2
    assert "nowhere: no such folder" in capsys.readouterr().err


def test_bad_grid_is_an_argparse_error(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["fig5", "--steps", "3,x"])
    assert exc.value.code == 2 and "comma-separated integers" in capsys.readouterr().err


def test_describe_gives_median_and_iqr():
    d = describe([1, 2, 3, 4, 100])
    assert d["median"] == 3 and d["q25"] == 2 and d["q75"] == 4 and d["n"] == 5
    assert describe([]) is None


def _row(group, variant, solved, **metrics):
    row = {"group": group, "variant": variant, "solved": str(solved)}
    row.update({k: str(v) for k, v in metrics.items()})
    return row


def test_table_cells_show_ours_beside_the_papers():
    rows = [_row("pick_card", "hidex", True, solution_found_time_s=t, nodes_in_tree=n, grasp_centroid_distance=-1)
            for t, n in ((1.0, 10), (2.0, 20), (3.0, 30))]
    rows.append(_row("pick_card", "hidex", False, solution_found_time_s=""))
    summaries = summarise(TABLE1, rows)
    cell = summaries[0]
    assert cell["ours"]["success"] == 0.75 and cell["ours"]["solution_found_time_s"]["median"] == 2.0
    assert summaries[1]["ours"]["runs"] == 0  # CMGMP of pick_card: no runs given
    assert cell["ours"]["grasp_centroid_distance"] is None  # -1: the grasp measure is disabled
    text = format_table(TABLE1, summaries)
    assert "2 [1.5-2.5]" in text and "0.75 (3/4)" in text
    assert "5.1" in text and "11" in text  # the paper's pick_card HiDex / CMGMP found times
    assert "12.0±15.3" in format_table(TABLE2, summarise(TABLE2, []))


def test_fig5_summary_orders_by_search_space():
    rows = [{"steps": s, "points": n, "variant": v, "solved": "True", "planning_time_s": "0.1",
             "solution_found_time_s": "0.05", "finger_change": "1.0", "time_limit_hit": "False"}
            for s, n in ((3, 100), (2, 10)) for v in ("relocation", "per_timestep")]
    grid = fig5_summary(rows)
    assert [g["search_space_log10"] for g in grid] == [2.0, 6.0]
    assert grid[1]["per_timestep"]["success"] == 1.0


def test_mechanics_benchmark_times_meaningful_work(capsys):
    rng = np.random.default_rng(0)
    from hidex.contact.frames import normal_rows
    from hidex.contact.modes import cs_modes_of_rows
    from hidex.mechanics.forces import quasidynamic, quasistatic

    assert len(cs_modes_of_rows(normal_rows(*mechanics.box_on_table(rng)))) > 4  # a resting box has many modes
    assert len(mechanics.box_in_corner(rng)[0]) == 8
    static, sliding = mechanics._force_problems(10, rng)
    assert all(quasistatic(*x) for x in static)  # the two fingers and the table hold the box
    assert not any(quasidynamic(*x) for x in sliding)  # nothing pushes: the QP finds no matching motion
    assert main(["mechanics", "--samples", "20"]) == 0
    out = capsys.readouterr().out
    for name in ("4 contacts (fresh geometry)", "8 contacts (cached)", "quasistatic", "quasidynamic",
                 "forward-integration step", "target ≤ 0.3 ms"):
        assert name in out


@pytest.mark.slow
def test_a_terminated_batch_keeps_its_rows_and_resumes(tmp_path):
    import signal
    import subprocess
    import sys
    import time

    cmd = [sys.executable, "-m", "hidex.cli.bench", "fig5", "--runs", "40", "--steps", "2", "--points", "10",
           "--workers", "1", "--quiet", "--out", str(tmp_path)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    csv_path = tmp_path / "fig5.csv"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and (not csv_path.exists() or len(csv_path.read_text().splitlines()) < 4):
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) == 130
    kept = csv_path.read_text().splitlines()
    assert 4 <= len(kept) < 81
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0
    rows = csv_path.read_text().splitlines()
    assert len(rows) == 81 and rows[: len(kept)] == kept


def test_the_sigterm_handler_is_restored_after_a_command(capsys):
    import signal

    before = signal.getsignal(signal.SIGTERM)
    assert main(["mechanics", "--samples", "10"]) == 0
    assert signal.getsignal(signal.SIGTERM) is before
