"""The contact set between the object and its environment at one pose."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from hidex.contact.frames import contact_jacobians, jacobian_normal_rows
from hidex.geometry.pose import rotate_vectors, transform_points


@dataclass(frozen=True)
class Contacts:
    """k object–environment contacts, all in the **object frame**.

    ``normals`` point from the environment into the object (the direction the
    environment pushes). ``distances`` are signed: positive when separated (a
    contact reported inside the touch band), negative when penetrating. ``parts``
    holds the index of the environment part each contact belongs to; contacts are
    ordered by part, then deterministically by position, so a contact's index is
    stable for a given configuration.
    """

    points: np.ndarray  # (k, 3)
    normals: np.ndarray  # (k, 3)
    distances: np.ndarray  # (k,)
    parts: np.ndarray  # (k,) int

    def __len__(self) -> int:
        return len(self.distances)

    @cached_property
    def jacobians(self) -> np.ndarray:
        """Contact Jacobians (k, 3, 6) (tangent x, tangent y, normal rows), computed once per contact set."""
        return contact_jacobians(self.points, self.normals)

    @cached_property
    def jacobian_normal_rows(self) -> np.ndarray:
        """The normal rows (k, 6) of ``jacobians`` (the same numbers), computed alone when those are not needed."""
        if "jacobians" in self.__dict__:
            return self.jacobians[:, 2]
        return jacobian_normal_rows(self.points, self.normals)

    @cached_property
    def frames(self) -> np.ndarray:
        """Contact frames (k, 3, 3): columns t1, t2, n in the object frame."""
        return np.transpose(self.jacobians[:, :, :3], (0, 2, 1))

    @cached_property
    def key(self) -> bytes:
        """Bytes identifying the contact geometry, for caches keyed by contact configuration."""
        return np.ascontiguousarray(self.points).tobytes() + np.ascontiguousarray(self.normals).tobytes()

    @staticmethod
    def empty() -> "Contacts":
        return Contacts(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0), np.zeros(0, dtype=int))

    def subset(self, index) -> "Contacts":
        index = np.asarray(index, dtype=int)
        return Contacts(self.points[index], self.normals[index], self.distances[index], self.parts[index])

    def in_world(self, pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World-frame points and normals at object ``pose``."""
        return transform_points(pose, self.points), rotate_vectors(pose, self.normals)

    def to_json(self, pose: np.ndarray | None = None) -> list[dict]:
        """The contact list of plan files and ``hidex-inspect --json``; world frame when ``pose`` is given."""
        points, normals = (self.points, self.normals) if pose is None else self.in_world(pose)
        return [
            {"point": [float(v) for v in p], "normal": [float(v) for v in n], "distance": float(d)}
            for p, n, d in zip(points, normals, self.distances)
        ]
