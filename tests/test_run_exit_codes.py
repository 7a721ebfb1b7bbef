"""Honest exit codes: ``hidex-run`` exits 0 only when the task was done, and both commands say so in --help."""

import pytest

from hidex.cli.plan import main as plan_main
from hidex.cli.run import main as run_main
from recorded_plans import unverified  # noqa: F401 (a fixture)
from test_sim_e2e import passage_push


@pytest.mark.parametrize("main", [run_main, plan_main])
def test_help_lists_every_exit_code(main, capsys):
    with pytest.raises(SystemExit) as done:
        main(["--help"])
    assert done.value.code == 0
    help_text = capsys.readouterr().out
    codes = help_text.split("exit codes:\n", 1)[1]
    assert [line.split()[0] for line in codes.splitlines() if line[:3].strip().isdigit()] == ["0", "1", "2", "130"]


def test_a_simulated_run_that_misses_the_goal_exits_1_and_says_why(tmp_path, capsys, unverified):
    """passage_2's hand-made 1 cm push streams to the end and the block follows it, 7 cm short of the goal."""
    passage_push().write(tmp_path / "push.json")
    code = run_main(["--robot", "delta_array", "--plan", str(tmp_path / "push.json"), "--log", str(tmp_path / "r.mcap")])
    out = capsys.readouterr()
    assert code == 1
    assert "delta_array: completed" in out.out and "object missed the goal (drift)" in out.out
    assert out.err.startswith("error: object missed the goal (drift): ") and out.err.count("\n") == 1
    assert "mm" in out.err and "tolerance" in out.err


def test_without_physics_a_completed_stream_exits_0(tmp_path, capsys, unverified):
    """--no-physics judges no outcome: the same short push is a completed drill."""
    passage_push().write(tmp_path / "push.json")
    code = run_main(["--robot", "delta_array", "--plan", str(tmp_path / "push.json"), "--no-physics",
                     "--log", str(tmp_path / "r.mcap")])
    assert code == 0 and capsys.readouterr().err == ""
