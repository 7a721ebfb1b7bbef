"""Poses, rotations, the pose metric and shapes (docs/algorithm.md §2)."""

from hidex.geometry.pose import (
    PoseMetric,
    adjoint,
    as_pose,
    compose,
    identity_pose,
    integrate_twist,
    inverse,
    inverse_transform_points,
    limit_step,
    matrix_to_pose,
    pose_to_matrix,
    relative_twist,
    rotate_vectors,
    rotation_angle,
    skew,
    slerp,
    steer,
    transform_points,
    twist_exp,
    world_wrench_in_object,
)
from hidex.geometry.rotation import quat_mul, quat_normalize, quat_to_rot, rot_to_quat
from hidex.geometry.shapes import Box, Cylinder, Ellipsoid, Mesh, Shape

__all__ = [
    "Box", "Cylinder", "Ellipsoid", "Mesh", "PoseMetric", "Shape", "adjoint", "as_pose", "compose",
    "identity_pose", "integrate_twist", "inverse", "inverse_transform_points", "limit_step",
    "matrix_to_pose", "pose_to_matrix", "quat_mul", "quat_normalize", "quat_to_rot", "relative_twist",
    "rot_to_quat", "rotate_vectors", "rotation_angle", "skew", "slerp", "steer", "transform_points",
    "twist_exp", "world_wrench_in_object",
]
