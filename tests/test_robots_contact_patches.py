"""Patch contact point sets: radius, tangent plane, spacing, and the shared minimal-rotation frame."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from hidex.geometry.rotation import rotation_to_align_z
from hidex.robots.contact_patches import expand_contacts, patch_points, tangent_frames

unit = st.tuples(*(st.floats(-1, 1),) * 3).map(np.array).filter(lambda v: np.linalg.norm(v) > 1e-3)


@settings(max_examples=200, deadline=None)
@given(unit)
def test_tangent_frames_match_rotation_to_align_z(v):
    n = v / np.linalg.norm(v)
    t1, t2 = tangent_frames(n[None])
    R = rotation_to_align_z(n)  # both snap to a fixed frame within 1e-6 of ±z, hence the 2e-6
    assert np.allclose(t1[0], R[:, 0], atol=2e-6)
    assert np.allclose(t2[0], R[:, 1], atol=2e-6)
    frame = np.stack((t1[0], t2[0], n), axis=1)
    assert np.allclose(frame.T @ frame, np.eye(3), atol=2e-6)


def test_antipodal_normal_is_the_180_degree_turn_about_y():
    t1, t2 = tangent_frames(np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]]))
    assert np.allclose(t1, [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    assert np.allclose(t2, [[0.0, 1.0, 0.0], [0.0, 1.0, 0.0]])


@settings(max_examples=100, deadline=None)
@given(unit, st.floats(0.01, 2.0))
def test_patch_points_lie_on_the_tangent_circle_120_degrees_apart(v, radius):
    n = v / np.linalg.norm(v)
    p = np.array([0.3, -0.2, 0.7])
    pts = patch_points(p[None], n[None], radius)
    offsets = pts - p
    assert pts.shape == (3, 3)
    assert np.allclose(np.linalg.norm(offsets, axis=1), radius, rtol=1e-12)
    assert np.allclose(offsets @ n, 0.0, atol=2e-6 * radius)  # exact but for the ±z snap
    cosines = [offsets[i] @ offsets[(i + 1) % 3] / radius**2 for i in range(3)]
    assert np.allclose(cosines, -0.5, atol=1e-12)
    # the first point lies along the frame's x axis (0°), as the reference orders them
    assert np.allclose(offsets[0], radius * tangent_frames(n[None])[0][0])


def test_expand_contacts_point_and_patch_models():
    p = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    n = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]])
    pts, nrm, fingers = expand_contacts(p, n, np.array([0, 2]), None)
    assert np.array_equal(pts, p) and np.array_equal(nrm, n) and fingers.tolist() == [0, 2]
    pts, nrm, fingers = expand_contacts(p, n, np.array([0, 2]), 0.1)
    assert pts.shape == (6, 3) and fingers.tolist() == [0, 0, 0, 2, 2, 2]
    assert np.array_equal(nrm[:3], np.repeat(n[:1], 3, axis=0))
