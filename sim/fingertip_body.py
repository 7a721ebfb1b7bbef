"""Sphere fingertips in pybullet on prismatic x–y–z joints: the delta array and free spheres.

A delta robot is a parallel mechanism whose platform stays parallel to its base, so its
fingertip is a point moving in its workspace; simulating the three carriages and six
compliant legs as a closed chain would need pybullet's soft loop constraints, which drift
and cost far more than the point they move. So each fingertip is a sphere on three
prismatic joints (world x, y, z of its centre), and the wire joints are mapped through the
**true** robot model's kinematics: carriage targets → forward kinematics → centre target;
measured centre → inverse kinematics → carriage feedback. For free spheres the kinematics
are the identity. A position servo per axis (PD with a force limit) drives each joint.
Fingertips collide with the object and the environment.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as pb

from hidex.robots.base import RobotModel
from hidex.sim.bodies import ROBOT_RGBA
from hidex.sim.world import World


@dataclass(frozen=True)
class TipServo:
    """Cartesian position servo of one fingertip (N/m, N)."""

    stiffness: float = 300.0
    damping_ratio: float = 1.0
    force_limit: float = 10.0
    mass: float = 0.01  # kg moved by each axis (light: the servo carries the rest)


class FingertipBody:
    """Sphere fingertips of ``model`` (delta array or free spheres); wire joints are the model's joints."""

    def __init__(self, world: World, model: RobotModel, radius: float, friction: float, patch: bool,
                 servo: TipServo = TipServo()):
        self.world, self.model, self.servo = world, model, servo
        self.client = c = world.client
        self.count = n = model.finger_count
        self.joint_count = len(model.joint_names)
        r = radius * world.metres
        sphere = pb.createCollisionShape(pb.GEOM_SPHERE, radius=r, physicsClientId=c)
        look = pb.createVisualShape(pb.GEOM_SPHERE, radius=r, rgbaColor=ROBOT_RGBA, physicsClientId=c)
        carriage = servo.mass / 3.0
        masses, collisions, visuals, parents, axes = [], [], [], [], []
        for i in range(n):
            for k, axis in enumerate(np.eye(3)):
                masses.append(carriage)
                collisions.append(sphere if k == 2 else -1)
                visuals.append(look if k == 2 else -1)
                parents.append(0 if k == 0 else 3 * i + k)
                axes.append(axis.tolist())
        m = len(masses)
        self.body = pb.createMultiBody(
            baseMass=0.0, basePosition=[0, 0, 0], linkMasses=masses, linkCollisionShapeIndices=collisions,
            linkVisualShapeIndices=visuals, linkPositions=[[0, 0, 0]] * m, linkOrientations=[[0, 0, 0, 1]] * m,
            linkInertialFramePositions=[[0, 0, 0]] * m, linkInertialFrameOrientations=[[0, 0, 0, 1]] * m,
            linkParentIndices=parents, linkJointTypes=[pb.JOINT_PRISMATIC] * m, linkJointAxis=axes,
            physicsClientId=c)
        self.tips = tuple(3 * i + 2 for i in range(n))
        self.joints = list(range(m))
        for j in self.joints:
            pb.changeDynamics(self.body, j, localInertiaDiagonal=[1e-6] * 3, linearDamping=0.0, angularDamping=0.0,
                              jointDamping=0.0, physicsClientId=c)
            pb.setJointMotorControl2(self.body, j, pb.VELOCITY_CONTROL, force=0.0, physicsClientId=c)
        patch_radius = r * friction if patch else 0.0
        for link in self.tips:
            pb.changeDynamics(self.body, link, lateralFriction=friction, spinningFriction=patch_radius,
                              rollingFriction=patch_radius, restitution=0.0, physicsClientId=c)
        moved = np.tile([3.0, 2.0, 1.0], n) * carriage  # each axis carries the links after it
        self._kp = servo.stiffness
        self._kd = 2.0 * servo.damping_ratio * np.sqrt(servo.stiffness * moved)
        self._centre_target = np.zeros(3 * n)
        self._centre_velocity = np.zeros(3 * n)
        self._state: tuple[np.ndarray, np.ndarray] | None = None

    # ---------------------------------------------------------------- wire joints ↔ centres
    def centres(self, joints: np.ndarray, fallback: np.ndarray) -> np.ndarray:
        """World sphere centres (3n,) for wire joints; a robot whose kinematics fail keeps ``fallback``."""
        tips = self.model.forward_kinematics(np.asarray(joints, dtype=float)[None])[0].reshape(-1)
        return np.where(np.isfinite(tips), tips, fallback)

    def reset(self, joints: np.ndarray) -> None:
        centres = self.centres(joints, self._centre_target)
        for j, x in zip(self.joints, centres):
            pb.resetJointState(self.body, j, float(x), 0.0, physicsClientId=self.client)
        self._centre_target = centres
        self._centre_velocity = np.zeros_like(centres)
        self._state = None

    def command(self, targets: np.ndarray, velocities: np.ndarray) -> None:
        """Targets and target velocities in wire joints; velocities are mapped by finite differences."""
        centre = self.centres(targets, self._centre_target)
        ahead = self.centres(np.asarray(targets) + 1e-3 * np.asarray(velocities), centre)
        self._centre_target, self._centre_velocity = centre, (ahead - centre) / 1e-3

    def _read(self) -> tuple[np.ndarray, np.ndarray]:
        if self._state is None:
            states = pb.getJointStates(self.body, self.joints, physicsClientId=self.client)
            self._state = (np.array([s[0] for s in states]), np.array([s[1] for s in states]))
        return self._state

    def apply(self) -> None:
        x, v = self._read()
        force = self._kp * (self._centre_target - x) + self._kd * (self._centre_velocity - v)
        force = force.reshape(-1, 3)
        norm = np.linalg.norm(force, axis=1, keepdims=True)
        force *= np.minimum(1.0, self.servo.force_limit / np.maximum(norm, 1e-12))
        pb.setJointMotorControlArray(self.body, self.joints, pb.TORQUE_CONTROL, forces=force.ravel().tolist(),
                                     physicsClientId=self.client)
        self._state = None

    def positions(self) -> np.ndarray:
        """Measured wire joints: the model's IK of the measured centres."""
        x, _ = self._read()
        result = self.model.inverse_kinematics(x.reshape(1, self.count, 3))
        return result.joints[0]

    def touching(self, other: int) -> list[bool]:
        return [bool(pb.getContactPoints(self.body, other, linkIndexA=link, physicsClientId=self.client))
                for link in self.tips]


def fingertip_radius_and_patch(model: RobotModel) -> tuple[float, bool]:
    """Sphere radius (scenario units) and patch flag of a sphere-fingertip model."""
    spec = model.spec
    radius = getattr(spec, "finger_radius", None) or getattr(spec, "radius")
    return float(radius), bool(spec.patch_contact)

