"""The typed scenario model every part of HiDex reads (one object, a fixed environment, a robot).

The loaders (``hidex.scenario.loader`` for our YAML format, ``hidex.scenario.reference``
for reference-style task folders) build these; nothing downstream parses YAML. Arrays are
numpy, lengths are in the scenario's own unit (``Scenario.units``), angles in radians
unless a field name says degrees.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from hidex.geometry.shapes import Shape
from hidex.units import METRES_PER_UNIT  # noqa: F401 (the one table; imported from here too)

Dynamics = Literal["quasistatic", "quasidynamic", "force_closure", "none"]
Units = Literal["unitless", "m", "cm", "mm"]


@dataclass(frozen=True)
class SurfacePoints:
    """Candidate robot-contact points on the object, object frame, inward unit normals."""

    points: np.ndarray  # (N, 3)
    normals: np.ndarray  # (N, 3)

    def __len__(self) -> int:
        return len(self.points)


@dataclass(frozen=True)
class ObjectSpec:
    shape: Shape
    surface: SurfacePoints
    weight: np.ndarray  # (6,) world-frame wrench [f; τ] acting at the object origin
    inertia: np.ndarray  # (6, 6) over [v; w]; used by the quasidynamic model


@dataclass(frozen=True)
class EnvironmentPart:
    name: str
    shape: Shape
    pose: np.ndarray  # (7,) world pose of the part's frame


@dataclass(frozen=True)
class Friction:
    environment: float  # μ_env, object ↔ environment
    robot: float  # μ_mnp, object ↔ fingertips


@dataclass(frozen=True)
class FreeSpheres:
    """Free sphere fingertips (docs/robots.md)."""

    count: int
    radius: float
    patch_contact: bool = True
    # Per finger an optional world-frame box [xmin, xmax, ymin, ymax, zmin, zmax]; None = unbounded.
    workspaces: tuple[np.ndarray | None, ...] = ()
    # "outside": a physical sphere tangent to the surface (centre = p + r·outward normal), collided with
    # the environment and the object. "centred": the reference's clearance model, a sphere of radius r
    # centred on the contact point, collided with the environment only (reference task folders).
    placement: Literal["outside", "centred"] = "outside"
    kind: str = field(default="free_spheres", init=False)

    @property
    def finger_count(self) -> int:
        return self.count


@dataclass(frozen=True)
class DDHand:
    """The 2-finger direct-drive hand (docs/robots.md). Locations are object-frame offsets at the start pose."""

    hand_pose: np.ndarray  # (7,) world pose of the hand frame
    finger_type: Literal["horizontal", "vertical"] = "horizontal"
    scale: float = 100.0  # scenario length units per metre
    relocation_distance: float = 0.8  # lift-off distance for relocations, scenario units
    calibration_location: np.ndarray | None = None  # (3,)
    default_locations: np.ndarray | None = None  # (2, 3)
    kind: str = field(default="ddhand", init=False)

    @property
    def finger_count(self) -> int:
        return 2


@dataclass(frozen=True)
class DeltaArray:
    """An array of linear delta robots, one fingertip each (docs/robots.md, Delta array)."""

    locations: np.ndarray  # (N, 3) world position of the bottom centre of each workspace cylinder
    finger_radius: float
    workspace_radius: float
    workspace_height: float
    patch_contact: bool = True
    kind: str = field(default="delta_array", init=False)

    @property
    def finger_count(self) -> int:
        return len(self.locations)


RobotSpec = FreeSpheres | DDHand | DeltaArray


@dataclass(frozen=True)
class InitialContact:
    """A finger's contact at the start: object-frame point and inward normal."""

    point: np.ndarray
    normal: np.ndarray


@dataclass(frozen=True)
class Goal:
    pose: np.ndarray  # (7,)
    tolerance: float  # reached when the pose metric to ``pose`` is ≤ tolerance
    # Optional auxiliary reference fingertip locations (object frame, one per finger or None), paper eq. 7.
    fingertips: tuple[np.ndarray | None, ...] | None = None


@dataclass(frozen=True)
class SamplingOptions:
    position_lower: np.ndarray  # (3,)
    position_upper: np.ndarray  # (3,)
    so3: bool = True
    axis: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))


@dataclass(frozen=True)
class RRTOptions:
    sampling: SamplingOptions
    max_samples: int = 100
    goal_bias: float = 0.8
    extend_translation: float = 1.0
    extend_rotation_deg: float = 30.0
    weight_translation: float = 1.0
    weight_rotation: float = 1.0
    search_with_manipulator_config: bool = False


@dataclass(frozen=True)
class MCTSOptions:
    max_time: float = 5.0  # the reference's improvement budget in seconds (``reference_improve_by_time``)
    improve_rollouts: int = 8  # Level-1 rollouts that improve a found solution (reproducible, unlike seconds)
    max_rollouts: int = 200  # Level-1 rollouts before a first solution: the search's work budget
    l1_first_iterations: int = 10
    l1_iterations: int = 1
    l2_first_iterations: int = 10
    l2_iterations: int = 1
    final_l2_first_iterations: int = 20
    final_l2_iterations: int = 5


@dataclass(frozen=True)
class PlannerOptions:
    """Every planner option of the reference, with its default (docs/scenario-format.md, Planner)."""

    rrt: RRTOptions
    mcts: MCTSOptions = field(default_factory=MCTSOptions)
    characteristic_length: float = 1.0
    refine_enabled: bool = False
    refine_distance: float = 0.1
    transition_pruning: bool = False
    grasp_measure_length: float = -1.0  # ≤ 0 disables the grasp-centroid feature
    max_finger_force: float = 0.0  # the most normal force one robot finger may apply (every force check); ≤ 0: unbounded
    friction_margin: float = 1.0  # fraction of μ a sticking contact may use in the planner's checks; 1: the reference
    edge_clearance: float = 0.0  # fingertip radii a contact keeps inside its face's edges (box objects); 0: the reference
    sliding_friction: Literal["quadrant", "coulomb"] = "quadrant"  # sliding friction in the checks; quadrant: the reference
    level_1_reward: str = "CMGLevel1Reward"
    level_2_reward: str = "CMGLevel2Reward"
    level_2_sampler: Literal["env", "inhand"] = "env"
    seed: int = 0


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    units: Units
    object: ObjectSpec
    environment: tuple[EnvironmentPart, ...]
    friction: Friction
    dynamics: Dynamics
    robot: RobotSpec
    start: np.ndarray  # (7,)
    goal: Goal
    planner: PlannerOptions
    initial_contacts: tuple[InitialContact | None, ...] | None = None
    source: Path | None = None  # the file or folder it was loaded from
    content_hash: str = ""  # sha256 over the scenario's files, ties plans to scenarios

    @property
    def metres_per_unit(self) -> float:
        return METRES_PER_UNIT[self.units]
