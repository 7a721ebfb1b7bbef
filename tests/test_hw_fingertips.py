"""Fingertip trajectories from plans: contacts ride the dense object path, relocations in between."""

import dataclasses

import numpy as np
import pytest

from hidex.geometry.pose import transform_points
from hidex.hardware.config import Grip
from hidex.hardware.fingertips import (OBJECT_MOTION, RELOCATION, PlanExecutionError, fingertip_path, grip_depths,
                                      squeezing)
from hidex.plan import FingerContact, Plan, PlanStep

PARK = np.array([0.0, 0.0, 10.0])


class PointFingers:
    """A stand-in robot: the reference point is the contact point; relocations lift 1 unit and go straight."""

    kind, finger_count = "free_spheres", 2

    def fingertip_positions(self, pose, points, normals):
        return transform_points(pose, points)

    def relocation_path(self, pose, finger, start, end, scene, free_position=None):
        self.calls.append((finger, start is None, end is None, free_position))
        a = PARK if start is None and free_position is None else (
            free_position if start is None else transform_points(pose, start[0][None])[0])
        if end is None:
            return np.stack((a, a + [0, 0, 1.0]))
        b = transform_points(pose, end[0][None])[0]
        return np.stack((a, a + [0, 0, 1.0], b + [0, 0, 1.0], b))

    calls: list


def step(pose, fingers, path):
    return PlanStep(np.asarray(pose, float), [], None, fingers, [None, None], [None, None], np.asarray(path, float))


def pose(x):
    return np.array([x, 0, 0, 0, 0, 0, 1.0])


def contact(x):
    return FingerContact(np.array([x, 0.0, 0.0]), np.array([1.0, 0, 0]))


def make_plan(units="cm"):
    a, b, c = contact(-1.0), contact(1.0), contact(0.5)
    steps = [
        step(pose(0), [a, None], [pose(0)]),
        step(pose(2), [a, None], [pose(0), pose(1), pose(2)]),  # finger 1 rides along, finger 2 parked
        step(pose(2), [a, b], [pose(2)]),  # finger 2 arrives from its park point
        step(pose(4), [None, b], [pose(2), pose(3), pose(4)]),  # both carry it to x=4, then finger 1 lets go
        step(pose(5), [None, b], [pose(4), pose(5)]),  # finger 2 alone pushes on; finger 1 holds
        step(pose(5), [c, b], [pose(5)]),  # finger 1 arrives from where it was released
    ]
    return Plan("s", "h", "free_spheres", units, 2, 0, steps)


def test_contacts_follow_the_dense_path_free_fingers_hold_and_relocations_are_inserted():
    robot = PointFingers()
    robot.calls = []
    path = fingertip_path(make_plan(), robot, scene=None)
    cm = 0.01
    assert path.points.shape[1:] == (2, 3)
    motion = path.kind == OBJECT_MOTION
    # finger 1 rides the object during step 1: x = pose x - 1
    step1 = motion & (path.step == 1)
    assert np.allclose(path.points[step1, 0, 0], (np.array([1.0, 2.0]) - 1.0) * cm)
    # finger 2 had no contact yet: parked (NaN) until it arrives
    assert np.isnan(path.points[path.step <= 1, 1]).all()
    arrival = (path.kind == RELOCATION) & (path.step == 2)
    assert np.allclose(path.points[arrival][-1, 1], [3.0 * cm, 0, 0])
    # released at x=4, finger 1 holds its lifted point while finger 2 carries the object on
    step4 = motion & (path.step == 4)
    assert np.allclose(path.points[step4, 0], [3.0 * cm, 0, 1.0 * cm])
    assert np.allclose(path.points[step4, 1, 0], 6.0 * cm)
    # and arrives at its new contact from there
    assert robot.calls[-1][0] == 0 and np.allclose(robot.calls[-1][3], [3.0 * cm / cm, 0, 1.0])
    assert np.allclose(path.points[-1], [[5.5 * cm, 0, 0], [6.0 * cm, 0, 0]])
    assert np.allclose(path.object_poses[-1], pose(5))  # plan units, for the log's timeline


def test_units_are_converted_once():
    robot = PointFingers()
    robot.calls = []
    in_m = fingertip_path(make_plan("m"), robot, None).points
    robot.calls = []
    in_mm = fingertip_path(make_plan("mm"), robot, None).points
    assert np.allclose(np.nan_to_num(in_m) * 1e-3, np.nan_to_num(in_mm))


def test_bad_units_finger_count_and_missing_relocation_are_refused():
    robot = PointFingers()
    robot.calls = []
    with pytest.raises(PlanExecutionError, match="unknown length unit 'inch'"):
        fingertip_path(make_plan("inch"), robot, None)
    robot.finger_count = 3
    with pytest.raises(PlanExecutionError, match="plan has 2 fingers, the free_spheres has 3"):
        fingertip_path(make_plan(), robot, None)
    robot.finger_count = 2
    robot.relocation_path = lambda *a, **k: None
    with pytest.raises(PlanExecutionError, match="plan step 2: no feasible relocation path for finger 2"):
        fingertip_path(make_plan(), robot, None)


class ReachingFingers(PointFingers):
    """PointFingers with an IK that reaches x ≤ 4.02 cm only, and a rod-like overlap of 0.1 unit."""

    contact_overlap = 0.1

    def inverse_kinematics(self, tips):
        from hidex.robots.base import IKResult

        tips = np.asarray(tips, dtype=float)
        ok = ~(np.nan_to_num(tips[..., 0], nan=-1.0) > 0.0402).any(axis=1)
        return IKResult(np.zeros((len(tips), 6)), ok, ("",) * len(tips))


def reaching_everywhere() -> ReachingFingers:
    """ReachingFingers whose IK reaches every point (grips are never taken back)."""
    from hidex.robots.base import IKResult

    robot = ReachingFingers()
    robot.calls = []
    robot.inverse_kinematics = lambda tips: IKResult(np.zeros((len(tips), 6)), np.ones(len(tips), bool), ("",) * len(tips))
    return robot


def forced_plan(forces_1, forces_2):
    """make_plan() with the given per-step finger forces (world, N)."""
    plan = make_plan()
    for st, f1, f2 in zip(plan.steps, forces_1, forces_2):
        st.forces = [None if f1 is None else np.asarray(f1, float), None if f2 is None else np.asarray(f2, float)]
    return plan


GRIP = Grip(stiffness=100.0, min_force=0.3, max_force=1.0)  # 0.01 m per N: 1 unit (cm) per N


def test_grip_depths_press_with_the_planned_force_and_a_floor_only_in_a_grasp():
    robot = ReachingFingers()
    # make_plan: finger 1 held at steps 0-2 and 5, finger 2 at steps 2-5; inward normals +x
    plan = forced_plan([[0.2, 0, 0], [0.2, 0, 0], [2.0, 0.5, 0], None, None, [0.1, 0, 0]],
                       [None, None, [0.0, 0, 0], [-0.1, 0, 0], [0.05, 0, 0], [0.0, 0, 0]])
    depths = grip_depths(plan, robot, GRIP)
    # alone: the planned normal force only (none when it pulls); in a grasp (steps 2, 5) at least
    # min_force; never more than max_force; always less the robot's overlap
    assert np.allclose(depths[:, 0], [0.2 - 0.1, 0.2 - 0.1, 1.0 - 0.1, 0.0, 0.0, 0.3 - 0.1])
    assert np.allclose(depths[:, 1], [0.0, 0.0, 0.3 - 0.1, 0.0 - 0.1, 0.05 - 0.1, 0.3 - 0.1])
    assert not grip_depths(plan, robot, None).any()


def opposed(plan):
    """``plan`` with finger 2's contacts turned to face finger 1 (inward normal −x): a pinch."""
    for st in plan.steps:
        if st.fingers[1] is not None:
            st.fingers[1] = FingerContact(st.fingers[1].point, np.array([-1.0, 0, 0]))
    return plan


PINCH_FORCES = ([[0.2, 0, 0], [0.2, 0, 0], [2.0, 0.5, 0], None, None, [0.1, 0, 0]],
                [None, None, [0.0, 0, 0], [0.1, 0, 0], [-0.05, 0, 0], [0.0, 0, 0]])


def test_with_friction_the_floor_is_only_for_fingers_that_squeeze():
    robot = ReachingFingers()
    # make_plan's normals are all +x: two fingers pushing the same way get their planned force only
    pushing = grip_depths(forced_plan(*PINCH_FORCES), robot, GRIP, friction=0.8)
    assert np.allclose(pushing[2], [1.0 - 0.1, 0.0 - 0.1]) and np.allclose(pushing[5], [0.1 - 0.1, 0.0 - 0.1])
    # finger 2 turned to face finger 1: a pinch, both at least min_force (steps 2 and 5)
    pinch = grip_depths(opposed(forced_plan(*PINCH_FORCES)), robot, GRIP, friction=0.8)
    assert np.allclose(pinch[2], [1.0 - 0.1, 0.3 - 0.1]) and np.allclose(pinch[5], [0.3 - 0.1, 0.3 - 0.1])
    # an environment contact facing the pushers (inward −x, a wall) pins the object between them
    plan = forced_plan(*PINCH_FORCES)
    plan.steps[5].env_contacts = [{"point": [2.0, 0.0, 0.0], "normal": [-1.0, 0.0, 0.0], "distance": 0.0}]
    assert np.allclose(grip_depths(plan, robot, GRIP, friction=0.8)[5], [0.3 - 0.1, 0.3 - 0.1])


def test_a_lone_finger_pinning_the_object_on_an_environment_contact_that_stays_gets_the_floor():
    robot = ReachingFingers()
    wall = {"point": [2.0, 0.0, 0.0], "normal": [-1.0, 0.0, 0.0], "distance": 0.0}  # faces finger 1 (+x)
    plan = forced_plan(*PINCH_FORCES)
    plan.steps[0].env_contacts, plan.steps[0].env_mode = [wall], [0]
    plan.steps[1].env_contacts, plan.steps[1].env_mode = [wall], [1]  # the object leaves the wall
    depths = grip_depths(plan, robot, GRIP, friction=0.8)
    # step 0: pinned between finger 1 and the wall (occluded_grasp's plate lifted against the block)
    assert np.isclose(depths[0, 0], 0.3 - 0.1)
    # step 1: the wall separates, so pressing harder would push the object off: the planned force
    assert np.isclose(depths[1, 0], 0.2 - 0.1)
    # without friction (every finger of a grasp gets the floor) a lone finger never does
    assert np.isclose(grip_depths(plan, robot, GRIP)[0, 0], 0.2 - 0.1)


def test_squeezing_needs_the_line_between_two_fingers_inside_both_friction_cones():
    points = np.array([[-1.0, 0, 0], [1.0, 0, 2.0], [np.nan] * 3])
    normals = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0.0, 0, 0]])
    # the line is 45° off both normals: inside cones of μ = 1.1, outside μ = 0.9; free fingers never squeeze
    assert squeezing(points, normals, 1.1).tolist() == [True, True, False]
    assert squeezing(points, normals, 0.9).tolist() == [False, False, False]
    top = np.array([[0.0, 0, -1.0]] * 2)  # two fingers pressing down on one face ...
    assert not squeezing(points[:2], top, 5.0).any()
    # ... pin the object on a table under it (inward normal +z), not on a wall beside it
    assert squeezing(points[:2], top, 0.5, np.array([[0.0, 0, 1.0]])).all()
    assert not squeezing(points[:2], top, 0.5, np.array([[1.0, 0, 0.0]])).any()


def test_gripped_fingers_are_commanded_into_the_object_unless_that_leaves_the_reach():
    robot = ReachingFingers()
    robot.calls = []
    plan = forced_plan([[0.2, 0, 0]] * 6, [None, None] + [[0.5, 0, 0]] * 4)
    plain = fingertip_path(plan, robot, None)
    robot.calls = []
    gripped = fingertip_path(plan, robot, None, GRIP)
    motion = lambda path: path.points[(path.kind == OBJECT_MOTION) & np.isfinite(path.points[:, 0, 0])]  # noqa: E731
    shift = (motion(gripped) - motion(plain)) / 0.01
    assert np.allclose(shift[:2, 0], [0.1, 0, 0])  # finger 1 alone: 0.2 N − 0.1 overlap, along +x
    arrived = fingertip_path(plan, robot, None, GRIP)
    last_arrival = np.flatnonzero((arrived.kind == RELOCATION) & (arrived.step == 2))[-1]
    assert np.allclose(arrived.points[last_arrival, 1], [(3.0 + 0.4) * 0.01, 0, 0])  # the approach ends pressing
    # at x = 4 (step 3) finger 2's gripped target (4 + 1 + 0.4 cm) is out of reach: it stays on the contact
    step3 = (arrived.kind == OBJECT_MOTION) & (arrived.step == 3)
    assert np.allclose(arrived.points[step3][-1, 1], [5.0 * 0.01, 0, 0])


def test_fingers_that_stay_press_with_the_next_grip_before_another_finger_relocates():
    # finger 2 (inward normal −x) carries the object alone with 0.05 N (steps 3-4) and gets 0.3 N
    # (the floor of a pinch) at step 5, when finger 1 arrives: it must press before finger 1 moves
    robot = reaching_everywhere()
    plan = opposed(forced_plan([[0.05, 0, 0]] * 6, [None, None] + [[-0.05, 0, 0]] * 4))
    path = fingertip_path(plan, robot, None, GRIP, friction=0.8)
    at5 = np.flatnonzero(path.step == 5)
    first = at5[path.kind[at5] == RELOCATION][0]
    assert np.allclose(path.points[first, 1, 0] - path.points[first - 1, 1, 0], -(0.3 - 0.05) * 0.01)
    assert np.allclose(path.points[first, 0], path.points[first - 1, 0], equal_nan=True)


def test_fingers_that_stay_press_with_the_plans_holding_force_while_another_relocates():
    # finger 1 moves from x = −1 to x = 0.5 while finger 2 holds the object alone: the plan says
    # finger 2 must then press 0.6 N, though it presses the pinch's 0.3 N floor before and after
    robot = reaching_everywhere()
    a, b, c = contact(-1.0), contact(1.0), contact(0.5)
    light = [np.array([0.05, 0, 0]), np.array([0.05, 0, 0])]
    steps = [PlanStep(pose(0), [], None, [a, b], [None, None], light, np.array([pose(0)])),
             PlanStep(pose(0), [], None, [c, b], [None, None], light, np.array([pose(0)]),
                      holding_forces=[None, np.array([0.6, 0, 0])])]
    plan = Plan("s", "h", "free_spheres", "cm", 2, 0, steps)
    path = fingertip_path(plan, robot, None, GRIP)
    relocation = np.flatnonzero(path.kind == RELOCATION)
    first = relocation[0]
    assert np.allclose(path.points[first, 1, 0] - path.points[first - 1, 1, 0], (0.6 - 0.3) * 0.01)
    assert np.allclose(path.points[first, 0], path.points[first - 1, 0])  # the mover has not left yet
    assert np.allclose(path.points[relocation, 1, 0], path.points[first, 1, 0])  # it holds throughout
    # a rig's hold margin presses that much more while the other moves, within max_force
    margin = fingertip_path(plan, robot, None, dataclasses.replace(GRIP, hold_margin=0.2))
    assert np.allclose(margin.points[first, 1, 0] - path.points[first - 1, 1, 0], (0.6 + 0.2 - 0.3) * 0.01)
    capped = fingertip_path(plan, robot, None, dataclasses.replace(GRIP, hold_margin=0.6))
    assert np.allclose(capped.points[first, 1, 0] - path.points[first - 1, 1, 0], (1.0 - 0.3) * 0.01)
    # without holding forces the relocation starts at once, finger 2 pressing as before
    steps[1].holding_forces = None
    plain = fingertip_path(plan, robot, None, GRIP)
    assert np.allclose(plain.points[np.flatnonzero(plain.kind == RELOCATION), 1, 0], plain.points[0, 1, 0])


def test_a_grasp_taken_apart_finger_by_finger_first_eases_to_the_planned_forces():
    # a pinch (finger 1 at x = −1 pressing +x, finger 2 at x = 1 pressing −x) planned at 0.05 N each
    # presses the 0.3 N floor; then both fingers move. The one that leaves second must not press its
    # floor on alone (passage_6 seed 8: the block pushed 1 mm off, the arriving finger missed it)
    robot = reaching_everywhere()
    a, b = contact(-1.0), FingerContact(np.array([1.0, 0, 0]), np.array([-1.0, 0, 0]))
    c, d = contact(-0.5), FingerContact(np.array([0.5, 0, 0]), np.array([-1.0, 0, 0]))
    light = [np.array([0.05, 0, 0]), np.array([-0.05, 0, 0])]
    steps = [PlanStep(pose(0), [], None, [a, b], [None, None], light, np.array([pose(0)])),
             PlanStep(pose(0), [], None, [c, d], [None, None], light, np.array([pose(0)]))]
    plan = Plan("s", "h", "free_spheres", "cm", 2, 0, steps)
    path = fingertip_path(plan, robot, None, GRIP, friction=0.8)
    first = np.flatnonzero(path.kind == RELOCATION)[0]
    eased = path.points[first] - path.points[first - 1]
    assert np.allclose(eased[:, 0], [-(0.3 - 0.05) * 0.01, (0.3 - 0.05) * 0.01])  # both, before either moves
    assert np.allclose(eased[:, 1:], 0.0)
    # one finger moving while the other stays: no easing, the mover leaves from its grip
    steps[1] = PlanStep(pose(0), [], None, [c, b], [None, None], light, np.array([pose(0)]))
    single = fingertip_path(plan, robot, None, GRIP, friction=0.8)
    relocation = np.flatnonzero(single.kind == RELOCATION)
    assert np.allclose(single.points[relocation, 1], single.points[0, 1])
