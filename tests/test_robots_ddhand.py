"""The DDHand model: finger kinematics, limits, reference plans, contacts, collision, relocation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_robots_fakes import TableAndBox, ddhand_spec_from_setup

from hidex.robots import DDHandModel, DDHandMotorZero, make_robot
from hidex.robots.ddhand_kinematics import DDHandGeometry
from hidex.robots.two_link import two_link_fk, two_link_ik, wrap_angle
from hidex.scenario.model import DDHand, SurfacePoints
from tests.conftest import FOLDERS

G = DDHandGeometry()
HAND = np.array([-1.0, 0.0, 8.3, 0.0, 0.0, 0.0, 1.0])  # occluded grasp
START = np.array([-1.6999, 0.0, 0.4999, 0.0, 0.0, 0.0, 1.0])
HALF = np.array([1.7, 1.7, 0.5])  # the 3.4 × 3.4 × 1 box
NONE = np.full(3, np.nan)
ZERO = np.zeros(3)


def box_outline(step: float = 0.2) -> SurfacePoints:
    """Surface points around the box's x–z outline at y = 0 with inward normals."""
    hx, _, hz = HALF
    xs = np.arange(-hx + step / 2, hx, step)
    zs = np.arange(-hz + step / 2, hz, step)
    pts = [np.stack((xs, 0 * xs, np.full_like(xs, s * hz)), 1) for s in (1, -1)]
    pts += [np.stack((np.full_like(zs, s * hx), 0 * zs, zs), 1) for s in (1, -1)]
    nrm = [np.tile([0, 0, -s], (len(xs), 1)) for s in (1, -1)] + [np.tile([-s, 0, 0], (len(zs), 1)) for s in (1, -1)]
    return SurfacePoints(np.concatenate(pts), np.concatenate(nrm).astype(float))


@pytest.fixture(scope="module")
def hand() -> DDHandModel:
    return make_robot(DDHand(hand_pose=HAND), surface=box_outline())


def one(finger: int, point, normal):
    """An assignment with only ``finger`` active."""
    points, normals = np.array([NONE, NONE]), np.array([ZERO, ZERO])
    points[finger], normals[finger] = point, normal
    return points, normals


# ------------------------------------------------------------------ 2-link kinematics
phi_plus = st.floats(0.05, math.pi - 0.05)


@settings(max_examples=300, deadline=None)
@given(st.floats(-math.pi, math.pi), phi_plus, st.sampled_from([1, -1]))
def test_two_link_fk_ik_round_trip_both_branches(theta1, phi, elbow):
    a, b = G.proximal, G.distal
    t2 = theta1 + elbow * phi
    x, z = two_link_fk(np.array(theta1), np.array(t2), a, b)
    s1, s2, reachable = two_link_ik(x, z, a, b, elbow)
    assert reachable
    assert abs(wrap_angle(s1 - theta1)) < 1e-9 and abs(wrap_angle(s2 - t2)) < 1e-9
    assert abs((s2 - s1) - elbow * phi) < 1e-9  # θ1 is kept continuous with θ2: no 2π jump in φ


@settings(max_examples=300, deadline=None)
@given(st.floats(0.0201, 0.0799), st.floats(-math.pi, math.pi), st.sampled_from([1, -1]))
def test_two_link_ik_fk_reaches_the_target(rho, angle, elbow):
    x, z = rho * math.cos(angle), rho * math.sin(angle)
    t1, t2, reachable = two_link_ik(np.array(x), np.array(z), G.proximal, G.distal, elbow)
    assert reachable
    fx, fz = two_link_fk(t1, t2, G.proximal, G.distal)
    assert abs(fx - x) < 1e-9 and abs(fz - z) < 1e-9


def test_degenerate_boundaries_are_unreachable_and_finite():
    a, b = G.proximal, G.distal
    x = np.array([a + b, a - b, 0.0, 0.1])
    t1, t2, reachable = two_link_ik(x, np.zeros(4), a, b)
    assert not reachable.any()
    assert np.isfinite(t1).all() and np.isfinite(t2).all()


# ------------------------------------------------------------------ whole-hand IK/FK (metres)
def limited_joints():
    """Joint vectors of one finger inside every limit: θ2 in its box, φ clear, θ1 ≥ −140°."""
    lo, hi = G.joint_box()
    phi_min = math.asin(G.link_clearance / G.proximal)
    return (
        st.tuples(st.floats(lo[1] + 1e-6, hi[1] - 1e-6), st.floats(phi_min + 1e-6, math.pi - phi_min - 1e-6))
        .map(lambda t: (t[0] - t[1], t[0]))
        .filter(lambda t: t[0] >= G.corner_theta1 + 1e-6 and math.hypot(*two_link_fk(*t, G.proximal, G.distal)) < 0.08 - 1e-6)
    )


@settings(max_examples=300, deadline=None)
@given(limited_joints(), limited_joints())
def test_hand_fk_ik_round_trip_over_the_reachable_workspace(hand, f1, f2):
    joints = np.array([[*f1, *f2]])
    tips = hand.forward_kinematics(joints)
    result = hand.inverse_kinematics(tips)
    assert result.ok.all(), result.reasons
    assert np.abs(result.joints - joints).max() < 1e-9
    assert np.abs(hand.forward_kinematics(result.joints) - tips).max() < 1e-12


def test_ik_ignores_the_hand_y_and_includes_the_hand_pose(hand):
    tips = hand.forward_kinematics(np.radians([[-100.0, 20.0, -100.0, 20.0]]))
    shifted = tips + np.array([0.0, 0.013, 0.0])
    assert np.allclose(hand.inverse_kinematics(shifted).joints, hand.inverse_kinematics(tips).joints)
    assert np.allclose(tips[0, :, 1], HAND[1] / 100.0)
    moved = make_robot(DDHand(hand_pose=HAND + np.array([1.0, 0, 0, 0, 0, 0, 0])))
    assert np.allclose(moved.forward_kinematics(np.radians([[-100.0, 20.0, -100.0, 20.0]]))[0, :, 0], tips[0, :, 0] + 0.01)


@pytest.mark.parametrize(
    "end_point, words",
    [
        ((0.06, -0.07), ("finger 1", "reach")),  # ρ ≈ 121 mm
        ((-0.037, -0.01), ("finger 1", "l1 − l2")),  # 10 mm from the base
        ((-0.037 + 0.04, 0.06), ("finger 1", "distal clearance")),  # reachable, distal link pointing up
        ((-0.0133 - 0.037, -0.025), ("finger 1", "forbidden-corner")),  # θ1 = −150°, θ2 = 0°
        ((-0.037 + 0.0799, 0.0), ("finger 1", "link clearance")),  # elbow angle 5.9°
    ],
)
def test_unreachable_and_limit_violating_targets_name_the_finger_and_limit(hand, end_point, words):
    E = np.array([[*end_point, *G.park_end_points[1]]])
    result = hand.joints_from_end_points(E)
    assert not result.ok[0]
    assert all(w in result.reasons[0] for w in words), result.reasons[0]
    assert np.isfinite(result.joints).all()


def test_finger_two_is_mirrored(hand):
    left = hand.joints_from_end_points(np.array([[-0.03, -0.05, 0.03, -0.05]]))
    assert left.ok[0]
    assert np.allclose(left.joints[0, :2], left.joints[0, 2:])
    bad = hand.joints_from_end_points(np.array([[-0.04, -0.05, 0.037 - 0.06, 0.06]]))
    assert not bad.ok[0] and bad.reasons[0].startswith("finger 2")


def test_nan_fingertips_go_to_the_park_high_on_each_fingers_own_side(hand):
    E = hand.linkage_end_points(np.full((1, 2, 3), np.nan))
    # contact points (∓25, −55) mm in the hand frame, not the reference's rest (end points (∓40, −50) mm,
    # rods 79 mm below the hand: inside occluded_grasp's block)
    assert np.allclose(E, [[-0.025 - G.end_offset_x, -0.055 + G.end_offset_z, 0.025 + G.end_offset_x,
                            -0.055 + G.end_offset_z]])
    assert hand.inverse_kinematics(np.full((3, 2, 3), np.nan)).ok.all()
    park = hand.park_positions() / hand.scale
    assert np.allclose(hand.linkage_end_points(park[None]), E)


def test_joint_box_bounds_the_limits():
    lo, hi = G.joint_box()
    assert np.allclose(np.degrees(lo[:2]), [-140.0, -27.769], atol=1e-3)
    assert np.allclose(np.degrees(hi[:2]), [77.98, 87.769], atol=1e-2)


def test_motor_zero_conversion_round_trips_and_matches_the_reference():
    mz = DDHandMotorZero()
    zero = np.radians([[-140.0, -6.05, -140.0, -6.05]])
    assert np.allclose(mz.to_motor(zero), 0.0, atol=1e-12)
    q = np.radians([[-100.0, 30.0, -80.0, 10.0]])
    assert np.allclose(mz.to_motor(q)[0, :2], np.radians([100.0 - 140.0, 36.05]))
    assert np.allclose(mz.from_motor(mz.to_motor(q)), q)


# ------------------------------------------------------------------ reference plans
def test_reference_plan_targets_pass_our_limits_and_ik(reference_data):
    folders = sorted((reference_data / "ddhand_tasks").iterdir())
    assert len(folders) == 5
    total = 0
    for folder in folders:
        spec, _ = ddhand_spec_from_setup(folder)
        rows = np.genfromtxt(folder / "output.csv", delimiter=",")
        result = make_robot(spec).joints_from_end_points(rows[:, :4])
        assert result.ok.all(), (folder.name, [r for r in result.reasons if r][:3])
        degrees = np.degrees(result.joints)
        assert degrees[:, 0::2].min() > -131.0 and degrees[:, 1::2].max() < 79.0
        total += 2 * len(rows)
    assert total == 1202  # the five plans' 601 rows, two fingers each


def test_calibration_and_default_rows_reproduce_the_reference(reference_data):
    for folder in sorted((reference_data / "ddhand_tasks").iterdir()):
        spec, start = ddhand_spec_from_setup(folder)
        model = make_robot(spec)
        rows = np.genfromtxt(folder / "output.csv", delimiter=",", max_rows=2)
        calibration = model.calibration_fingertips(start)
        defaults = model.default_fingertips(start)
        assert np.allclose(calibration[0], rows[0, 4:7], atol=1e-9)  # row 1: finger 2's world columns are garbage
        # finger 2 is parked in row 1: at our park, not the reference's rest (see the park test)
        ends = model.linkage_end_points(calibration[None] / spec.scale)[0]
        assert np.allclose(ends[:2], rows[0, :2], atol=1e-9) and np.allclose(ends[2:], G.park_end_points[1])
        assert np.allclose(defaults, rows[1, [[4, 5, 6], [10, 11, 12]]], atol=1e-9)
        assert np.allclose(model.linkage_end_points(defaults[None] / spec.scale), rows[1, :4], atol=1e-9)
        assert model.inverse_kinematics(defaults[None] / spec.scale).ok.all()


def test_calibration_is_an_offset_from_the_start_pose():
    spec, start = ddhand_spec_from_setup(FOLDERS / "ddhand_lift")  # start (-1.5, 0, 0.4999), offset (-1.6, 0, 0.4)
    assert np.allclose(make_robot(spec).calibration_fingertips(start)[0], [-3.1, 0.0, 0.8999])
    turned = np.array([*start[:3], 0.0, np.sqrt(0.5), 0.0, np.sqrt(0.5)])  # a quarter turn about y: x → -z
    assert np.allclose(make_robot(spec).calibration_fingertips(turned)[0], [-1.1, 0.0, 2.0999])


def test_occluded_grasp_calibration_is_an_offset_from_the_start_pose(reference_data):
    spec, start = ddhand_spec_from_setup(reference_data / "ddhand_tasks" / "ddhand_occluded_grasp")
    assert np.allclose(make_robot(spec).calibration_fingertips(start)[0], [-3.3999, 0.0, 0.9999])


# ------------------------------------------------------------------ planner checks
def test_planner_feasibility_checks_each_finger_and_the_pair(hand):
    left = np.array([-1.7, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])
    right = np.array([1.7, 0.0, 0.0]), np.array([-1.0, 0.0, 0.0])
    pinch = np.array([left[0], right[0]]), np.array([left[1], right[1]])
    assert hand.kinematic_feasibility(START, *pinch)
    crossed = np.array([right[0], left[0]]), np.array([right[1], left[1]])
    verdict = hand.kinematic_feasibility(START, *crossed)
    assert not verdict and "cross" in verdict.reason
    close = np.array([[0.0, 0.0, 0.5], [0.3, 0.0, 0.5]]), np.array([[0, 0, -1.0], [0, 0, -1.0]])
    verdict = hand.kinematic_feasibility(START, *close)
    assert not verdict and "closer than 2.5·r_tip" in verdict.reason
    far = one(1, np.array([0.0, 0.0, -8.0]), np.array([0.0, 0.0, 1.0]))
    verdict = hand.kinematic_feasibility(START, *far)
    assert not verdict and verdict.reason.startswith("finger 2:")
    assert hand.kinematic_feasibility(START, np.full((2, 3), np.nan), np.zeros((2, 3)))


def test_batched_feasibility_matches_single_calls(hand):
    rng = np.random.default_rng(3)
    surface = box_outline()
    idx = rng.integers(0, len(surface), size=(200, 2))
    points, normals = surface.points[idx], surface.normals[idx]
    points[:20, 1] = np.nan  # some single-finger assignments
    normals[:20, 1] = 0.0
    many = hand.kinematic_feasibility_many(START, points, normals)
    single = [bool(hand.kinematic_feasibility(START, p, n)) for p, n in zip(points, normals)]
    assert many.tolist() == single
    assert 0 < many.sum() < len(many)


def test_points_in_workspace_are_exactly_the_ik_feasible_points(hand):
    surface = box_outline()
    for finger in (0, 1):
        inside = set(hand.points_in_workspace(START, surface.points, finger).tolist())
        for k, (p, n) in enumerate(zip(surface.points, surface.normals)):
            assert (k in inside) == bool(hand.kinematic_feasibility(START, *one(finger, p, n)))


def test_line_contact_points_lie_along_the_hand_y_axis_in_the_object_frame():
    turned = np.array([0.0, 0.0, 2.0, 0.0, 0.0, math.sin(math.pi / 8), math.cos(math.pi / 8)])  # 45° about z
    model = make_robot(DDHand(hand_pose=np.array([0, 0, 8, 0, 0, 0, 1.0])))
    p, n = np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]), np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    pts, nrm, fingers = model.point_contacts(turned, p, n)
    assert pts.shape == (12, 3) and fingers.tolist() == [0] * 6 + [1] * 6
    axis = np.array([math.sqrt(0.5), math.sqrt(0.5), 0.0])  # R_WOᵀ·ŷ for a +45° turn about z
    assert np.allclose(model.rod_axis_in_object(turned), axis)
    centres = pts.reshape(2, 2, 3, 3).mean(axis=2)  # per finger, the two patch centres
    for f in range(2):
        assert np.allclose(centres[f, 1] - centres[f, 0], 2.0 * axis)  # rod length 0.02 m × 100
        assert np.allclose(centres[f].mean(axis=0), p[f])
    offsets = pts.reshape(2, 2, 3, 3) - centres[:, :, None, :]
    assert np.allclose(np.linalg.norm(offsets, axis=-1), 0.2)  # s·r_tip
    assert np.allclose(offsets @ np.array([1.0, 0, 0]), 0.0)  # tangent plane of the x faces
    assert np.allclose(nrm, np.repeat(n, 6, axis=0))
    vertical = make_robot(DDHand(hand_pose=np.array([0, 0, 8, 0, 0, 0, 1.0]), finger_type="vertical"))
    assert vertical.point_contacts(turned, p, n)[0].shape == (6, 3)


# ------------------------------------------------------------------ collision
def test_rod_bodies_touch_but_do_not_collide_and_name_what_they_hit(hand):
    scene = TableAndBox(table_z=0.0, half_extents=HALF)
    side = one(0, np.array([-1.7, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]))
    assert hand.collision_feasibility(START, *side, scene)
    low = one(0, np.array([-1.7, 0.0, -0.45]), np.array([1.0, 0.0, 0.0]))  # rod axis 0.05 above the table
    verdict = hand.collision_feasibility(START, *low, scene)
    assert not verdict and "finger 1" in verdict.reason and "environment" in verdict.reason
    front = one(1, np.array([0.5, -1.7, 0.0]), np.array([0.0, 1.0, 0.0]))  # rod along y pokes into the box
    verdict = hand.collision_feasibility(START, *front, scene)
    assert not verdict and "finger 2" in verdict.reason and "object" in verdict.reason
    batch = np.stack((side[0], low[0], front[0])), np.stack((side[1], low[1], front[1]))
    scene.calls.clear()
    assert hand.collision_feasibility_many(START, *batch, scene).tolist() == [True, False, False]
    assert len(scene.calls) == 1


def test_vertical_finger_bodies_sit_above_the_contact():
    model = make_robot(DDHand(hand_pose=HAND, finger_type="vertical"))
    scene = TableAndBox(table_z=0.0, half_extents=HALF)
    top = one(0, np.array([-1.0, 0.0, 0.5]), np.array([0.0, 0.0, -1.0]))
    assert model.collision_feasibility(START, *top, scene)
    side = one(0, np.array([-1.7, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]))  # stem runs up along the box side
    assert model.collision_feasibility(START, *side, scene)
    assert {c[0] for c in scene.calls} == {"spheres", "cylinders"}


# ------------------------------------------------------------------ relocation
HELD = np.array([-1.0, 0.0, 1.5, 0.0, 0.0, 0.0, 1.0])  # the box held 1 cm above the table, under the hand


def offset_from_box(world: np.ndarray) -> np.ndarray:
    local = world - HELD[:3]
    outside = np.maximum(np.abs(local) - HALF, 0.0)
    return np.linalg.norm(outside, axis=1)


def test_relocation_walks_around_the_object_at_the_relocation_distance(hand):
    scene = TableAndBox(table_z=0.0, half_extents=HALF)
    start = np.array([-1.7, 0.0, 0.05]), np.array([1.0, 0.0, 0.0])
    end = np.array([-0.3, 0.0, 0.5]), np.array([0.0, 0.0, -1.0])
    path = hand.relocation_path(HELD, 0, start, end, scene)
    assert path is not None
    assert np.allclose(path[0], start[0] + HELD[:3]) and np.allclose(path[-1], end[0] + HELD[:3])
    assert np.allclose(path[1], path[0] - 0.8 * start[1])  # lift-off along the outward normal
    assert np.allclose(path[-2], path[-1] - 0.8 * end[1])  # approach along the normal
    middle = offset_from_box(path[1:-1])
    assert (middle >= 0.8 - 1e-9).all() and (middle <= 0.8 * math.sqrt(2) + 1e-9).all()
    normals = np.array([[0.0, 0.0, -1.0]] * len(path))
    world_points = path - HELD[:3]
    for k in range(1, len(path)):
        assert hand.kinematic_feasibility(HELD, *one(0, world_points[k], normals[k]))
    # the short way is over the top-left corner; the way under the box is blocked by the table anyway
    assert path[:, 2].min() >= path[0, 2] - 1e-9 and path[:, 2].max() <= HELD[2] + 0.5 + 0.8 + 1e-9
    assert (np.linalg.norm(np.diff(path, axis=0), axis=1) < 1.5).all()


def test_relocation_is_none_when_every_route_is_blocked(hand):
    scene = TableAndBox(table_z=0.5, half_extents=HALF)  # the table 0.5 under the box
    start = np.array([-1.7, 0.0, 0.05]), np.array([1.0, 0.0, 0.0])
    bottom = np.array([-1.0, 0.0, -0.5]), np.array([0.0, 0.0, 1.0])  # its lift-off point is inside the table
    assert hand.relocation_path(HELD, 0, start, bottom, scene) is None


def test_relocation_lifts_off_less_where_the_full_distance_has_no_room(hand):
    scene = TableAndBox(table_z=0.3, half_extents=HALF)  # 0.7 under the box: less than the 0.8 lift-off
    start = np.array([-1.0, 0.0, -0.5]), np.array([0.0, 0.0, 1.0])  # along the bottom face
    end = np.array([0.5, 0.0, -0.5]), np.array([0.0, 0.0, 1.0])
    path = hand.relocation_path(HELD, 0, start, end, scene)
    assert path is not None
    lift = path[1] - path[0]
    assert np.allclose(lift / np.linalg.norm(lift), [0.0, 0.0, -1.0]) and np.linalg.norm(lift) < 0.8
    assert path[1:-1, 2].min() - hand.body_radius > 0.3  # the rod stays above the table


def test_release_lifts_off_and_goes_to_the_park_and_arrival_reverses_it(hand):
    scene = TableAndBox(table_z=0.0, half_extents=HALF)
    contact = np.array([-1.0, 0.0, 0.5]), np.array([0.0, 0.0, -1.0])
    park = hand.park_positions()[0]
    release = hand.relocation_path(HELD, 0, contact, None, scene)
    assert np.allclose(release[0], contact[0] + HELD[:3]) and np.allclose(release[-1], park)
    assert np.allclose(release[1] - release[0], [0.0, 0.0, 0.8])  # lift off along the outward normal
    arrival = hand.relocation_path(HELD, 0, None, contact, scene)
    assert np.allclose(arrival, release[::-1])  # free_position None = at the park point
    again = hand.relocation_path(HELD, 0, None, contact, scene, free_position=release[1])
    assert np.allclose(again[0], release[1]) and np.allclose(again[-1], release[0])
    assert not hand.free_finger_collides(HELD, 0, hand.park_positions(), scene).any()


class WalledOff(TableAndBox):
    """TableAndBox plus a wall filling x < ``wall_x`` (here: around finger 1's park point)."""

    wall_x = -3.0

    def spheres_collide(self, object_pose, centres, radius, check_object=True):
        hit = super().spheres_collide(object_pose, centres, radius, check_object)
        return hit | (np.asarray(centres, dtype=float).reshape(-1, 3)[:, 0] - radius < self.wall_x)

    def cylinders_collide(self, object_pose, centres, axes, radius, length, check_object=True):
        hit = super().cylinders_collide(object_pose, centres, axes, radius, length, check_object)
        return hit | (np.asarray(centres, dtype=float).reshape(-1, 3)[:, 0] - radius < self.wall_x)


def test_release_holds_at_the_lift_off_point_when_the_park_is_blocked(hand):
    scene = WalledOff(table_z=0.0, half_extents=HALF)
    assert scene.cylinders_collide(HELD, hand.park_positions()[:1], np.array([[0.0, 1.0, 0.0]]), 0.2, 2.0)[0]
    contact = np.array([-1.0, 0.0, 0.5]), np.array([0.0, 0.0, -1.0])
    release = hand.relocation_path(HELD, 0, contact, None, scene)
    assert release.shape == (2, 3) and np.allclose(release[1] - release[0], [0.0, 0.0, 0.8])
    assert hand.relocation_path(HELD, 0, None, contact, scene, free_position=release[1]) is not None


def test_relocation_needs_the_surface():
    model = make_robot(DDHand(hand_pose=HAND))
    contact = np.array([-1.0, 0.0, 0.5]), np.array([0.0, 0.0, -1.0])
    with pytest.raises(Exception, match="surface points"):
        model.relocation_path(HELD, 0, contact, contact, TableAndBox())


@pytest.mark.parametrize("yaw", [0.01, -0.02])
def test_relocation_tolerates_a_slightly_yawed_hand(yaw):
    """A calibrated hand pose is never exactly axis-aligned: its rods then meet a face at a small angle."""
    pose = HAND.copy()
    pose[3:] = [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]
    yawed = make_robot(DDHand(hand_pose=pose), surface=box_outline())
    scene = TableAndBox(table_z=0.0, half_extents=HALF)
    start = np.array([-1.7, 0.0, 0.05]), np.array([1.0, 0.0, 0.0])
    end = np.array([-0.3, 0.0, 0.5]), np.array([0.0, 0.0, -1.0])
    assert yawed.collision_feasibility(HELD, *one(0, *start), scene)
    for a, b in ((start, end), (None, end), (start, None)):
        path = yawed.relocation_path(HELD, 0, a, b, scene)
        assert path is not None and np.isfinite(path).all()
    steep = np.array([0.5, -1.7, 0.0]), np.array([0.0, 1.0, 0.0])  # the rod along y still pokes into a y face
    assert not yawed.collision_feasibility(HELD, *one(1, *steep), scene)


def test_the_single_set_kinematic_check_answers_as_the_batch():
    """``kinematic_ok`` (plain floats, one set) gives ``kinematic_feasibility``'s answer everywhere,
    limits and pair rules included: seeded sets on the outline at poses turned about hand y."""
    spec, start = ddhand_spec_from_setup(FOLDERS / "ddhand_lift")
    outline = box_outline(0.05)
    robot = make_robot(spec, metres_per_unit=0.01, surface=outline)
    rng = np.random.default_rng(7)
    answers = []
    for _ in range(3000):
        pose = np.asarray(start, dtype=float).copy()
        pose[[0, 2]] += rng.normal(0.0, 1.0, 2)
        angle = rng.uniform(-math.pi, math.pi)
        pose[3:] = [0.0, math.sin(angle / 2), 0.0, math.cos(angle / 2)]
        points, normals = np.full((2, 3), np.nan), np.zeros((2, 3))
        for f in range(2):
            if rng.random() < 0.85:
                i = int(rng.integers(len(outline.points)))
                points[f], normals[f] = outline.points[i], outline.normals[i]
        expected = bool(robot.kinematic_feasibility(pose, points, normals))
        assert robot.kinematic_ok(pose, points, normals) is expected
        answers.append(expected)
    assert 0.1 < np.mean(answers) < 0.9  # both answers are exercised
