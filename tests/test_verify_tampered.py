"""The verifier checks what is executed: real plans pass, tampered ones fail — in ``hidex-plan
--verify`` (exit 1, a line per problem) and in ``hidex-run``'s pre-flight (exit 2, nothing moved).

The plans are the planner's own (tests/data/plans/); each tamper is one a hostile user tried.
"""

from __future__ import annotations

import copy
import json
import re
import time

import numpy as np
import pytest

from hidex.cli.plan import main as plan_main
from hidex.cli.run import main as run_main
from hidex.geometry.rotation import axis_angle_to_quat, quat_mul, quat_to_rot
from hidex.plan import Plan, PlanFormatError
from hidex.scenario import load
from hidex.search.verify import verify_plan
from recorded_plans import PLANS, recorded_plan

ONE_CM = {"cm": 1.0, "m": 0.01, "mm": 10.0, "unitless": 1.0}


def _each_force(doc: dict, change, key: str = "forces") -> dict:
    for step in doc["steps"]:
        forces = step["controls"].get(key)
        if forces:
            step["controls"][key] = [None if f is None else change(np.array(f)).tolist() for f in forces]
    return doc


def _first_force(doc: dict) -> dict:
    step = next(s for s in doc["steps"] if any(f is not None for f in s["controls"]["forces"]))
    k = next(k for k, f in enumerate(step["controls"]["forces"]) if f is not None)
    step["controls"]["forces"][k][0] = -1e300
    return doc


def _lift_fingertips(doc: dict) -> dict:
    """Every commanded fingertip 1 cm off its contact, along the outward normal."""
    d = ONE_CM[doc["scenario"]["units"]]
    for step in doc["steps"]:
        R = quat_to_rot(np.array(step["pose"][3:]))
        for k, finger in enumerate(step["fingers"]):
            if finger is not None:
                outward = -(R @ np.array(finger["normal"]))
                step["controls"]["fingertips"][k] = (np.array(step["controls"]["fingertips"][k]) + d * outward).tolist()
    return doc


def _move_env_contacts(doc: dict) -> dict:
    for step in doc["steps"]:
        for c in step["env_contacts"]:
            c["point"] = (np.array(c["point"]) + 5 * np.array(c["normal"])).tolist()
            c["normal"] = (-np.array(c["normal"])).tolist()
    return doc


def separating_step(doc: dict) -> int:
    """The first step whose motion to the next lifts a contact its mode separates 0.1 cm off or more."""
    from hidex.geometry.pose import rotate_vectors, transform_points

    for t, (step, nxt) in enumerate(zip(doc["steps"], doc["steps"][1:])):
        if not step["env_mode"] or not step["env_contacts"]:
            continue
        pose = np.array(step["pose"])
        points = np.array([c["point"] for c in step["env_contacts"]])
        normals = rotate_vectors(pose, np.array([c["normal"] for c in step["env_contacts"]]))
        start = transform_points(pose, points)
        lift = np.max([np.einsum("ij,ij->i", transform_points(np.array(q), points) - start, normals)
                       for q in nxt["path"]], axis=0)
        if any(m == 1 and d > 0.1 * ONE_CM[doc["scenario"]["units"]] for m, d in zip(step["env_mode"], lift)):
            return t
    raise AssertionError("no step separates a contact")


def _invert_mode(doc: dict) -> dict:
    step = doc["steps"][separating_step(doc)]
    step["env_mode"] = [1 - m for m in step["env_mode"]]
    return doc


def _duplicate(doc: dict) -> dict:
    doc["steps"].insert(3, copy.deepcopy(doc["steps"][2]))
    return doc


def _turn(doc: dict) -> dict:
    """The middle step (its pose and its path) turned 90° about the vertical."""
    step = doc["steps"][len(doc["steps"]) // 2]
    q = axis_angle_to_quat(np.array([0.0, 0.0, 1.0]), np.pi / 2)
    step["pose"][3:] = quat_mul(q, np.array(step["pose"][3:])).tolist()
    step["path"] = [p[:3] + quat_mul(q, np.array(p[3:])).tolist() for p in step["path"]]
    return doc


def _move_last(doc: dict) -> dict:
    doc["steps"][-1]["pose"][0] += 3.0
    doc["steps"][-1]["path"][-1][0] += 3.0
    return doc


def _dense_pose(value):
    def change(doc: dict) -> dict:
        step = next(s for s in doc["steps"] if len(s["path"]) > 2)
        value(step["path"][1])
        return doc

    return change


def _huge(pose):
    pose[0] = 1e300


def _zero_quaternion(pose):
    pose[3:] = [0.0, 0.0, 0.0, 0.0]


# tamper → a pattern of the problem line it causes (in a DDHand plan of occluded_grasp, in cm;
# {t} is the step the tamper changed)
TAMPERS = {
    "forces x100": (lambda d: _each_force(d, lambda f: 100 * f), r"finger \d's force .* N presses with .* N, more "
                    r"than the robot's bound 1 N \(planner.max_finger_force\)"),
    "forces negated": (lambda d: _each_force(d, lambda f: -f), r"step 0: finger \d's force \(.*\) N is outside its "
                       r"friction cone \(μ 0.8\)"),
    "forces zeroed": (lambda d: _each_force(d, lambda f: 0 * f), r"step \d+: the finger forces do not balance the "
                      r"object with the environment forces its mode allows \(quasistatic\): \(.*\) N and "
                      r"\(.*\) N·cm are left over"),
    "force component -1e300": (_first_force, r"step \d+: finger \d's force \(-1e\+300, .*\) N is outside its "
                               r"friction cone"),
    "fingertips lifted 1 cm": (_lift_fingertips, r"step 0: finger \d's commanded fingertip \(.*\) cm is 1 cm from "
                               r"where the robot touches its contact \(\(.*\) cm\)"),
    "holding forces x100": (lambda d: _each_force(d, lambda f: 100 * f, "holding_forces"),
                            r"step \d+: finger \d's holding force \(.*\) N presses with .* N, more than the "
                            r"robot's bound 1 N"),
    "env contacts moved and flipped": (_move_env_contacts, r"step \d+: environment contact 1 at \(.*\) cm with "
                                       r"normal \(.*\) is not where the environment touches the object"),
    "env mode inverted": (_invert_mode, r"step {t}: (environment contact \d is kept in contact by its mode \[.*\], "
                                        r"but the motion to step {t1} lifts it .* cm off the environment "
                                        r"\(at most 0.02 cm\)|its environment mode \[.*\] is not a feasible mode)"),
    "steps reversed": (lambda d: {**d, "steps": d["steps"][::-1]},
                       r"step 0: the plan does not start at the scenario's start pose"),
    "step duplicated": (_duplicate, r"step 3: it repeats step 2 \(the object does not move and no finger changes\)"),
    "step turned 90°": (_turn, r"step {m}: its path does not start where step {m0} ended"),
    "last pose 3 from the goal": (_move_last, r"the last pose is [23](\.\d+)? from the goal \(tolerance"),
    "path coordinate 1e300": (_dense_pose(_huge), r"step \d+: the object jumps inf between dense poses 0 and 1"),
    "zero quaternion in a path": (_dense_pose(_zero_quaternion), r"step \d+: path pose 1 has a quaternion of length 0"),
}


# tampers the plan reader refuses already, with its own message (exit 2 from --verify too)
READER_REFUSES = {"zero quaternion in a path": "quaternion", "force component -1e300": "numbers must lie within",
                  "path coordinate 1e300": "numbers must lie within"}


@pytest.fixture(scope="module")
def ddhand_doc() -> dict:
    return json.loads(recorded_plan("occluded_grasp").read_text())


def _tampered(doc: dict, kind: str, tmp_path) -> tuple:
    change, pattern = TAMPERS[kind]
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(change(copy.deepcopy(doc))))
    middle = len(doc["steps"]) // 2
    t = separating_step(doc) if kind == "env mode inverted" else 0
    return path, re.compile(pattern.format(t=t, t1=t + 1, m=middle, m0=middle - 1))


@pytest.mark.parametrize("name", sorted(PLANS))
def test_real_plans_pass_every_check_fast(name):
    path = recorded_plan(name)
    plan, scenario = Plan.read(path), load(name)
    start = time.perf_counter()
    assert verify_plan(plan, scenario) == []
    assert time.perf_counter() - start < 3.0  # ~0.2 s a plan on one core


@pytest.mark.parametrize("kind", sorted(TAMPERS))
def test_hidex_plan_verify_names_the_tampering(ddhand_doc, tmp_path, capsys, kind):
    path, expected = _tampered(ddhand_doc, kind, tmp_path)
    code = plan_main(["--verify", str(path)])
    out = capsys.readouterr()
    if kind in READER_REFUSES and code == 2:  # refused already by the plan reader
        assert READER_REFUSES[kind] in out.err
        return
    assert code == 1, out.err
    lines = out.out.splitlines()
    assert lines and all(line.startswith("invalid: ") for line in lines)
    assert any(expected.search(line) for line in lines), lines[:5]
    assert out.err.startswith(f"{path}: not a valid plan for occluded_grasp (")


@pytest.mark.parametrize("kind", sorted(TAMPERS))
def test_hidex_run_refuses_the_tampering_before_anything_moves(ddhand_doc, tmp_path, capsys, kind):
    path, expected = _tampered(ddhand_doc, kind, tmp_path)
    log = tmp_path / "run.mcap"
    code = run_main(["--robot", "ddhand", "--plan", str(path), "--sim", "--no-physics", "--log", str(log)])
    out = capsys.readouterr()
    assert code == 2 and out.out == "" and not log.exists()
    lines = out.err.splitlines()
    if kind in READER_REFUSES and not lines[0].startswith("error: preflight:"):  # the plan reader's
        assert len(lines) == 1 and READER_REFUSES[kind] in lines[0]
        return
    assert all(line.startswith(f"error: preflight: {path}: ") for line in lines)
    assert any(expected.search(line) for line in lines), lines[:5]
    assert lines[-1].endswith("; nothing moved")


@pytest.mark.parametrize("name", ["peg_in_hole_side", "passage_6", "pick_card", "block_flip"])
def test_the_force_tampering_is_caught_on_other_robots_and_mechanics(name):
    """A delta-array plan, a unitless free-sphere one and a quasidynamic one."""
    doc = json.loads(recorded_plan(name).read_text())
    scenario = load(name)
    for kind in ("forces x100", "forces negated", "forces zeroed", "force component -1e300", "fingertips lifted 1 cm",
                 "env contacts moved and flipped", "steps reversed", "step duplicated", "path coordinate 1e300"):
        change, _ = TAMPERS[kind]
        try:
            tampered = Plan.from_json(change(copy.deepcopy(doc)))
        except PlanFormatError as refused:  # the reader's own refusal
            assert READER_REFUSES[kind] in str(refused), (name, kind)
            continue
        assert verify_plan(tampered, scenario), (name, kind)


def test_a_finger_with_no_force_is_refused_where_the_mechanics_need_one(ddhand_doc):
    doc = copy.deepcopy(ddhand_doc)
    doc["steps"][0]["controls"]["forces"][0] = None
    problems = verify_plan(Plan.from_json(doc), load("occluded_grasp"))
    assert problems == ["step 0: finger 1 holds the object but the plan gives it no force"]


def test_a_free_finger_with_a_force_or_a_fingertip_is_refused():
    doc = json.loads(recorded_plan("pick_card").read_text())
    t, k = next((t, k) for t, s in enumerate(doc["steps"]) for k, f in enumerate(s["fingers"]) if f is None)
    doc["steps"][t]["controls"]["forces"][k] = [0.0, 0.0, 0.1]
    doc["steps"][t]["controls"]["fingertips"][k] = [0.0, 0.0, 2.0]
    problems = verify_plan(Plan.from_json(doc), load("pick_card"))
    assert f"step {t}: finger {k + 1} is free but the plan gives it a force (0, 0, 0.1)" in problems
    assert f"step {t}: finger {k + 1} is free but the plan commands its fingertip to (0, 0, 2)" in problems


def test_a_force_just_inside_the_cone_passes_and_just_outside_fails(ddhand_doc):
    """Any valid forces pass, not only the planner's: a finger's force turned to the cone's edge."""
    scenario = load("occluded_grasp")
    plan = Plan.from_json(ddhand_doc)
    step = plan.steps[0]
    R = quat_to_rot(step.pose[3:])
    k = 0
    n = R @ step.fingers[k].normal
    f = step.forces[k]
    tangent = f - (f @ n) * n
    tangent /= np.linalg.norm(tangent)
    for ratio, valid in ((0.999, True), (1.01, False)):
        edge = (f @ n) * (n + ratio * 0.8 * tangent)
        tampered = Plan.from_json(ddhand_doc)
        tampered.steps[0].forces[k] = edge
        problems = [p for p in verify_plan(tampered, scenario) if "friction cone" in p]
        assert (problems == []) == valid, problems


@pytest.mark.slow
@pytest.mark.parametrize("name", ["occluded_grasp", "cube_reorient", "flip_pinch", "peg_in_hole_side",
                                  "peg_in_hole_upward", "passage_2", "passage_6", "planar_reorient_5",
                                  "planar_reorient_6", "pick_card", "bookshelf", "block_flip", "peg_out_hole",
                                  "inhand_4_mug"])
def test_every_plan_the_planner_makes_passes(name):
    from hidex.search import plan_scenario

    scenario = load(name)
    for seed in (0, 1, 2):
        result = plan_scenario(scenario, seed=seed)
        if result.plan is not None:
            assert verify_plan(result.plan, scenario) == [], (name, seed)
