"""Fingertip trajectories from plans: contacts ride the dense object path, relocations in between."""

import numpy as np
import pytest

from hidex.geometry.pose import transform_points
from hidex.hardware.fingertips import OBJECT_MOTION, RELOCATION, PlanExecutionError, fingertip_path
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
