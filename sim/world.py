"""A pybullet world built from a scenario: the object, the environment, gravity and friction.

Units (one system, SI inside pybullet):
- lengths: scenario units × ``Scenario.metres_per_unit`` (cm → 0.01 m; a unitless scenario is
  taken as metres);
- forces: the scenario's ``weight`` wrench is in **newtons**, so the object's mass is
  |f| / 9.81 kg and gravity points along f. For the shipped robot tasks that gives plausible
  objects (the DDHand's 3.4 × 3.4 × 1 cm plate of weight 0.1 N weighs 10 g, 0.88 g/cm³; the
  delta array's 9 × 9 × 3 cm block of weight 1 N weighs 102 g), and the plan's contact forces,
  solved against that weight, are in newtons too. ``peg_in_hole_side``'s weight along +x is a
  world whose gravity points along +x: the whole rig is turned on its side.
- The scenario's 6 × 6 ``inertia`` is the quasidynamic model's placeholder (the same unit-cube
  numbers in every task), so the simulated object gets the inertia of its own solid of uniform
  density instead, centred where the weight wrench puts the centre of mass.

Friction: pybullet multiplies the two bodies' coefficients, so the object carries 1 and each
other body its scenario coefficient (environment parts μ_env, fingertips μ_robot).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from hidex.sim._pybullet import pb

from hidex.scenario.model import Scenario
from hidex.sim.bodies import ENVIRONMENT_RGBA, OBJECT_RGBA, collision_shape, solid_mass_properties, visual_shape

STANDARD_GRAVITY = 9.81  # m/s²


@dataclass(frozen=True)
class PhysicsSettings:
    """Solver settings; the timestep is set by the robot's control rate (and sub-steps)."""

    solver_iterations: int = 60
    contact_breaking_threshold_m: float = 0.002  # the default 2 cm is a whole object here
    contact_erp: float = 0.2
    friction_erp: float = 0.2


def gravity_and_centre(weight: np.ndarray, metres: float) -> tuple[np.ndarray, float, np.ndarray]:
    """Gravity vector (m/s²), mass (kg) and centre of mass (object frame, metres) from the weight wrench.

    The torque part places the centre on the line of action: τ = c × f gives c = f × τ / |f|².
    """
    f, tau = np.asarray(weight[:3], dtype=float), np.asarray(weight[3:], dtype=float)
    magnitude = float(np.linalg.norm(f))
    if magnitude == 0.0:
        return np.zeros(3), 0.01, np.zeros(3)  # no weight: a light object in zero gravity
    centre = np.cross(f, tau) / magnitude**2 * metres
    return f / magnitude * STANDARD_GRAVITY, magnitude / STANDARD_GRAVITY, centre


class World:
    """One pybullet DIRECT client holding the scene of ``scenario``; the robot is added by its builder."""

    def __init__(self, scenario: Scenario, timestep_s: float, settings: PhysicsSettings = PhysicsSettings()):
        self.scenario = scenario
        self.metres = float(scenario.metres_per_unit)
        self.timestep = float(timestep_s)
        self.client = c = pb.connect(pb.DIRECT)
        pb.setPhysicsEngineParameter(
            fixedTimeStep=self.timestep, numSolverIterations=settings.solver_iterations,
            contactBreakingThreshold=settings.contact_breaking_threshold_m, erp=settings.contact_erp,
            contactERP=settings.contact_erp, frictionERP=settings.friction_erp, enableConeFriction=1,
            deterministicOverlappingPairs=1, physicsClientId=c)
        self.gravity, mass, centre = gravity_and_centre(scenario.object.weight, self.metres)
        pb.setGravity(*self.gravity.tolist(), physicsClientId=c)
        self.environment = tuple(self._environment_part(part, ENVIRONMENT_RGBA[i % 2])
                                 for i, part in enumerate(scenario.environment))
        self.object = self._object(mass, centre)
        self.set_object_pose(scenario.start)
        self.steps = 0

    def _environment_part(self, part, rgba: tuple[float, ...]) -> int:
        c, m = self.client, self.metres
        body = pb.createMultiBody(
            baseMass=0.0, baseCollisionShapeIndex=collision_shape(c, part.shape, m, static=True),
            baseVisualShapeIndex=visual_shape(c, part.shape, m, rgba),
            basePosition=(np.asarray(part.pose[:3]) * m).tolist(), baseOrientation=list(part.pose[3:]),
            physicsClientId=c)
        pb.changeDynamics(body, -1, lateralFriction=self.scenario.friction.environment, restitution=0.0,
                          physicsClientId=c)
        return body

    def _object(self, mass: float, centre: np.ndarray) -> int:
        c, m, shape = self.client, self.metres, self.scenario.object.shape
        props = solid_mass_properties(shape, mass, m, centre)
        start = self.scenario.start
        body = pb.createMultiBody(
            baseMass=props.mass, baseCollisionShapeIndex=collision_shape(c, shape, m),
            baseVisualShapeIndex=visual_shape(c, shape, m, OBJECT_RGBA),
            basePosition=(np.asarray(start[:3]) * m).tolist(), baseOrientation=list(start[3:]),
            baseInertialFramePosition=props.centre.tolist(), baseInertialFrameOrientation=props.axes.tolist(),
            physicsClientId=c)
        self._inertial = (props.centre.tolist(), props.axes.tolist())
        self._inertial_inverse = pb.invertTransform(*self._inertial, physicsClientId=c)
        pb.changeDynamics(body, -1, lateralFriction=1.0, spinningFriction=0.0, rollingFriction=0.0,
                          restitution=0.0, localInertiaDiagonal=props.inertia.tolist(), linearDamping=0.0,
                          angularDamping=0.0, physicsClientId=c)
        return body

    # ---------------------------------------------------------------- state
    def object_pose(self) -> np.ndarray:
        """The object's pose (7,), scenario units: its shape frame (pybullet reports the inertial frame)."""
        c = self.client
        position, orientation = pb.getBasePositionAndOrientation(self.object, physicsClientId=c)
        origin, rotation = pb.multiplyTransforms(position, orientation, *self._inertial_inverse, physicsClientId=c)
        return np.concatenate((np.asarray(origin) / self.metres, rotation))

    def set_object_pose(self, pose: np.ndarray) -> None:
        """Place the object at ``pose`` (scenario units), at rest."""
        c = self.client
        pose = np.asarray(pose, dtype=float)
        position, orientation = pb.multiplyTransforms((pose[:3] * self.metres).tolist(), pose[3:].tolist(),
                                                      *self._inertial, physicsClientId=c)
        pb.resetBasePositionAndOrientation(self.object, position, orientation, physicsClientId=c)
        pb.resetBaseVelocity(self.object, [0, 0, 0], [0, 0, 0], physicsClientId=c)

    def step(self) -> None:
        pb.stepSimulation(physicsClientId=self.client)
        self.steps += 1

    @property
    def time_s(self) -> float:
        return self.steps * self.timestep

    def close(self) -> None:
        if self.client >= 0 and pb.isConnected(self.client):
            pb.disconnect(self.client)
        self.client = -1

    def __enter__(self) -> "World":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

