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
from hidex.sim._pybullet import pb

from hidex.robots.base import RobotModel
from hidex.sim.bodies import ROBOT_RGBA, contact_forces
from hidex.sim.world import World


@dataclass(frozen=True)
class TipServo:
    """Cartesian position servo of one fingertip (N/m, N).

    Assumptions for a real rig (docs/simulation.md): the geared L12 actuators hardly back-drive,
    so the fingertip's stiffness is the compliant legs', taken as 2000 N/m; in series with the
    1000 N/m cover a held fingertip is ≈ 660 N/m stiff (the default ``Grip.stiffness``), and the
    host's 2 mm tracking bound is ≈ 4 N, well under the 10 N force limit.
    """

    stiffness: float = 2000.0
    damping_ratio: float = 1.0
    force_limit: float = 10.0
    mass: float = 0.01  # kg moved by each axis (light: the servo carries the rest)
    contact_stiffness: float = 1000.0  # N/m of the fingertip's compliant cover
    contact_damping: float = 2.0  # N·s/m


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
                              rollingFriction=patch_radius, restitution=0.0, contactStiffness=servo.contact_stiffness,
                              contactDamping=servo.contact_damping, physicsClientId=c)
        moved = np.tile([3.0, 2.0, 1.0], n) * carriage  # each axis carries the links after it
        self._kp = servo.stiffness
        self._kd = 2.0 * servo.damping_ratio * np.sqrt(servo.stiffness * moved)
        self.actuators = 3 * n
        self._centre_target = np.zeros(3 * n)
        self._centre_velocity = np.zeros(3 * n)
        self._state: tuple[np.ndarray, np.ndarray] | None = None

    # ---------------------------------------------------------------- wire joints ↔ centres
    def actuator_targets(self, joints: np.ndarray, previous: np.ndarray) -> np.ndarray:
        """Centre targets (n, 3F) for wire-joint rows (n, J), batched; a robot whose forward
        kinematics fail keeps its previous centre."""
        joints = np.asarray(joints, dtype=float)
        tips = self.model.forward_kinematics(joints).reshape(len(joints), -1)
        out = np.empty_like(tips)
        last = np.asarray(previous, dtype=float)
        for i, row in enumerate(tips):
            last = np.where(np.isfinite(row), row, last)
            out[i] = last
        return out

    def to_joints(self, states: np.ndarray) -> np.ndarray:
        """Wire joints (n, J) of measured centres (n, 3F): the model's inverse kinematics."""
        states = np.asarray(states, dtype=float)
        return self.model.inverse_kinematics(states.reshape(len(states), self.count, 3)).joints

    def reset(self, joints: np.ndarray) -> None:
        centres = self.actuator_targets(np.asarray(joints, dtype=float)[None], self._centre_target)[0]
        for j, x in zip(self.joints, centres):
            pb.resetJointState(self.body, j, float(x), 0.0, physicsClientId=self.client)
        self._centre_target = centres
        self._centre_velocity = np.zeros_like(centres)
        self._state = None

    def command(self, target: np.ndarray, velocity: np.ndarray) -> None:
        """Centre target and its velocity (actuator space) for the coming physics steps."""
        self._centre_target, self._centre_velocity = target, velocity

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

    def state(self) -> np.ndarray:
        """Measured centres (3F,)."""
        return self._read()[0]

    def touching(self, other: int, min_force: float = 0.0) -> list[bool]:
        """Per finger: does it press on body ``other`` with more than ``min_force`` (N)?"""
        per_link = contact_forces(self.client, self.body, self.tips, other)
        return [any(f > min_force for f in forces) for forces in per_link]

    def normal_forces(self, other: int) -> np.ndarray:
        """Per finger: the total normal force (N) it presses on body ``other`` with."""
        return np.array([sum(forces) for forces in contact_forces(self.client, self.body, self.tips, other)])


def fingertip_radius_and_patch(model: RobotModel) -> tuple[float, bool]:
    """Sphere radius (scenario units) and patch flag of a sphere-fingertip model."""
    spec = model.spec
    radius = getattr(spec, "finger_radius", None) or getattr(spec, "radius")
    return float(radius), bool(spec.patch_contact)

