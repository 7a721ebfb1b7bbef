"""The delta array: linear-delta IK/FK, workspace reach, planner checks, relocation inside the cylinder."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_robots_fakes import TableAndBox, delta_spec_from_setup

from hidex.errors import HidexError
from hidex.robots import DeltaArrayModel, DeltaRig, LinearDeltaGeometry, make_robot
from hidex.robots.linear_delta import CARRIAGE_HIGH, CARRIAGE_LOW, LEG_TOO_SHORT, OK, delta_fk, delta_ik
from hidex.scenario.model import DeltaArray, SurfacePoints

G = LinearDeltaGeometry()
R, H, r = 2.4, 6.0, 0.75
SPEC = DeltaArray(
    locations=np.array([[0.0, 0.0, 0.0], [4.33, 0.0, 0.0], [0.0, 5.0, 0.0]]), finger_radius=r, workspace_radius=R, workspace_height=H
)
IDENTITY = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
NONE, ZERO = np.full(3, np.nan), np.zeros(3)


@pytest.fixture(scope="module")
def array() -> DeltaArrayModel:
    return make_robot(SPEC)


def one(n: int, finger: int, point, normal):
    points, normals = np.full((n, 3), np.nan), np.zeros((n, 3))
    points[finger], normals[finger] = point, normal
    return points, normals


# ------------------------------------------------------------------ single delta kinematics
heights = st.tuples(*(st.floats(G.carriage_min, G.carriage_max),) * 3)


@settings(max_examples=300, deadline=None)
@given(heights)
def test_delta_fk_then_ik_recovers_the_carriages(h):
    h = np.array([h])
    platform = delta_fk(G, h)
    if not np.isfinite(platform).all():  # no working-mode assembly: FK says so
        assert np.isnan(platform).all()
        return
    back, code, _ = delta_ik(G, platform)
    assert code[0] == OK
    assert np.abs(back - h).max() < 1e-9


@settings(max_examples=300, deadline=None)
@given(st.floats(0.0, 0.028), st.floats(-math.pi, math.pi), st.floats(0.06, 0.1))
def test_delta_ik_then_fk_reaches_the_point(radius, angle, z):
    p = np.array([[radius * math.cos(angle), radius * math.sin(angle), z]])
    h, code, _ = delta_ik(G, p)
    if code[0] != OK:
        return
    assert np.abs(delta_fk(G, h) - p).max() < 1e-9


def test_delta_ik_failures_are_coded_and_finite():
    p = np.array([[0.05, 0.0, 0.08], [0.0, 0.0, 0.03], [0.0, 0.0, 0.16], [0.0, 0.0, 0.08]])
    h, code, rail = delta_ik(G, p)
    assert code.tolist() == [LEG_TOO_SHORT, CARRIAGE_LOW, CARRIAGE_HIGH, OK]
    assert np.isfinite(h).all()
    assert rail[0] == 0  # the first rail out of reach (the 90° and 210° rails both are)


# ------------------------------------------------------------------ the default rig covers the cylinder
cylinder_point = st.tuples(
    st.one_of(st.just(R), st.floats(0.0, R)), st.floats(-math.pi, math.pi), st.one_of(st.just(0.0), st.just(H), st.floats(0.0, H))
)


@settings(max_examples=500, deadline=None)
@given(cylinder_point, st.integers(0, 2))
def test_every_point_of_the_workspace_cylinder_is_ik_reachable(array, point, robot):
    rho, angle, z = point
    tips = np.full((1, 3, 3), np.nan)
    tips[0, robot] = (SPEC.locations[robot] + [rho * math.cos(angle), rho * math.sin(angle), z]) * 0.01
    result = array.inverse_kinematics(tips)
    assert result.ok[0], result.reasons[0]
    back = array.forward_kinematics(result.joints)
    assert np.abs(back[0, robot] - tips[0, robot]).max() < 1e-9


def test_cylinder_boundary_is_reachable_densely(array):
    angles = np.radians(np.arange(0, 360, 0.5))
    ring = np.stack((R * np.cos(angles), R * np.sin(angles)), axis=1)
    pts = np.concatenate([np.column_stack((ring, np.full(len(ring), z))) for z in (0.0, H / 2, H)])
    pts = np.concatenate((pts, [[0.0, 0.0, 0.0], [0.0, 0.0, H]]))
    tips = np.repeat((pts * 0.01)[:, None, :], 3, axis=1) + SPEC.locations * 0.01
    assert array.inverse_kinematics(tips).ok.all()


def test_a_rig_that_does_not_cover_the_cylinder_is_rejected():
    with pytest.raises(HidexError, match="robot 2"):
        DeltaArrayModel(SPEC, rigs=(DeltaRig((0, 0, -0.054)), DeltaRig((0, 0, -0.04)), DeltaRig((0, 0, -0.054))))
    wide = DeltaArray(locations=np.zeros((1, 3)), finger_radius=r, workspace_radius=3.0, workspace_height=H)
    with pytest.raises(HidexError, match="no platform height"):
        make_robot(wide)
    shifted = DeltaRig((0.001, 0.0, -0.0544), fingertip_length=0.0)
    assert DeltaArrayModel(SPEC, rigs=(shifted,) * 3).inverse_kinematics(np.array([SPEC.locations * 0.01])).ok.all()


def test_execution_ik_names_the_finger_rail_and_limit(array):
    tips = SPEC.locations[None].repeat(3, axis=0) * 0.01
    tips[0, 1] += [0.05, 0.0, 0.03]  # far outside: a leg cannot reach
    tips[1, 2] += [0.0, 0.0, -0.02]  # below the stroke
    tips[2, 0] += [0.0, 0.0, 0.2]  # above the stroke
    result = array.inverse_kinematics(tips)
    assert not result.ok.any()
    assert result.reasons[0].startswith("finger 2: rail") and "leg length" in result.reasons[0]
    assert result.reasons[1].startswith("finger 3") and "below its lower limit" in result.reasons[1]
    assert result.reasons[2].startswith("finger 1") and "above its upper limit" in result.reasons[2]
    assert np.isfinite(result.joints).all()


def test_free_fingers_park_and_joints_are_three_carriages_per_robot(array):
    result = array.inverse_kinematics(np.full((4, 3, 3), np.nan))
    assert result.ok.all() and result.joints.shape == (4, 9)
    assert np.allclose(array.forward_kinematics(result.joints)[0], array.park_positions() * 0.01)
    lo, hi = array.joint_limits()
    assert np.all(lo == 0.005) and np.all(hi == 0.0985) and len(array.joint_names) == 9


# ------------------------------------------------------------------ planner checks
def test_fingertip_is_the_sphere_centre_outside_the_surface(array):
    pose = np.array([1.0, 0.5, 1.5, 0.0, 0.0, math.sin(0.3), math.cos(0.3)])
    p, n = np.array([0.5, 0.0, 0.0]), np.array([-1.0, 0.0, 0.0])
    tips = array.fingertip_positions(pose, *one(3, 0, p, n))
    Rm = np.array([[math.cos(0.6), -math.sin(0.6), 0], [math.sin(0.6), math.cos(0.6), 0], [0, 0, 1]])
    assert np.allclose(tips[0], Rm @ (p - r * n) + pose[:3])
    assert np.isnan(tips[1:]).all()


def test_workspace_boundary_is_inside(array):
    n = np.array([0.0, 1.0, 0.0])  # centre = p − r·n = p − (0, r, 0)
    on_rim = np.array([R, r, 3.0])  # centre (R, 0, 3): on the cylinder wall
    assert array.kinematic_feasibility(IDENTITY, *one(3, 0, on_rim, n))
    top = np.array([0.0, r, H])  # centre at the very top
    assert array.kinematic_feasibility(IDENTITY, *one(3, 0, top, n))
    verdict = array.kinematic_feasibility(IDENTITY, *one(3, 0, on_rim + [1e-6, 0, 0], n))
    assert not verdict and verdict.reason.startswith("finger 1") and "axis" in verdict.reason
    verdict = array.kinematic_feasibility(IDENTITY, *one(3, 0, top + [0, 0, 1e-6], n))
    assert not verdict and "bottom" in verdict.reason


def test_contact_inside_but_sphere_centre_outside_is_rejected(array):
    """We test the driven point; the reference would accept this contact point."""
    p, n = np.array([2.0, 0.0, 1.0]), np.array([-1.0, 0.0, 0.0])  # centre at x = 2.75 > R
    assert not array.kinematic_feasibility(IDENTITY, *one(3, 0, p, n))


def test_fingertip_separation_is_measured_in_world_x_y():
    spec = DeltaArray(locations=np.array([[0.0, 0.0, 0.0], [0.0, 1.5, 0.0]]), finger_radius=0.5, workspace_radius=R, workspace_height=H)
    model = make_robot(spec)
    down = np.array([0.0, 0.0, 0.0, math.sin(math.pi / 4), 0.0, 0.0, math.cos(math.pi / 4)])  # 90° about x
    down[2] = 3.0
    # object-frame y maps to world z: the pair is far apart in object x–y but 1.0 apart in world x–y
    p = np.array([[0.0, 0.0, 0.0], [0.0, 1.5, 0.0]])  # object frame → world (0, 0, 3) and (0, 0, 4.5)
    nrm = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    nrm[:, 0] = 1.0  # push along world x: centres shifted to x = −0.5
    verdict = model.kinematic_feasibility(down, p, nrm)
    assert not verdict and "fingers 1 and 2" in verdict.reason and "x–y" in verdict.reason
    apart = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -1.6]])  # world y 0 and 1.6: object-frame x–y identical
    assert model.kinematic_feasibility(down, apart, nrm)


def test_batched_feasibility_matches_single_calls(array):
    rng = np.random.default_rng(7)
    points = rng.uniform([-3, -3, 0], [8, 8, 6], size=(300, 3, 3))
    normals = rng.normal(size=(300, 3, 3))
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    points[rng.random((300, 3)) < 0.3] = np.nan
    many = array.kinematic_feasibility_many(IDENTITY, points, normals)
    assert many.tolist() == [bool(array.kinematic_feasibility(IDENTITY, p, n)) for p, n in zip(points, normals)]
    assert 0 < many.sum() < len(many)


def test_points_in_workspace_use_the_sphere_centre(array):
    rng = np.random.default_rng(1)
    pts = rng.uniform([-4, -4, 0], [4, 4, 7], size=(200, 3))
    nrm = rng.normal(size=(200, 3))
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    got = array.points_in_workspace(IDENTITY, pts, 0, nrm).tolist()
    expected = [k for k in range(200) if array.kinematic_feasibility(IDENTITY, *one(3, 0, pts[k], nrm[k]))]
    assert got == expected and got
    with pytest.raises(ValueError, match="normals"):
        array.points_in_workspace(IDENTITY, pts, 0)
    known = make_robot(SPEC, surface=SurfacePoints(pts, nrm))
    assert known.points_in_workspace(IDENTITY, pts, 0).tolist() == got


def test_patch_contacts_and_sphere_collision(array):
    scene = TableAndBox(table_z=0.0, half_extents=(1.0, 1.0, 1.0))
    pose = np.array([1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0])
    touching = one(3, 0, np.array([-1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]))  # sphere centre (−0.75, 0, 1)
    assert array.collision_feasibility(pose, *touching, scene)
    low = one(3, 0, np.array([-1.0, 0.0, -0.6]), np.array([1.0, 0.0, 0.0]))  # centre 0.4 above the table
    verdict = array.collision_feasibility(pose, *low, scene)
    assert not verdict and "environment" in verdict.reason
    pts, nrm, fingers = array.point_contacts(pose, *touching)
    assert pts.shape == (3, 3) and fingers.tolist() == [0, 0, 0]
    assert np.allclose(np.linalg.norm(pts - [-1.0, 0.0, 0.0], axis=1), r)


# ------------------------------------------------------------------ relocation
def test_relocation_lifts_traverses_and_lowers_inside_the_cylinder(array):
    scene = TableAndBox(table_z=0.0, half_extents=(1.0, 1.0, 1.0))
    pose = np.array([1.2, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0])  # box beside robot 1's axis
    start = np.array([-1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])  # left face, centre (−0.55, 0, 1)
    end = np.array([-1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])
    end = np.array([-1.0, 0.6, 0.1]), end[1]  # centre 1.1 above the table: clear of it by more than FREE_CLEARANCE
    path = array.relocation_path(pose, 0, start, end, scene)
    assert path is not None
    tips = array.fingertip_positions(pose, *one(3, 0, *start))[0], array.fingertip_positions(pose, *one(3, 0, *end))[0]
    assert np.allclose(path[0], tips[0]) and np.allclose(path[-1], tips[1])
    rel = path - SPEC.locations[0]
    assert (np.hypot(rel[:, 0], rel[:, 1]) <= R + 1e-9).all() and (rel[:, 2] >= -1e-9).all() and (rel[:, 2] <= H + 1e-9).all()
    assert not scene.spheres_collide(pose, path[1:], r * 0.98).any()
    assert (np.linalg.norm(np.diff(path, axis=0), axis=1) <= r / 2 + 1e-9).all()


def test_relocation_to_a_target_outside_the_cylinder_is_none(array):
    scene = TableAndBox(table_z=0.0, half_extents=(1.0, 1.0, 1.0))
    pose = np.array([1.2, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0])
    start = np.array([-1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])
    far = np.array([1.0, 0.0, 0.0]), np.array([-1.0, 0.0, 0.0])  # right face: centre x = 2.95
    assert array.relocation_path(pose, 0, start, far, scene) is None


class Enclosed(TableAndBox):
    """TableAndBox under a ceiling at ``ceiling_z`` and beside a wall filling x < ``wall_x``."""

    def __init__(self, ceiling_z: float = np.inf, wall_x: float = -np.inf):
        super().__init__(table_z=0.0, half_extents=(1.0, 1.0, 1.0))
        self.ceiling_z, self.wall_x = ceiling_z, wall_x

    def spheres_collide(self, object_pose, centres, radius, check_object=True):
        c = np.asarray(centres, dtype=float).reshape(-1, 3)
        hit = super().spheres_collide(object_pose, c, radius, check_object)
        return hit | (c[:, 2] + radius > self.ceiling_z) | (c[:, 0] - radius < self.wall_x)


def test_release_rises_to_the_top_and_arrival_comes_down_from_above(array):
    scene = Enclosed()
    pose = np.array([1.2, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0])
    contact = np.array([-1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])  # centre (−0.55, 0, 1), backed (−1.3, 0, 1)
    release = array.relocation_path(pose, 0, contact, None, scene)
    assert np.allclose(release[0], [-0.55, 0.0, 1.0]) and np.allclose(release[-1], [-1.3, 0.0, H])
    assert any(np.allclose(q, [-1.3, 0.0, 1.0]) for q in release)
    assert np.allclose(array.park_positions()[0], [0.0, 0.0, H])
    arrival = array.relocation_path(pose, 0, None, contact, scene)  # from the park point
    assert np.allclose(arrival[0], [0.0, 0.0, H]) and np.allclose(arrival[-1], [-0.55, 0.0, 1.0])
    assert any(np.allclose(q, [-1.3, 0.0, H]) for q in arrival)  # traverse on top, then lower
    again = array.relocation_path(pose, 0, None, contact, scene, free_position=release[-1])
    assert np.allclose(again, release[::-1])  # the same route, reversed
    under = np.array([0.8, 0.0, r])  # under the box: no way out
    assert array.relocation_path(pose, 0, None, contact, scene, free_position=under) is None


def test_release_under_a_ceiling_moves_radially_away_or_holds(array):
    pose = np.array([1.2, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0])
    contact = np.array([-1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])
    away = array.relocation_path(pose, 0, contact, None, Enclosed(ceiling_z=2.5))
    assert np.allclose(away[-1], [-R, 0.0, 1.5 * r])  # to the cylinder wall, then down near the table
    held = array.relocation_path(pose, 0, contact, None, Enclosed(ceiling_z=2.5, wall_x=-2.3))
    assert np.allclose(held[-1], [-1.3, 0.0, 1.0])  # held at the back-off point
    assert array.relocation_path(pose, 0, contact, None, Enclosed(ceiling_z=2.5, wall_x=-1.5)) is None


def test_reference_delta_tasks_build_and_their_plans_are_mostly_feasible(reference_data):
    """With the sphere-centre rule most reference fingertips stay feasible; the rest lie up to r outside."""
    for name, expected_outside in (("passage", 45), ("planar_reorient", 8)):
        folder = reference_data / "delta_array_tasks" / name
        spec = delta_spec_from_setup(folder)
        model = make_robot(spec)
        rows = np.genfromtxt(folder / "output.csv", delimiter=",")
        n = model.finger_count
        fingers = rows[:, : 6 * n].reshape(-1, n, 6)
        outside = 0
        for row, pose in zip(fingers, rows[:, 6 * n :]):
            centres = model.fingertip_positions(pose, row[:, :3], row[:, 3:])
            outside += int(model._workspace_codes(centres)[2].sum())
        assert outside == expected_outside
