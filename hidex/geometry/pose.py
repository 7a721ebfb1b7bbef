"""SE(3) poses, twists and the planner's pose metric (docs/algorithm.md §2).

A pose is a 7-vector ``[x, y, z, qx, qy, qz, qw]`` (scalar last). A twist is
``[v; w]`` (linear first) in the body frame. These functions sit in the
planner's innermost loops, so they are written against small numpy arrays and
plain floats rather than through ``scipy.spatial.transform`` (≈10 µs per call).
"""

from __future__ import annotations

import math

import numpy as np

from hidex.geometry.rotation import (
    quat_conj,
    quat_mul,
    quat_normalize,
    quat_to_axis_angle,
    quat_to_rot,
    rot_to_quat,
)

ROTATION_SMALL = 1e-7  # below this |w| the exponential is a pure translation
ANGLE_EPS = 1e-6  # angle(q1, q2) snaps to 0 or pi inside this band (reference: 0.999999)


def as_pose(x) -> np.ndarray:
    """A float copy of ``x`` as a pose with a unit quaternion."""
    p = np.array(x, dtype=float).reshape(7)
    p[3:] = quat_normalize(p[3:])
    return p


def identity_pose() -> np.ndarray:
    return np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])


def pose_to_matrix(x: np.ndarray) -> np.ndarray:
    """4x4 homogeneous matrix of pose ``x`` (quaternion normalised first)."""
    T = np.eye(4)
    T[:3, :3] = quat_to_rot(quat_normalize(np.asarray(x[3:7], dtype=float)))
    T[:3, 3] = x[:3]
    return T


def matrix_to_pose(T: np.ndarray) -> np.ndarray:
    out = np.empty(7)
    out[:3] = T[:3, 3]
    out[3:] = rot_to_quat(T[:3, :3])
    return out


def compose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Pose of ``T(a) @ T(b)``."""
    out = np.empty(7)
    out[:3] = a[:3] + quat_to_rot(a[3:]) @ b[:3]
    out[3:] = quat_normalize(quat_mul(a[3:], b[3:]))
    return out


def inverse(a: np.ndarray) -> np.ndarray:
    out = np.empty(7)
    qc = quat_conj(a[3:])
    out[:3] = -(quat_to_rot(qc) @ a[:3])
    out[3:] = qc
    return out


def transform_points(x: np.ndarray, points: np.ndarray) -> np.ndarray:
    """World coordinates of object-frame ``points`` (N,3) at pose ``x``."""
    return np.asarray(points) @ quat_to_rot(x[3:]).T + x[:3]


def rotate_vectors(x: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    return np.asarray(vectors) @ quat_to_rot(x[3:]).T


def inverse_transform_points(x: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Object-frame coordinates of world ``points`` (N,3) for the object at ``x``."""
    return (np.asarray(points) - x[:3]) @ quat_to_rot(x[3:])


def relative_twist(x: np.ndarray, x_goal: np.ndarray) -> np.ndarray:
    """The reference's "special twist" Δ(x, x_goal) (docs/algorithm.md §2.1).

    ``[t_b; θ a]`` where ``T_b = T(x)^-1 T(x_goal)``, ``t_b`` its translation and
    ``(θ, a)`` its axis-angle. Not the SE(3) logarithm: the integrator only uses it
    as a direction and iterates, and reproducing the reference paths needs this form.
    """
    R = quat_to_rot(x[3:])
    t_b = R.T @ (np.asarray(x_goal[:3], dtype=float) - x[:3])
    q_b = quat_mul(quat_conj(x[3:]), x_goal[3:])
    axis, angle = quat_to_axis_angle(q_b)
    out = np.empty(6)
    out[:3] = t_b
    out[3:] = axis * angle
    return out


def _rotate(q: tuple[float, float, float, float], v: tuple[float, float, float]) -> tuple[float, float, float]:
    """q v q* for plain floats: v + 2w (u × v) + 2 u × (u × v), u the vector part of q."""
    x, y, z, w = q
    vx, vy, vz = v
    cx, cy, cz = y * vz - z * vy, z * vx - x * vz, x * vy - y * vx
    return (
        vx + 2.0 * (w * cx + y * cz - z * cy),
        vy + 2.0 * (w * cy + z * cx - x * cz),
        vz + 2.0 * (w * cz + x * cy - y * cx),
    )


def _twist_exp_floats(xi) -> tuple[tuple[float, float, float], tuple[float, float, float, float]]:
    vx, vy, vz, wx, wy, wz = (float(c) for c in xi)
    theta = math.sqrt(wx * wx + wy * wy + wz * wz)
    if theta < ROTATION_SMALL:
        return (vx, vy, vz), (0.0, 0.0, 0.0, 1.0)
    ax, ay, az = wx / theta, wy / theta, wz / theta
    ux, uy, uz = vx / theta, vy / theta, vz / theta
    s = math.sin(0.5 * theta)
    q = (ax * s, ay * s, az * s, math.cos(0.5 * theta))
    c = (ay * uz - az * uy, az * ux - ax * uz, ax * uy - ay * ux)  # axis × u
    rc = _rotate(q, c)
    along = (ax * ux + ay * uy + az * uz) * theta
    return (c[0] - rc[0] + ax * along, c[1] - rc[1] + ay * along, c[2] - rc[2] + az * along), q


def twist_exp(xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Screw-motion exponential of body twist ``xi``: (translation, unit quaternion).

    t = (I - R)(ω̂ × v/θ) + ω̂ ω̂ᵀ v (the standard SE(3) exponential); plain floats, since it
    runs once per integration step.
    """
    t, q = _twist_exp_floats(xi)
    return np.array(t), np.array(q)


def integrate_twist(x: np.ndarray, xi: np.ndarray) -> np.ndarray:
    """``pose(T(x) · exp(xi))``: one body-frame integration step."""
    t, (bx, by, bz, bw) = _twist_exp_floats(xi)
    px, py, pz, ax, ay, az, aw = (float(c) for c in x)
    n = math.sqrt(ax * ax + ay * ay + az * az + aw * aw)
    ax, ay, az, aw = ax / n, ay / n, az / n, aw / n
    dx, dy, dz = _rotate((ax, ay, az, aw), t)
    qx = aw * bx + ax * bw + ay * bz - az * by
    qy = aw * by - ax * bz + ay * bw + az * bx
    qz = aw * bz + ax * by - ay * bx + az * bw
    qw = aw * bw - ax * bx - ay * by - az * bz
    m = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    return np.array([px + dx, py + dy, pz + dz, qx / m, qy / m, qz / m, qw / m])


def rotation_angle(q1: np.ndarray, q2: np.ndarray) -> float:
    """Angle in [0, π] between two orientations; q and -q are the same."""
    d = float(q1[0] * q2[0] + q1[1] * q2[1] + q1[2] * q2[2] + q1[3] * q2[3])
    n = float(q1 @ q1) * float(q2 @ q2)
    c = 2.0 * d * d / n - 1.0
    if c > 1.0 - ANGLE_EPS:
        return 0.0
    if c < -1.0 + ANGLE_EPS:
        return math.pi
    return math.acos(c)


class PoseMetric:
    """The weighted distance d = (L·w_t)‖Δp‖ + w_a·θ (docs/algorithm.md §2.3)."""

    __slots__ = ("translation_weight", "rotation_weight")

    def __init__(self, characteristic_length: float, w_translation: float, w_rotation: float):
        self.translation_weight = float(characteristic_length) * float(w_translation)
        self.rotation_weight = float(w_rotation)

    def __call__(self, a: np.ndarray, b: np.ndarray) -> float:
        dp = a[:3] - b[:3]
        return self.translation_weight * math.sqrt(float(dp @ dp)) + self.rotation_weight * rotation_angle(
            a[3:], b[3:]
        )

    def to_many(self, a: np.ndarray, poses: np.ndarray) -> np.ndarray:
        """Distances from ``a`` to each row of ``poses`` (N,7), vectorised."""
        poses = np.asarray(poses, dtype=float).reshape(-1, 7)
        dp = np.linalg.norm(poses[:, :3] - a[:3], axis=1)
        q = poses[:, 3:]
        dots = q @ a[3:]
        c = 2.0 * dots * dots / (np.einsum("ij,ij->i", q, q) * float(a[3:] @ a[3:])) - 1.0
        ang = np.arccos(np.clip(c, -1.0, 1.0))
        ang = np.where(c > 1.0 - ANGLE_EPS, 0.0, np.where(c < -1.0 + ANGLE_EPS, math.pi, ang))
        return self.translation_weight * dp + self.rotation_weight * ang


def slerp(q1: np.ndarray, q2: np.ndarray, fraction: float) -> np.ndarray:
    """Shortest-arc spherical interpolation from q1 (fraction 0) to q2 (fraction 1)."""
    q1 = quat_normalize(q1)
    q2 = quat_normalize(q2)
    d = float(q1 @ q2)
    if d < 0.0:
        q2 = -q2
        d = -d
    if d > 0.9995:
        return quat_normalize(q1 + fraction * (q2 - q1))
    theta = math.acos(min(1.0, d))
    s = math.sin(theta)
    return (math.sin((1.0 - fraction) * theta) / s) * q1 + (math.sin(fraction * theta) / s) * q2


def steer(
    x_near: np.ndarray, x_rand: np.ndarray, max_translation: float, max_rotation: float
) -> np.ndarray:
    """Move from ``x_near`` toward ``x_rand`` by at most the given step (docs/algorithm.md §2.4)."""
    out = np.empty(7)
    dp = x_rand[:3] - x_near[:3]
    dist = math.sqrt(float(dp @ dp))
    out[:3] = x_near[:3] + dp * (max_translation / dist) if dist > max_translation else x_rand[:3]
    angle = rotation_angle(x_near[3:], x_rand[3:])
    out[3:] = (
        slerp(x_near[3:], x_rand[3:], max_rotation / angle) if angle > max_rotation else x_rand[3:]
    )
    out[3:] = quat_normalize(out[3:])
    return out


def limit_step(xi: np.ndarray, h: float, characteristic_length: float) -> np.ndarray:
    """Scale a twist so its weighted norm ‖[L v; w]‖ is at most ``h`` (docs/algorithm.md §2.5)."""
    L = characteristic_length
    weighted = np.concatenate((L * xi[:3], xi[3:]))
    norm = float(np.linalg.norm(weighted))
    if norm <= h:
        return xi
    weighted *= h / norm
    w_scaled = float(np.linalg.norm(weighted[3:]))
    w_orig = float(np.linalg.norm(xi[3:]))
    if w_scaled > 1e-4 and w_orig > 1e-4:
        return xi * (w_scaled / w_orig)
    return weighted / L


def skew(p: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])


def adjoint(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Ad(T) for T = (R, p), acting on [v; w] twists."""
    A = np.zeros((6, 6))
    A[:3, :3] = R
    A[:3, 3:] = skew(p) @ R
    A[3:, 3:] = R
    return A


def world_wrench_in_object(x: np.ndarray, wrench: np.ndarray) -> np.ndarray:
    """External world wrench [f; τ] expressed in the object frame (rotation only, §6.1)."""
    R = quat_to_rot(x[3:])
    return np.concatenate((R.T @ wrench[:3], R.T @ wrench[3:]))
