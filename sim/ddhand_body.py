"""The DDHand in pybullet: two planar 2-link fingers with rod fingertips, from a ``DDHandModel``.

Each finger is a chain in its own base frame (finger 2's turned π about the hand z, the
mirrored frame of ``hidex.robots.ddhand_kinematics``), all joints about the base frame's −y,
so a positive angle turns +x toward +z:

    base ─A─ proximal link (l1) ─B─ distal link (l2) ─C─ fingertip bracket with the rod

pybullet's joint A is θ1, B the elbow θ2 − θ1, C = −θ2: C models the linkage that keeps the
fingertip's orientation fixed in the hand, which the planner's constant end offsets (dx, dz)
imply. The rod (radius r_tip, length L_rod, along the hand y) has its **axis on the driven
point**, the linkage end point E shifted by (dx, −dz): the reference IK reaches the raw contact
point with these offsets, so a rigid rod touches where the planner put the contact only up
to its radius (see docs/simulation.md). Only the rods collide, as in the planner's model;
links and the hand body are drawn.

The motors drive the absolute angles θ1, θ2 (both sit at the base): a PD servo per motor
with a torque limit, τ = kp (θ* − θ) + kd (θ̇* − θ̇), mapped to pybullet's relative joints as
Q_A = τ1 + τ2, Q_B = τ2 (virtual work). Links are light (the servo compensates their
weight); their inertia is the rotor's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from hidex.sim._pybullet import pb

from hidex.robots.ddhand import DDHandModel
from hidex.sim.bodies import ROBOT_RGBA, contact_forces
from hidex.sim.world import World

ROD_RGBA = (0.15, 0.15, 0.18, 1.0)
LINK_WIDTH = 0.008  # m, in the finger plane (the reference's joint-limit widths are 8–9 mm)
LINK_THICKNESS = 0.006  # m, along the hand y
Y_TO_Z = (-math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5))  # rotation taking a shape's z axis onto y


@dataclass(frozen=True)
class ServoGains:
    """Joint position servo of one motor (rad, N·m). Defaults: a direct-drive gimbal motor class.

    Assumptions for a real rig, set together (docs/simulation.md: servo, grip and tracking
    bound): 5 N·m/rad makes the fingertip ≈ 1500–2000 N/m stiff, so the ≤ 0.5 N of a grip
    costs ≈ 0.01 rad of tracking; the host's 0.05 rad bound is then ≈ 0.25 N·m (≈ 3.5 N at
    the fingertip, a collision) and the 0.5 N·m limit still pushes back past it.
    """

    stiffness: float = 5.0  # N·m/rad
    damping_ratio: float = 1.0
    torque_limit: float = 0.5  # N·m
    rotor_inertia: float = 1e-5  # kg m², about the motor axis
    link_mass: float = 0.002  # kg per link: light, the servo carries the rest
    linkage_torque_limit: float = 2.0  # N·m the fingertip orientation linkage (joint C) can hold
    rod_radius: float | None = None  # m, the rod's radius in the physics (default: the model's r_tip)
    # The rod's collision body: n > 0, a chain of n spheres (stiffness × depth × the fraction of the
    # rod on the face: the grip's force model, so a held finger presses what it is commanded, as a
    # rig's does); 0, pybullet's cylinder (1–4 contact points by pose: it presses up to 2.7× its
    # command; docs/simulation.md, Grip accuracy)
    rod_spheres: int = 9
    contact_stiffness: float = 300.0  # N/m of the rod's compliant cover: per contact point (cylinder), the whole rod (spheres)
    contact_damping: float = 1.0  # N·s/m, likewise


class DDHandBody:
    """The simulated hand; wire joints are [θ1_f1, θ2_f1, θ1_f2, θ2_f2] (the model's joint vector)."""

    joint_count = 4
    actuators = 4

    def __init__(self, world: World, model: DDHandModel, friction: float, gains: ServoGains = ServoGains()):
        self.world, self.model, self.gains = world, model, gains
        self.client = c = world.client
        g = model.geometry
        hand = np.asarray(model.spec.hand_pose, dtype=float)
        origin = (hand[:3] / model.scale).tolist()
        self.rod_radius = g.tip_radius if gains.rod_radius is None else gains.rod_radius
        if gains.rod_spheres > 0:
            rod = self._sphere_chain(gains.rod_spheres)
        else:
            rod = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=self.rod_radius, height=g.rod_length,
                                          collisionFramePosition=[g.end_offset_x, 0.0, -g.end_offset_z],
                                          collisionFrameOrientation=Y_TO_Z, physicsClientId=c)
        links = dict(masses=[], collisions=[], visuals=[], positions=[], orientations=[], parents=[])
        for finger in range(2):
            base_x = (-1.0 if finger == 0 else 1.0) * g.half_spacing
            turn = [0.0, 0.0, 0.0, 1.0] if finger == 0 else [0.0, 0.0, 1.0, 0.0]
            first = len(links["masses"])
            for k, (position, orientation, collision, visual) in enumerate((
                ([base_x, 0.0, 0.0], turn, -1, self._bar(g.proximal)),
                ([g.proximal, 0.0, 0.0], [0, 0, 0, 1], -1, self._bar(g.distal)),
                ([g.distal, 0.0, 0.0], [0, 0, 0, 1], rod, self._fingertip_visual()),
            )):
                links["masses"].append(gains.link_mass)
                links["collisions"].append(collision)
                links["visuals"].append(visual)
                links["positions"].append(position)
                links["orientations"].append(orientation)
                links["parents"].append(0 if k == 0 else first + k)  # pybullet: 0 = base, i + 1 = link i
        n = len(links["masses"])
        self.body = pb.createMultiBody(
            baseMass=0.0, baseCollisionShapeIndex=-1,
            baseVisualShapeIndex=pb.createVisualShape(pb.GEOM_BOX, halfExtents=[0.1, 0.03, 0.015],
                                                      visualFramePosition=[0, 0, 0.02], rgbaColor=ROBOT_RGBA,
                                                      physicsClientId=c),
            basePosition=origin, baseOrientation=hand[3:].tolist(),
            linkMasses=links["masses"], linkCollisionShapeIndices=links["collisions"],
            linkVisualShapeIndices=links["visuals"], linkPositions=links["positions"],
            linkOrientations=links["orientations"], linkInertialFramePositions=[[0, 0, 0]] * n,
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * n, linkParentIndices=links["parents"],
            linkJointTypes=[pb.JOINT_REVOLUTE] * n, linkJointAxis=[[0, -1, 0]] * n, physicsClientId=c)
        self.rods = (2, 5)
        self.joints = list(range(n))
        inertia = [gains.rotor_inertia] * 3
        for j in self.joints:
            pb.changeDynamics(self.body, j, localInertiaDiagonal=inertia, linearDamping=0.0, angularDamping=0.0,
                              jointDamping=0.0, physicsClientId=c)
            pb.setJointMotorControl2(self.body, j, pb.VELOCITY_CONTROL, force=0.0, physicsClientId=c)
        # C: the linkage that keeps the fingertip's orientation, a rigid (constraint) motor
        # No rolling friction: a face turning about a rod's axis rolls freely on the line contact
        # (pybullet's isotropic rolling friction, r_tip·μ·N, held a tipping cube back by a torque
        # of the order of its weight's); the line's contact points resist the other rotations.
        patch = g.tip_radius * friction
        per_sphere = 1.0 / max(gains.rod_spheres, 1)  # pybullet's stiffness is per contact point: one per sphere
        for link in self.rods:
            pb.changeDynamics(self.body, link, lateralFriction=friction, spinningFriction=patch,
                              rollingFriction=0.0, restitution=0.0,
                              contactStiffness=gains.contact_stiffness * per_sphere,
                              contactDamping=gains.contact_damping * per_sphere, physicsClientId=c)
        k = gains.stiffness
        self._kp = float(k)
        self._kd = 2.0 * gains.damping_ratio * math.sqrt(k * gains.rotor_inertia)
        self._motors, self._linkages = [0, 1, 3, 4], [2, 5]
        self._linkage_limit = [gains.linkage_torque_limit] * 2
        self._target = np.zeros(4)
        self._target_velocity = np.zeros(4)
        self._state: tuple[list[float], list[float]] | None = None

    def _sphere_chain(self, spheres: int) -> int:
        """The rod as ``spheres`` spheres of its radius along its axis, spanning its length.

        pybullet applies a contact's stiffness per manifold point, and its cylinder–box manifold has
        1 to 4 points by the pose alone, so a cylinder rod pressed the same depth into a face gave
        1–4× the force (measured on the saved DDHand plans: 0.86–3.15× the commanded grip). A
        sphere gives exactly one point, so a chain gives a cover whose force is its stiffness ×
        depth × the fraction of its length on the face. In the finger plane each sphere's section
        is the rod's circle; along the axis the surface dips between spheres by
        r − √(r² − (s/2)²) (0.27 mm at 9 spheres of 2 mm on 20 mm).
        """
        g, r = self.model.geometry, self.rod_radius
        along = np.linspace(-0.5 * g.rod_length + r, 0.5 * g.rod_length - r, spheres) if spheres > 1 else [0.0]
        return pb.createCollisionShapeArray(
            shapeTypes=[pb.GEOM_SPHERE] * spheres, radii=[r] * spheres,
            collisionFramePositions=[[g.end_offset_x, float(y), -g.end_offset_z] for y in along],
            physicsClientId=self.client)

    def _bar(self, length: float) -> int:
        return pb.createVisualShape(pb.GEOM_BOX, halfExtents=[0.5 * length, 0.5 * LINK_THICKNESS, 0.5 * LINK_WIDTH],
                                    visualFramePosition=[0.5 * length, 0, 0], rgbaColor=ROBOT_RGBA,
                                    physicsClientId=self.client)

    def _fingertip_visual(self) -> int:
        g = self.model.geometry
        bracket = math.hypot(g.end_offset_x, g.end_offset_z)
        angle = math.atan2(-g.end_offset_z, g.end_offset_x)  # from E down to the rod, in the finger plane
        bar = pb.getQuaternionFromEuler([0.0, -angle, 0.0])
        mid = [0.5 * g.end_offset_x, 0.0, -0.5 * g.end_offset_z]
        return pb.createVisualShapeArray(
            shapeTypes=[pb.GEOM_BOX, pb.GEOM_CYLINDER],
            halfExtents=[[0.5 * bracket, 0.5 * LINK_THICKNESS, 0.5 * LINK_WIDTH * 0.6], [0, 0, 0]],
            radii=[0.0, self.rod_radius], lengths=[0.0, g.rod_length],
            rgbaColors=[list(ROBOT_RGBA), list(ROD_RGBA)],
            visualFramePositions=[mid, [g.end_offset_x, 0.0, -g.end_offset_z]],
            visualFrameOrientations=[list(bar), list(Y_TO_Z)], physicsClientId=self.client)

    # ---------------------------------------------------------------- joints
    @staticmethod
    def _pybullet_angles(joints: np.ndarray) -> np.ndarray:
        t = np.asarray(joints, dtype=float)
        return np.array([t[0], t[1] - t[0], -t[1], t[2], t[3] - t[2], -t[3]])

    def reset(self, joints: np.ndarray) -> None:
        """Place the fingers at wire joints ``joints``, at rest."""
        for j, angle in zip(self.joints, self._pybullet_angles(joints)):
            pb.resetJointState(self.body, j, float(angle), 0.0, physicsClientId=self.client)
        self._target = np.asarray(joints, dtype=float).copy()
        self._target_velocity = np.zeros(4)
        self._state = None

    @staticmethod
    def actuator_targets(joints: np.ndarray, previous: np.ndarray) -> np.ndarray:
        """The motors are the wire joints."""
        return np.asarray(joints, dtype=float)

    @staticmethod
    def to_joints(states: np.ndarray) -> np.ndarray:
        return np.asarray(states, dtype=float)

    def command(self, target: np.ndarray, velocity: np.ndarray) -> None:
        self._target, self._target_velocity = target, velocity

    def _read(self) -> tuple[list[float], list[float]]:
        if self._state is None:
            states = pb.getJointStates(self.body, self.joints, physicsClientId=self.client)
            self._state = ([s[0] for s in states], [s[1] for s in states])
        return self._state

    def apply(self) -> None:
        """Servo torques for the next physics step; the orientation linkage (joint C) is a stiff motor.

        Plain floats, not numpy: this runs once per 12 kHz tick, where numpy's per-call overhead on
        four numbers cost more than the arithmetic (the same IEEE operations, so the same torques)."""
        q, qd = self._read()
        theta = (q[0], q[0] + q[1], q[3], q[3] + q[4])
        omega = (qd[0], qd[0] + qd[1], qd[3], qd[3] + qd[4])
        kp, kd, limit = self._kp, self._kd, self.gains.torque_limit
        tau = [min(max(kp * (t - a) + kd * (v - w), -limit), limit)
               for t, a, v, w in zip(self._target.tolist(), theta, self._target_velocity.tolist(), omega)]
        c = self.client
        pb.setJointMotorControlArray(self.body, self._motors, pb.TORQUE_CONTROL,
                                     forces=[tau[0] + tau[1], tau[1], tau[2] + tau[3], tau[3]], physicsClientId=c)
        pb.setJointMotorControlArray(self.body, self._linkages, pb.POSITION_CONTROL,
                                     targetPositions=[-theta[1], -theta[3]], forces=self._linkage_limit,
                                     physicsClientId=c)
        self._state = None

    def state(self) -> np.ndarray:
        """Measured motor angles (4,): the wire joints."""
        q, _ = self._read()
        return np.array([q[0], q[0] + q[1], q[3], q[3] + q[4]])

    def touching(self, other: int, min_force: float = 0.0) -> list[bool]:
        """Per finger: does it press on body ``other`` with more than ``min_force`` (N)?"""
        per_link = contact_forces(self.client, self.body, self.rods, other)
        return [any(f > min_force for f in forces) for forces in per_link]

    def normal_forces(self, other: int) -> np.ndarray:
        """Per finger: the total normal force (N) it presses on body ``other`` with."""
        return np.array([sum(forces) for forces in contact_forces(self.client, self.body, self.rods, other)])