"""Perturbed worlds: the same plan in physics with friction and mass drawn around the scenario's."""

import json

import numpy as np
import pytest

from hidex.errors import HidexError
from hidex.scenario import load
from hidex.sim.perturb import Draw, Perturbation, draws, perturbed, summary
from recorded_plans import unverified  # noqa: F401 (a fixture)
from test_sim_e2e import passage_push


@pytest.mark.parametrize("field, value", [("friction", 1.0), ("friction", -0.1), ("mass", float("nan")),
                                          ("mass", "0.1")])
def test_a_spread_outside_zero_to_one_is_refused_by_name(field, value):
    with pytest.raises(HidexError, match=f"perturbation {field}"):
        Perturbation(**{field: value})


def test_draws_repeat_with_their_seed_and_stay_inside_the_spread():
    spread = Perturbation(friction=0.2, mass=0.1)
    worlds = draws(spread, 50, seed=3)
    assert worlds == draws(spread, 50, seed=3) and worlds != draws(spread, 50, seed=4)
    factors = np.array([[w.environment_friction, w.robot_friction, w.mass] for w in worlds])
    assert (np.abs(factors[:, :2] - 1) <= 0.2).all() and (np.abs(factors[:, 2] - 1) <= 0.1).all()
    assert factors.std(axis=0).min() > 0.02  # each factor is drawn, not fixed
    assert all(w == Draw(k, 1.0, 1.0, 1.0) for k, w in enumerate(draws(Perturbation(), 3, seed=3)))
    with pytest.raises(HidexError, match="trials"):
        draws(spread, 0, seed=0)


def test_a_perturbed_world_changes_friction_and_mass_only():
    s = load("occluded_grasp")
    world = perturbed(s, Draw(0, 0.5, 1.25, 2.0))
    assert world.friction.environment == pytest.approx(0.5 * s.friction.environment)
    assert world.friction.robot == pytest.approx(1.25 * s.friction.robot)
    assert np.allclose(world.object.weight, 2.0 * s.object.weight)
    assert s.friction.environment == 0.4 and s.object.weight[2] == -0.1  # the scenario itself is untouched
    assert np.array_equal(world.start, s.start) and world.goal == s.goal and world.environment == s.environment


def test_the_summary_counts_trials_with_their_interval():
    rows = [{"reached_goal": k < 3} for k in range(4)]
    out = summary(rows, Perturbation(0.2, 0.1), seed=7)
    assert (out["runs"], out["reached"], out["seed"]) == (4, 3, 7)
    assert out["interval"] == pytest.approx([0.30, 0.95], abs=0.01)
    assert out["spread"] == {"friction": 0.2, "mass": 0.1}


def test_the_table_adds_the_perturbed_counts():
    from hidex.sim.success import table

    rows = [{"task": "passage_2", "reached_goal": True, "cause": "reached",
             "robustness": {"runs": 4, "reached": k}} for k in (4, 2)]
    lines = table(rows).splitlines()
    assert lines[0].endswith("| perturbed worlds: reached | plans reaching in all |")
    assert lines[2] == "| passage_2 | 2 | 2/2 (100%) | 34%–100% | — | 6/8 (75%), 41%–93% | 1/2 |"


def test_with_little_fingertip_friction_the_pinched_block_stays_behind(tmp_path):
    """The same 1 cm pinch-and-push in the nominal world and with a tenth of the fingertips'
    friction: there the fingers slide along the block's faces and leave it where it was."""
    from hidex.hardware.config import default_config
    from hidex.hardware.prepare import prepare_plan
    from hidex.robots import make_robot
    from hidex.scene.scene import Scene
    from hidex.sim.perturb import run_trials

    s = load("passage_2")
    plan = passage_push()
    robot, config = make_robot(s), default_config("delta_array")
    prepared = prepare_plan(plan, s, robot, config, Scene.from_scenario(s), config.grip, verify=False)
    nominal, slippery = run_trials(prepared, plan, s, config, robot, [Draw(0, 1.0, 1.0, 1.0), Draw(1, 1.0, 0.1, 1.0)])
    assert nominal["cause"] == "drift"  # it followed the push; the goal is 8 cm on
    assert slippery["goal_metric"] > nominal["goal_metric"] + 0.5
    assert (slippery["trial"], slippery["robot_friction"]) == (1, 0.1)


def test_hidex_run_reports_the_perturbed_trials(tmp_path, capsys, unverified):
    from hidex.cli.run import main

    passage_push().write(tmp_path / "delta.json")
    args = ["--robot", "delta_array", "--plan", str(tmp_path / "delta.json"), "--log", str(tmp_path / "run.mcap")]
    assert main(args + ["--trials", "2", "--trial-seed", "5", "--json"]) == 1  # the nominal run's: 7 cm short
    report = json.loads(capsys.readouterr().out)
    trials = report["robustness"]
    assert trials["runs"] == 2 and len(trials["trials"]) == 2 and trials["seed"] == 5
    expected = draws(Perturbation(0.2, 0.1), 2, seed=5)
    assert [t["robot_friction"] for t in trials["trials"]] == [w.robot_friction for w in expected]
    assert trials["reached"] == sum(t["reached_goal"] for t in trials["trials"])


@pytest.mark.parametrize("extra, message", [(["--trials", "-1"], "--trials"),
                                            (["--trials", "2", "--no-physics"], "--trials needs the physics"),
                                            (["--trials", "2", "--perturb-mass", "1.5"], "perturbation mass")])
def test_hidex_run_refuses_bad_trial_options(tmp_path, capsys, extra, message):
    from hidex.cli.run import main

    passage_push().write(tmp_path / "delta.json")
    code = main(["--robot", "delta_array", "--plan", str(tmp_path / "delta.json"), "--log", str(tmp_path / "r.mcap"),
                 *extra])
    assert code != 0 and message in capsys.readouterr().err
    assert not (tmp_path / "r.mcap").exists()
