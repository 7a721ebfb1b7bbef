"""Rehearsal: a plan is simulated before it runs, and replanned with derived seeds until one holds up."""

import json
from pathlib import Path

import pytest

from hidex.errors import HidexError
from hidex.sim.perturb import Perturbation, draws
from hidex.sim.rehearse import Rehearsal, attempt_seed, rehearsal_worlds, rehearse
from recorded_plans import unverified  # noqa: F401 (a fixture)
from test_sim_e2e import passage_push


def fake_run(reaches: dict[int, int], calls: list):
    """A runner whose plan (a seed) reaches the goal in its first ``reaches[seed]`` worlds."""
    def runner(plan):
        if plan == ("refused",):
            raise HidexError("pre-flight: waypoint 3 is out of reach")

        def trial(world):
            calls.append((plan, world.trial))
            ok = world.trial < reaches[plan]
            return {"reached_goal": ok, "cause": "reached" if ok else "slip"}
        return trial
    return runner


def test_attempt_seeds_start_with_the_users_and_are_distinct_and_repeatable():
    seeds = [attempt_seed(7, k) for k in range(6)]
    assert seeds[0] == 7 and len(set(seeds)) == 6
    assert seeds == [attempt_seed(7, k) for k in range(6)]
    assert attempt_seed(8, 1) not in seeds


def test_rehearsal_worlds_are_the_nominal_one_the_hard_corners_then_worlds_the_trials_never_draw():
    spread = Perturbation(0.2, 0.1)
    worlds = rehearsal_worlds(Rehearsal(4, spread=spread, seed=5))
    factors = [(w.environment_friction, w.robot_friction, w.mass) for w in worlds]
    assert [w.trial for w in worlds] == [0, 1, 2, 3, 4]
    assert factors[:3] == [(1.0, 1.0, 1.0), (0.8, 0.8, 1.1), (1.2, 0.8, 1.1)]
    trials = {(w.environment_friction, w.robot_friction, w.mass) for w in draws(spread, 4, seed=5)}
    assert not trials & set(factors[1:])
    assert worlds == rehearsal_worlds(Rehearsal(4, spread=spread, seed=5))
    assert rehearsal_worlds(Rehearsal(1, spread=spread)) == worlds[:2]
    assert rehearsal_worlds(Rehearsal(0)) == worlds[:1]


def test_the_first_plan_that_reaches_the_goal_everywhere_is_chosen_and_a_miss_ends_a_candidate():
    s1 = attempt_seed(0, 1)
    calls = []
    checked = rehearse(lambda seed: seed, fake_run({0: 1, s1: 3}, calls), 0, Rehearsal(2))
    assert checked.passed and checked.chosen == 1 and checked.plan == s1
    assert calls == [(0, 0), (0, 1), (s1, 0), (s1, 1), (s1, 2)]  # seed 0 stopped at its first miss
    assert checked.to_json()["attempts"] == [{"seed": 0, "reached": 1, "runs": 2, "causes": ["reached", "slip"]},
                                             {"seed": s1, "reached": 3, "runs": 3, "causes": ["reached"] * 3}]
    assert "seed %d (attempt 2)" % s1 in checked.describe()


def test_without_a_passing_plan_the_best_is_kept_and_every_attempt_is_named():
    seeds = [attempt_seed(4, k) for k in range(4)]
    plans = {seeds[0]: "none", seeds[1]: ("refused",)}

    def plan_for(seed):
        return "no solution within 1 s" if plans.get(seed) == "none" else plans.get(seed, seed)

    checked = rehearse(plan_for, fake_run({seeds[2]: 1, seeds[3]: 2}, []), 4, Rehearsal(2))
    assert not checked.passed and checked.chosen == 3 and checked.plan == seeds[3]
    text = checked.describe()
    assert "no plan reached the goal in all 3 simulated worlds in 4 attempts" in text
    assert "no plan: no solution within 1 s" in text and "not executable: pre-flight: waypoint 3" in text
    assert f"seed {seeds[3]}: 2/3 (slip)" in text
    assert rehearse(lambda seed: "none found", fake_run({}, []), 0, Rehearsal(1, attempts=2)).plan is None


@pytest.mark.parametrize("worlds, attempts, message", [(-1, 1, "rehearsal worlds"), (1, 0, "rehearsal attempts")])
def test_bad_rehearsal_counts_are_refused_by_name(worlds, attempts, message):
    with pytest.raises(HidexError, match=message):
        Rehearsal(worlds, attempts)


def test_hidex_run_refuses_a_plan_that_fails_in_simulation_before_anything_moves(tmp_path, capsys, unverified):
    """passage_2's 1 cm push stops 7 cm short of the goal: refused, no log written."""
    from hidex.cli.run import main

    passage_push(1.0).write(tmp_path / "short.json")
    code = main(["--robot", "delta_array", "--rehearse", "1", "--plan", str(tmp_path / "short.json"),
                 "--log", str(tmp_path / "short.mcap")])
    err = capsys.readouterr().err
    assert code == 2 and "rehearsal: no plan reached the goal in all 2 simulated worlds in 1 attempt " in err
    assert "(seed 0: 0/1 (drift)); nothing was executed" in err
    assert not (tmp_path / "short.mcap").exists()


def test_hidex_run_replans_until_a_plan_holds_up_and_runs_that_one(tmp_path, capsys):
    """passage_2 seed 0's plan slips in physics; the second attempt's reaches the goal."""
    from hidex.cli.run import main

    code = main(["--robot", "delta_array", "passage_2", "--seed", "0", "--rehearse", "1", "--time-limit", "30",
                 "--log", str(tmp_path / "run.mcap"), "--json"])
    assert code == 0
    report = json.loads(capsys.readouterr().out)
    check = report["rehearsal"]
    assert check["passed"] and check["chosen"] == 1 and check["worlds"] == 2
    assert [a["seed"] for a in check["attempts"]] == [0, attempt_seed(0, 1)]
    assert check["attempts"][0]["causes"] == ["slip"] and check["attempts"][1]["causes"] == ["reached", "reached"]
    assert report["physics"]["reached_goal"]


@pytest.mark.parametrize("extra, message", [(["--rehearse", "-1"], "--rehearse"),
                                            (["--attempts", "2"], "--attempts"),
                                            (["--rehearse", "1", "--attempts", "2"], "a given plan is not replanned")])
def test_hidex_run_refuses_bad_rehearsal_options(tmp_path, capsys, extra, message):
    from hidex.cli.run import main

    passage_push().write(tmp_path / "delta.json")
    code = main(["--robot", "delta_array", "--plan", str(tmp_path / "delta.json"), "--log", str(tmp_path / "r.mcap"),
                 *extra])
    assert code == 2 and message in capsys.readouterr().err
    assert not (tmp_path / "r.mcap").exists()


def test_the_sweep_chooses_by_rehearsal_and_counts_the_plans_it_made(tmp_path, capsys, unverified):
    """Only seed 0's plan is saved (the 1 cm push, short of the goal): the derived seed has none,
    so the saved plan is kept as the best and run; the row says it did not pass."""
    from hidex.sim.success import main

    passage_push(1.0).write(tmp_path / "passage_2-0.json")
    assert main(["--tasks", "passage_2", "--seeds", "1", "--plan-dir", str(tmp_path), "--saved-only",
                 "--rehearse", "0", "--attempts", "2", "--json", str(tmp_path / "rows.json")]) == 0
    [row] = json.loads((tmp_path / "rows.json").read_text())
    assert row["cause"] == "drift" and not row["rehearsal"]["passed"] and row["rehearsal"]["chosen"] == 0
    assert [a.get("failure") for a in row["rehearsal"]["attempts"]] == [None, "no plan: no saved plan"]
    assert capsys.readouterr().out.splitlines()[2].endswith("| 0/1 | 2 |")


def test_the_table_adds_the_rehearsals_passed_and_how_many_were_made():
    from hidex.sim.success import table

    rows = [{"task": "occluded_grasp", "reached_goal": True, "cause": "reached",
             "rehearsal": {"passed": k < 2, "attempts": [{}] * (k + 1)}} for k in range(3)]
    lines = table(rows).splitlines()
    assert lines[0].endswith("| rehearsals passed | plans made |")
    assert lines[2] == "| occluded_grasp | 3 | 3/3 (100%) | 44%–100% | — | 2/3 | 6 |"


def test_a_sweep_rehearsal_without_any_plan_counts_no_plan_and_names_the_attempts(tmp_path):
    from hidex.sim.success import main

    assert main(["--tasks", "passage_2", "--seeds", "1", "--plan-dir", str(tmp_path), "--saved-only",
                 "--rehearse", "1", "--attempts", "2", "--json", str(tmp_path / "rows.json")]) == 0
    [row] = json.loads((tmp_path / "rows.json").read_text())
    assert row["cause"] == "no plan" and row["rehearsal"]["chosen"] is None
    assert f"seed 0: no plan: no saved plan, seed {attempt_seed(0, 1)}: no plan: no saved plan" in row["detail"]


def test_on_hardware_a_failing_rehearsal_refuses_before_the_bus_is_opened(tmp_path, capsys):
    """The shipped rig on a virtual CAN bus (its socketcan can0 is absent here, and a missing link is
    refused before anything else): the rehearsal's refusal comes before the run, so no log is written."""
    from hidex.cli.run import main
    from test_hw_support import ddhand_plan

    _, _, plan = ddhand_plan()  # lifts the peg 1 cm and slides it: short of the goal
    plan.write(tmp_path / "ddhand.json")
    shipped = (Path(__file__).parents[1] / "calibration/rigs/ddhand.yaml").read_text()
    rig = tmp_path / "rig.yaml"
    rig.write_text(shipped.replace("interface: socketcan", "interface: virtual"))
    code = main(["--robot", "ddhand", "--plan", str(tmp_path / "ddhand.json"), "--hardware", "--rig", str(rig),
                 "--rehearse", "0", "--log", str(tmp_path / "r.mcap")])
    err = capsys.readouterr().err
    assert code == 2 and "rehearsal: no plan reached the goal in the nominal simulated world in 1 attempt" in err
    assert not (tmp_path / "r.mcap").exists()


def test_worlds_side_by_side_give_the_same_runs_and_choice_as_one_after_the_other():
    import os

    seeds = [attempt_seed(3, k) for k in range(3)]
    reaches = {seeds[0]: 0, seeds[1]: 2, seeds[2]: 3}

    def runner(plan):
        def trial(world):
            ok = world.trial < reaches[plan]
            return {"reached_goal": ok, "cause": "reached" if ok else "slip", "pid": os.getpid()}
        return trial

    one, two = (rehearse(lambda seed: seed, runner, 3, Rehearsal(2), workers=w) for w in (1, 2))
    assert one.to_json() == two.to_json() and two.chosen == 2 and two.passed
    assert [len(a.runs) for a in two.attempts] == [1, 3, 3]  # a miss ends a candidate, even mid-batch
    assert {r["pid"] for a in two.attempts for r in a.runs} - {os.getpid()}  # the worlds ran in children
    assert {r["pid"] for a in one.attempts for r in a.runs} == {os.getpid()}


def test_a_failing_world_raises_in_the_parent_by_name():
    from hidex.sim.forked import run_side_by_side

    def boom():
        raise HidexError("pre-flight: the rod hits the table")

    with pytest.raises(HidexError, match="rod hits the table"):
        run_side_by_side([lambda: 1, boom])
    assert run_side_by_side([lambda: 1, lambda: 2]) == [1, 2]
