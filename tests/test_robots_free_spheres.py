"""Free sphere fingertips: workspace boxes, the outside-the-surface sphere, contacts, collision, IK, relocation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_robots_fakes import TableAndBox

from hidex.errors import HidexError
from hidex.robots import FreeSpheresModel, make_robot
from hidex.scenario.model import DDHand, FreeSpheres

INHAND_BOXES = (
    np.array([-0.75, -0.25, -0.625, 0.625, -0.625, 0.625]),
    np.array([0.25, 0.75, -0.625, 0.625, -0.625, 0.625]),
    np.array([-0.625, 0.625, -0.75, -0.25, -0.625, 0.625]),
    np.array([-0.625, 0.625, 0.25, 0.75, -0.625, 0.625]),
)
IDENTITY = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
ON_TABLE = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0])  # a 2 × 2 × 2 box resting on z = 0


@pytest.fixture(scope="module")
def boxed() -> FreeSpheresModel:
    return make_robot(FreeSpheres(count=4, radius=0.1, workspaces=INHAND_BOXES))


@pytest.fixture(scope="module")
def free() -> FreeSpheresModel:
    return make_robot(FreeSpheres(count=2, radius=0.15))


def one(n: int, finger: int, point, normal):
    points, normals = np.full((n, 3), np.nan), np.zeros((n, 3))
    points[finger], normals[finger] = point, normal
    return points, normals


def test_workspace_boxes_constrain_the_contact_point_inclusively(boxed):
    corner = np.array([-0.25, 0.625, -0.625])  # a corner of box 1
    n = np.array([1.0, 0.0, 0.0])
    assert boxed.kinematic_feasibility(IDENTITY, *one(4, 0, corner, n))
    verdict = boxed.kinematic_feasibility(IDENTITY, *one(4, 0, corner + [1e-6, 0, 0], n))
    assert not verdict and verdict.reason.startswith("finger 1: contact point x")
    verdict = boxed.kinematic_feasibility(IDENTITY, *one(4, 1, corner, n))  # finger 2 may only use box 2
    assert not verdict and verdict.reason.startswith("finger 2")
    turned = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0])  # 180° about z: the contact point moves to +x
    assert boxed.kinematic_feasibility(turned, *one(4, 1, corner, n))


def test_no_workspace_means_always_reachable(free):
    far = one(2, 0, np.array([1e3, -1e3, 5.0]), np.array([0.0, 0.0, 1.0]))
    assert free.kinematic_feasibility(IDENTITY, *far)
    assert free.kinematic_feasibility_many(IDENTITY, *(np.array([a]) for a in far)).tolist() == [True]


def test_batched_feasibility_matches_single_calls(boxed):
    rng = np.random.default_rng(5)
    points = rng.uniform(-0.8, 0.8, size=(300, 4, 3))
    normals = np.tile([0.0, 0.0, 1.0], (300, 4, 1))
    points[rng.random((300, 4)) < 0.5] = np.nan
    pose = np.array([0.05, 0.0, 0.0, 0.0, 0.0, math.sin(0.1), math.cos(0.1)])
    many = boxed.kinematic_feasibility_many(pose, points, normals)
    assert many.tolist() == [bool(boxed.kinematic_feasibility(pose, p, n)) for p, n in zip(points, normals)]
    assert 0 < many.sum() < len(many)


def test_sphere_centre_sits_outside_the_surface(free):
    pose = np.array([1.0, 2.0, 3.0, 0.0, math.sin(0.25), 0.0, math.cos(0.25)])  # 30° about y
    p, n = np.array([0.5, 0.1, -0.2]), np.array([-1.0, 0.0, 0.0])
    centre = free.fingertip_positions(pose, *one(2, 1, p, n))
    c, s = math.cos(0.5), math.sin(0.5)
    Ry = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    assert np.allclose(centre[1], Ry @ (p + 0.15 * np.array([1.0, 0, 0])) + pose[:3])
    assert np.isnan(centre[0]).all()


def test_points_in_workspace(boxed):
    pts = np.array([[-0.5, 0.0, 0.0], [0.5, 0.0, 0.0], [0.0, -0.5, 0.0], [-0.75, 0.625, 0.625]])
    assert boxed.points_in_workspace(IDENTITY, pts, 0).tolist() == [0, 3]
    assert boxed.points_in_workspace(IDENTITY, pts, 2).tolist() == [2]


def test_patch_and_point_contact_models():
    p, n = np.array([[0.0, 0.0, 1.0], [np.nan] * 3]), np.array([[0.0, 0.0, -1.0], [0.0] * 3])
    patch = make_robot(FreeSpheres(count=2, radius=0.2)).point_contacts(IDENTITY, p, n)
    assert patch[0].shape == (3, 3) and np.allclose(np.linalg.norm(patch[0] - p[0], axis=1), 0.2)
    assert np.allclose(patch[0][:, 2], 1.0)  # tangent plane of the top face
    point = make_robot(FreeSpheres(count=2, radius=0.2, patch_contact=False)).point_contacts(IDENTITY, p, n)
    assert np.array_equal(point[0], p[:1]) and point[2].tolist() == [0]


def test_collision_with_environment_and_object(free):
    scene = TableAndBox(table_z=0.0, half_extents=(1.0, 1.0, 1.0))
    side = one(2, 0, np.array([-1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]))
    assert free.collision_feasibility(ON_TABLE, *side, scene)  # touching the object is not a collision
    low = one(2, 0, np.array([-1.0, 0.0, -0.9]), np.array([1.0, 0.0, 0.0]))  # centre 0.1 above the table
    verdict = free.collision_feasibility(ON_TABLE, *low, scene)
    assert not verdict and verdict.reason == "finger 1: fingertip sphere collides with the environment"
    edge = one(2, 1, np.array([-0.95, 0.0, 1.0]), np.array([0.0, 0.0, -1.0]))  # top face, sphere over the edge
    assert free.collision_feasibility(ON_TABLE, *edge, scene)
    batch = np.stack((side[0], low[0])), np.stack((side[1], low[1]))
    scene.calls.clear()
    assert free.collision_feasibility_many(ON_TABLE, *batch, scene).tolist() == [True, False]
    assert scene.calls == [("spheres", 2, True)]


def test_ik_is_the_identity_within_the_grown_boxes():
    model = make_robot(FreeSpheres(count=4, radius=0.1, workspaces=INHAND_BOXES), metres_per_unit=0.01)
    lo, hi = model.joint_limits()
    assert np.allclose(lo[:3], [-0.0085, -0.00725, -0.00725]) and np.allclose(hi[:3], [-0.0015, 0.00725, 0.00725])
    tips = np.array([[[-0.005, 0.0, 0.0], [0.005, 0.0, 0.0], [0.0, -0.005, 0.0], [0.0, 0.005, 0.0]]])
    result = model.inverse_kinematics(tips)
    assert result.ok.all() and np.array_equal(result.joints, tips.reshape(1, -1))
    assert np.array_equal(model.forward_kinematics(result.joints), tips)
    bad = tips.copy()
    bad[0, 1, 0] = 0.01
    result = model.inverse_kinematics(np.concatenate((bad, np.full((1, 4, 3), np.nan))))
    assert result.ok.tolist() == [False, False]
    assert result.reasons[0].startswith("finger 2: joint finger2_x = 0.01 m outside")
    assert result.reasons[1] == "finger 1: no fingertip target"
    assert np.isfinite(result.joints).all()
    assert model.joint_names[:3] == ("finger1_x", "finger1_y", "finger1_z")


def test_relocation_backs_off_goes_straight_and_approaches(free):
    scene = TableAndBox(table_z=0.0, half_extents=(1.0, 1.0, 1.0))
    start = np.array([-1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])
    end = np.array([-1.0, 0.5, 0.5]), np.array([1.0, 0.0, 0.0])
    path = free.relocation_path(ON_TABLE, 0, start, end, scene)
    centres = [free.fingertip_positions(ON_TABLE, *one(2, 0, *c))[0] for c in (start, end)]
    assert np.allclose(path[0], centres[0]) and np.allclose(path[-1], centres[1])
    backed = centres[0] + [-0.3, 0.0, 0.0]  # backed off by 2·r, then straight to the approach point
    approach = centres[1] + [-0.3, 0.0, 0.0]
    k, m = (int(np.argmin(np.linalg.norm(path - q, axis=1))) for q in (backed, approach))
    assert np.allclose(path[k], backed) and np.allclose(path[m], approach) and 0 < k < m < len(path) - 1
    assert np.allclose(np.cross(path[k:m] - backed, approach - backed), 0.0)
    assert (np.linalg.norm(np.diff(path, axis=0), axis=1) <= 0.15 + 1e-9).all()
    assert not scene.spheres_collide(ON_TABLE, path, 0.147).any()


class UnderACeiling(TableAndBox):
    """TableAndBox with everything above ``ceiling_z`` solid too."""

    def __init__(self, ceiling_z: float, **kwargs):
        super().__init__(**kwargs)
        self.ceiling_z = ceiling_z

    def spheres_collide(self, object_pose, centres, radius, check_object=True):
        hit = super().spheres_collide(object_pose, centres, radius, check_object)
        return hit | (np.asarray(centres, dtype=float).reshape(-1, 3)[:, 2] + radius > self.ceiling_z)


class InASlot(TableAndBox):
    """TableAndBox between two walls, |x| ≥ ``walls_x`` up to ``top_z``."""

    def __init__(self, walls_x: float, top_z: float, **kw):
        super().__init__(**kw)
        self.walls_x, self.top_z = walls_x, top_z

    def spheres_collide(self, object_pose, centres, radius, check_object=True):
        hit = super().spheres_collide(object_pose, centres, radius, check_object)
        c = np.asarray(centres, dtype=float).reshape(-1, 3)
        return hit | ((np.abs(c[:, 0]) + radius > self.walls_x) & (c[:, 2] - radius < self.top_z))


LEFT = np.array([-1.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])
RIGHT = np.array([1.0, 0.0, 0.0]), np.array([-1.0, 0.0, 0.0])


def test_relocation_to_the_opposite_face_goes_over_the_top(free):
    # the straight line between the backed-off points cuts through the box
    scene = TableAndBox(table_z=0.0, half_extents=(1.0, 1.0, 1.0))
    path = free.relocation_path(ON_TABLE, 0, LEFT, RIGHT, scene)
    centres = [free.fingertip_positions(ON_TABLE, *one(2, 0, *c))[0] for c in (LEFT, RIGHT)]
    assert np.allclose(path[0], centres[0]) and np.allclose(path[-1], centres[1])
    assert path[:, 2].max() >= ON_TABLE[2] + math.sqrt(3.0) + 0.3 - 1e-9  # the bounding radius + 2·r above the centre
    assert (np.linalg.norm(np.diff(path, axis=0), axis=1) <= 0.15 + 1e-9).all()
    assert not scene.spheres_collide(ON_TABLE, path[1:], 0.147).any()


def test_relocation_with_no_clear_route_is_none(free):
    scene = UnderACeiling(ceiling_z=2.5, table_z=0.0, half_extents=(1.0, 1.0, 1.0))
    assert free.relocation_path(ON_TABLE, 0, LEFT, RIGHT, scene) is None


def test_release_and_arrival(free):
    scene = TableAndBox(table_z=0.0, half_extents=(1.0, 1.0, 1.0))
    top = np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, -1.0])
    release = free.relocation_path(ON_TABLE, 1, top, None, scene)
    assert np.allclose(release, [[0.0, 0.0, 2.15], [0.0, 0.0, 2.45]])
    arrival = free.relocation_path(ON_TABLE, 1, None, top, scene)
    assert np.allclose(arrival[0], [0.0, 0.0, 2.45]) and np.allclose(arrival[-1], [0.0, 0.0, 2.15])
    from_above = free.relocation_path(ON_TABLE, 1, None, top, scene, free_position=np.array([0.0, 0.0, 4.0]))
    assert np.allclose(from_above[0], [0.0, 0.0, 4.0]) and np.allclose(from_above[-1], [0.0, 0.0, 2.15])
    assert free.relocation_path(ON_TABLE, 1, None, None, scene).shape == (0, 3)


def test_make_robot_dispatch_and_unit_checks():
    assert make_robot(FreeSpheres(count=1, radius=0.2)).kind == "free_spheres"
    with pytest.raises(HidexError, match="scale"):
        make_robot(DDHand(hand_pose=IDENTITY), metres_per_unit=1.0)
    assert make_robot(DDHand(hand_pose=IDENTITY), metres_per_unit=0.01).metres_per_unit == 0.01


def test_centred_placement_is_the_reference_clearance_model():
    """Centred spheres sit on the contact point and ignore the object; outside ones sit r off the surface."""
    p = np.array([[0.5, 0.0, 0.0], [np.nan] * 3])
    n = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    outside = make_robot(FreeSpheres(count=2, radius=0.2)).fingertip_positions(IDENTITY, p, n)
    centred = make_robot(FreeSpheres(count=2, radius=0.2, placement="centred")).fingertip_positions(IDENTITY, p, n)
    np.testing.assert_allclose(outside[0], [0.7, 0.0, 0.0])
    np.testing.assert_allclose(centred[0], [0.5, 0.0, 0.0])


def test_centred_relocation_paths_start_and_end_on_the_contact_points():
    """A centred (clearance) sphere relocates from where it is, on the contact point, to the next
    one; it used to be routed to a point r outside, so in a slot narrower than 2r (peg_out_hole's
    0.6 for r = 0.36) every arrival collided with the wall."""
    robot = make_robot(FreeSpheres(count=2, radius=0.36, placement="centred"))
    scene = InASlot(walls_x=1.6, top_z=2.0, table_z=0.0, half_extents=(1.0, 1.0, 1.0))  # walls 0.6 off ±x
    path = robot.relocation_path(ON_TABLE, 0, LEFT, RIGHT, scene)
    assert path is not None
    np.testing.assert_allclose(path[0], [-1.0, 0.0, 1.0])
    np.testing.assert_allclose(path[-1], [1.0, 0.0, 1.0])
    assert not scene.spheres_collide(ON_TABLE, path[1:], 0.36 * 0.98, check_object=False).any()


def test_sphere_contacts_do_not_depend_on_the_pose_as_declared():
    robot = make_robot(FreeSpheres(count=1, radius=0.1))
    assert robot.contacts_depend_on_orientation is False
    p, n = np.array([[0.5, 0.1, 0.0]]), np.array([[-1.0, 0.0, 0.0]])
    turned = np.array([0.3, -0.2, 1.0, 0.2, 0.3, 0.1, 0.927])
    turned[3:] /= np.linalg.norm(turned[3:])
    a = robot.point_contacts(IDENTITY, p, n)
    b = robot.point_contacts(turned, p, n)
    for x, y in zip(a, b):
        np.testing.assert_allclose(x, y)
