"""Unit quaternions ``[qx, qy, qz, qw]`` and rotation matrices, for small hot-path arrays."""

from __future__ import annotations

import math

import numpy as np


def quat_normalize(q) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    n = math.sqrt(float(q @ q))
    if n == 0.0 or not math.isfinite(n):
        raise ValueError(f"quaternion {list(q)} has no direction (norm {n})")
    return q / n


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ]
    )


def quat_conj(q: np.ndarray) -> np.ndarray:
    return np.array([-q[0], -q[1], -q[2], q[3]])


def quat_to_rot(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a unit quaternion (plain-float arithmetic: the same bits as numpy scalars,
    without their per-operation cost)."""
    x, y, z, w = q.tolist() if isinstance(q, np.ndarray) else (float(v) for v in q)
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    return np.array(
        [
            [1.0 - 2.0 * (yy + zz), 2.0 * (xy - wz), 2.0 * (xz + wy)],
            [2.0 * (xy + wz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - wx)],
            [2.0 * (xz - wy), 2.0 * (yz + wx), 1.0 - 2.0 * (xx + yy)],
        ]
    )


def quats_to_rots(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (N,3,3) of quaternions (N,4), vectorised."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    x, y, z, w = q.T
    out = np.empty((len(q), 3, 3))
    out[:, 0, 0] = 1 - 2 * (y * y + z * z)
    out[:, 0, 1] = 2 * (x * y - w * z)
    out[:, 0, 2] = 2 * (x * z + w * y)
    out[:, 1, 0] = 2 * (x * y + w * z)
    out[:, 1, 1] = 1 - 2 * (x * x + z * z)
    out[:, 1, 2] = 2 * (y * z - w * x)
    out[:, 2, 0] = 2 * (x * z - w * y)
    out[:, 2, 1] = 2 * (y * z + w * x)
    out[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return out


def rot_to_quat(R: np.ndarray) -> np.ndarray:
    """Unit quaternion of a rotation matrix (Shepperd's method), w kept ≥ 0."""
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    if tr > 0.0:
        s = math.sqrt(tr + 1.0) * 2.0
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s]
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2]) * 2.0
        q = [0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s, (R[2, 1] - R[1, 2]) / s]
    elif R[1, 1] > R[2, 2]:
        s = math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2]) * 2.0
        q = [(R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s, (R[0, 2] - R[2, 0]) / s]
    else:
        s = math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1]) * 2.0
        q = [(R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s, (R[1, 0] - R[0, 1]) / s]
    q = np.array(q)
    if q[3] < 0.0:
        q = -q
    return q / math.sqrt(float(q @ q))


def axis_angle_to_quat(axis: np.ndarray, angle: float) -> np.ndarray:
    s = math.sin(0.5 * angle)
    return np.array([axis[0] * s, axis[1] * s, axis[2] * s, math.cos(0.5 * angle)])


def quat_to_axis_angle(q: np.ndarray) -> tuple[np.ndarray, float]:
    """(unit axis, angle in [0, π]) of a quaternion; the axis is +z for no rotation."""
    q = np.asarray(q, dtype=float)
    if q[3] < 0.0:
        q = -q
    s = math.sqrt(float(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]))
    if s < 1e-12:
        return np.array([0.0, 0.0, 1.0]), 0.0
    angle = 2.0 * math.atan2(s, q[3])
    return q[:3] / s, angle


def rotation_to_align_z(n: np.ndarray) -> np.ndarray:
    """The minimal rotation taking +z onto unit vector ``n`` (contact frames, docs/algorithm.md §4.1)."""
    n = np.asarray(n, dtype=float)
    n = n / math.sqrt(float(n @ n))
    axis = np.array([-n[1], n[0], 0.0])  # e3 × n
    s = math.sqrt(float(axis @ axis))
    if s < 1e-6:
        return np.eye(3) if n[2] > 0 else np.diag([-1.0, 1.0, -1.0])
    axis /= s
    angle = math.acos(max(-1.0, min(1.0, float(n[2]))))
    return quat_to_rot(axis_angle_to_quat(axis, angle))
