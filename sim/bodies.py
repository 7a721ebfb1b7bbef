"""pybullet collision and visual shapes for the scenario's shapes, and their mass properties.

Everything is built in memory (``createCollisionShape`` / ``createVisualShape``), never from
pybullet_data files. Lengths arrive in scenario units and are scaled to metres here.
Curved and mesh shapes of a *moving* body collide as their convex hull (pybullet's rule for
dynamic meshes; no convex decomposition is run); static parts may be concave triangle meshes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from hidex.sim._pybullet import pb

from hidex.geometry.rotation import rot_to_quat
from hidex.geometry.shapes import Box, Cylinder, Shape

OBJECT_RGBA = (0.85, 0.25, 0.2, 1.0)
ENVIRONMENT_RGBA = ((0.78, 0.79, 0.82, 1.0), (0.45, 0.47, 0.52, 1.0))  # alternate parts: light, dark
ROBOT_RGBA = (0.2, 0.4, 0.85, 1.0)


def _mesh_arrays(shape: Shape, metres: float) -> tuple[list, list]:
    mesh = shape.mesh
    return (np.asarray(mesh.vertices) * metres).tolist(), np.asarray(mesh.faces).ravel().tolist()


def collision_shape(client: int, shape: Shape, metres: float, static: bool = False) -> int:
    """A collision shape id; ``static`` parts keep a concave mesh as triangles."""
    if isinstance(shape, Box):
        return pb.createCollisionShape(pb.GEOM_BOX, halfExtents=(shape.half_extents * metres).tolist(),
                                       physicsClientId=client)
    if isinstance(shape, Cylinder):
        return pb.createCollisionShape(pb.GEOM_CYLINDER, radius=shape.radius * metres,
                                       height=shape.height * metres, physicsClientId=client)
    vertices, indices = _mesh_arrays(shape, metres)
    if static:
        return pb.createCollisionShape(pb.GEOM_MESH, vertices=vertices, indices=indices,
                                       flags=pb.GEOM_FORCE_CONCAVE_TRIMESH, physicsClientId=client)
    return pb.createCollisionShape(pb.GEOM_MESH, vertices=vertices, physicsClientId=client)


def visual_shape(client: int, shape: Shape, metres: float, rgba: tuple[float, ...]) -> int:
    if isinstance(shape, Box):
        return pb.createVisualShape(pb.GEOM_BOX, halfExtents=(shape.half_extents * metres).tolist(),
                                    rgbaColor=rgba, physicsClientId=client)
    if isinstance(shape, Cylinder):
        return pb.createVisualShape(pb.GEOM_CYLINDER, radius=shape.radius * metres, length=shape.height * metres,
                                    rgbaColor=rgba, physicsClientId=client)
    vertices, indices = _mesh_arrays(shape, metres)
    return pb.createVisualShape(pb.GEOM_MESH, vertices=vertices, indices=indices, rgbaColor=rgba,
                                physicsClientId=client)


@dataclass(frozen=True)
class MassProperties:
    mass: float  # kg
    centre: np.ndarray  # (3,) body frame, metres
    inertia: np.ndarray  # (3,) principal moments, kg m²
    axes: np.ndarray  # (4,) quaternion of the principal axes in the body frame


def solid_mass_properties(shape: Shape, mass: float, metres: float, centre: np.ndarray) -> MassProperties:
    """Uniform-density inertia of ``shape`` with ``mass``, about ``centre`` (body frame, metres).

    The planner puts the weight at the point its wrench implies (the object origin for a pure
    force), so the centre of mass follows the scenario; the moments come from the solid.
    """
    mesh = shape.mesh
    tensor = np.asarray(mesh.moment_inertia, dtype=float) * (metres**2) * mass / mesh.mass
    if np.abs(tensor - np.diag(np.diag(tensor))).max() <= 1e-9 * np.abs(tensor).max():
        return MassProperties(mass, np.asarray(centre, dtype=float), np.diag(tensor).copy(), np.array([0, 0, 0, 1.0]))
    moments, vectors = np.linalg.eigh(tensor)
    if np.linalg.det(vectors) < 0:
        vectors[:, 0] = -vectors[:, 0]
    return MassProperties(mass, np.asarray(centre, dtype=float), moments, rot_to_quat(vectors))


def contact_forces(client: int, body: int, links: tuple[int, ...], other: int) -> list[list[float]]:
    """Per link of ``body``: the normal forces (N) of its contact points with body ``other``."""
    return [[cp[9] for cp in pb.getContactPoints(body, other, linkIndexA=link, physicsClientId=client)]
            for link in links]
