"""Reference-style task folders (``setup.yaml`` + assets) → the same ``Scenario`` model.

Semantics: docs/tasks.md, Reference task folders. Where we differ from the reference, on purpose:

* ``maximum_surface_contact_points`` keeps a seeded uniform random subset (numpy, seed 0,
  file order kept); the reference erases random entries one at a time with C ``rand()``
  and never removes the last point.
* ``contact_file: "none"`` samples the shape's surface area-uniformly (seed 0); the
  reference draws random mesh vertices with their vertex normals.
* A contact-file point off a primitive's surface (peg_out_hole's ninth, 2 above the top face)
  moves onto it, its normal kept; the reference uses such a point as it is.
* ``free_sphere_robot.radius`` is the reference's clearance sphere centred on the contact point
  (``placement="centred"``), collided with the environment only, and its relocations start and
  end on the contact points.
* ``initial_contact_locations`` are appended as candidates (finger 1 first; the reference
  appends them in reverse) *and* kept as ``Scenario.initial_contacts`` (bug B14 dropped them).
* No ``environment`` means no environment (the reference adds a dummy box far away).
* ``random_seed`` < 0 (clock seeding) becomes our default seed 0: runs are deterministic.
* Unknown keys are errors, not silently ignored; environment parts are not capped at 20.
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from hidex.errors import ScenarioError
from hidex.files import unreadable_reason
from hidex.geometry.pose import identity_pose
from hidex.geometry.shapes import Box, Cylinder, Ellipsoid, Mesh, Shape
from hidex.scenario import assemble, options
from hidex.scenario.checks import check_scenario
from hidex.scenario.fields import Field, LoadContext, check_sections, sections_from_leaves
from hidex.scenario.model import (
    DDHand,
    DeltaArray,
    EnvironmentPart,
    FreeSpheres,
    Friction,
    Goal,
    InitialContact,
    ObjectSpec,
    RobotSpec,
    Scenario,
    SurfacePoints,
)
from hidex.scenario.surface import ON_SURFACE
from hidex.scenario.yamldoc import Origin, apply_overrides, read_mapping

SETUP_FILE = "setup.yaml"
SUBSET_SEED = 0
SURFACE_PROJECTION_STEPS = 8  # closest-point steps onto a primitive (a box or cylinder needs one)

# Our option name (model.PlannerOptions, dotted) → the reference key path.
OPTION_KEYS = {
    "seed": "random_seed",
    "characteristic_length": "characteristic_length",
    "refine_enabled": "refine_object_trajectory.enabled",
    "refine_distance": "refine_object_trajectory.distance",
    "transition_pruning": "transition_pruning",
    "grasp_measure_length": "grasp_measure_charac_length",
    "level_1_reward": "level_1_reward",
    "level_2_reward": "level_2_reward",
    "level_2_sampler": "action_probability_L2",
    "rrt.max_samples": "rrt_options.max_samples",
    "rrt.goal_bias": "rrt_options.goal_biased_prob",
    "rrt.extend_translation": "rrt_options.extend_epsilon.translation",
    "rrt.extend_rotation_deg": "rrt_options.extend_epsilon.rotation_degree",
    "rrt.weight_translation": "rrt_options.weight.translation",
    "rrt.weight_rotation": "rrt_options.weight.rotation",
    "rrt.search_with_manipulator_config": "rrt_options.search_with_manipulator_config",
    "rrt.sampling.position_lower": "rrt_options.sample.position_lower_bound",
    "rrt.sampling.position_upper": "rrt_options.sample.position_upper_bound",
    "rrt.sampling.so3": "rrt_options.sample.rotation.SO3_enabled",
    "rrt.sampling.axis": "rrt_options.sample.rotation.axis",
    "mcts.max_time": "mcts_options.max_time",
    "mcts.l1_first_iterations": "mcts_options.l1_1st_max_iterations",
    "mcts.l1_iterations": "mcts_options.l1_max_iterations",
    "mcts.l2_first_iterations": "mcts_options.l2_1st_max_iterations",
    "mcts.l2_iterations": "mcts_options.l2_max_iterations",
    "mcts.final_l2_first_iterations": "mcts_options.final_l2_1st_max_iterations",
    "mcts.final_l2_iterations": "mcts_options.final_l2_max_iterations",
}
# Our top-level field → the reference key (for overrides and for errors of whole-scenario checks).
FIELD_KEYS = {
    "start": "object_start_pose",
    "goal.pose": "object_goal_pose",
    "goal.tolerance": "rrt_options.goal_thr",
    "friction.robot": "robot_object_friction_coefficient",
    "friction.environment": "environment_object_friction_coefficient",
    "dynamics": "task_dynamics",
    **{f"planner.{ours}": theirs for ours, theirs in OPTION_KEYS.items()},
}
OBJECT_KINDS = ("box_object", "cylinder_object", "ellipsoid_object", "mesh_object")
ROBOT_KINDS = ("free_sphere_robot", "delta_array", "fixed_ddhand")
TOP_KEYS = (
    *OBJECT_KINDS, *ROBOT_KINDS, "maximum_surface_contact_points", "environment", "characteristic_length",
    "robot_object_friction_coefficient", "environment_object_friction_coefficient", "task_dynamics",
    "object_weight", "object_inertia", "object_start_pose", "object_goal_pose", "visualize_option",
)
SURFACE_KEYS = ("contact_file", "negate_contact_normal", "disabled_normal_directions")
OBJECT_KEYS = {
    "box_object": ("shape", *SURFACE_KEYS),
    "cylinder_object": ("radius", "height", *SURFACE_KEYS),
    "ellipsoid_object": ("semi_axis", *SURFACE_KEYS),
    "mesh_object": ("mesh_file", "scale", *SURFACE_KEYS),
}
ENVIRONMENT_PART = re.compile(r"^(block|ellipsoid|cylinder)_([1-9][0-9]*)$")
ENVIRONMENT_KEYS = {"block": ("dimension", "location"), "ellipsoid": ("dimension", "location"),
                    "cylinder": ("radius", "height", "location")}  # fmt: skip
DYNAMICS = ("quasistatic", "quasidynamic", "force_closure", "none")


def load_folder(folder: Path, assets: Path | None = None, overrides: Mapping[str, Any] | None = None) -> Scenario:
    """Load a reference task folder; errors name ``<folder>/setup.yaml`` and the reference key."""
    path = folder / SETUP_FILE
    label = str(path)
    try:
        names = os.listdir(folder)
    except OSError as exc:
        raise ScenarioError(str(folder), "", f"cannot read the folder ({unreadable_reason(exc)})") from None
    if SETUP_FILE not in names:
        raise ScenarioError(str(folder), "", f"not a task folder: no {SETUP_FILE} in it")
    ctx = LoadContext(assets)
    doc = read_mapping(path, label, ctx.read)
    if overrides:
        doc = apply_overrides(doc, _reference_overrides(overrides), Origin("overrides", folder))
    root = Field(doc, "", label, folder, ctx)
    scenario = build(root, name=folder.name)
    scenario = replace(scenario, source=folder, content_hash=ctx.content_hash())
    check_scenario(scenario, label, FIELD_KEYS)
    return scenario


def _reference_overrides(overrides: Mapping[str, Any]) -> dict[str, Any]:
    """Our dotted field names translated to the reference keys they set."""
    out = {}
    for key, value in overrides.items():
        if key not in FIELD_KEYS:
            raise ScenarioError("overrides", key, "cannot be set on a reference task folder; settable: "
                                + ", ".join(sorted(FIELD_KEYS)))  # fmt: skip
        out[FIELD_KEYS[key]] = value
    return out


def build(root: Field, name: str) -> Scenario:
    check_sections(root, sections_from_leaves([*TOP_KEYS, *OPTION_KEYS.values(), "rrt_options.goal_thr"]))
    robot_kind, robot_field = root.one_of(ROBOT_KINDS)
    robot, initial = _ROBOTS[robot_kind](robot_field)
    obj = object_spec(root)
    obj = replace(obj, surface=assemble.with_initial_contacts(obj.surface, initial))
    tolerance = root.require("rrt_options").require("goal_thr").number(gt=0)
    return Scenario(
        name=name,
        description=f"reference task folder {name}",
        units="unitless" if robot_kind == "free_sphere_robot" else "cm",
        object=obj,
        environment=environment(root.get("environment")),
        friction=Friction(
            environment=root.require("environment_object_friction_coefficient").number(ge=0),
            robot=root.require("robot_object_friction_coefficient").number(ge=0),
        ),
        dynamics=root.require("task_dynamics").string(DYNAMICS),
        robot=robot,
        start=root.require("object_start_pose").pose(),
        goal=Goal(root.require("object_goal_pose").pose(), tolerance),
        planner=options.build(_ReferenceOptions(root)),
        initial_contacts=initial,
    )


# ---- object ------------------------------------------------------------------------------------


def object_spec(root: Field) -> ObjectSpec:
    kind, spec = root.one_of(OBJECT_KINDS)
    spec.check_keys(OBJECT_KEYS[kind])
    body = _shape(kind, spec)
    weight = root.require("object_weight").vector(6)
    inertia_field = root.require("object_inertia")
    inertia = assemble.inertia_matrix(inertia_field, inertia_field.vector(36).reshape(6, 6))
    return ObjectSpec(body, surface_points(root, spec, body), weight, inertia)


def _shape(kind: str, spec: Field) -> Shape:
    if kind == "box_object":
        return Box(tuple(spec.require("shape").lengths(3)))
    if kind == "cylinder_object":
        return Cylinder(spec.require("radius").length(), spec.require("height").length())
    if kind == "ellipsoid_object":
        return Ellipsoid(tuple(spec.require("semi_axis").lengths(3)))
    return assemble.mesh_shape(spec.require("mesh_file"), spec.require("scale").number(gt=0))


def surface_points(root: Field, spec: Field, body: Shape) -> SurfacePoints:
    """The contact file scaled by the shape (unit-shape convention), filtered and capped."""
    limit = root.get("maximum_surface_contact_points")
    max_count = None if limit is None else limit.integer(ge=1, le=assemble.MAX_SURFACE_POINTS)
    disabled = assemble.directions(spec.get("disabled_normal_directions"))
    file = spec.require("contact_file")
    if file.string() == "none":
        if max_count is None:
            raise ScenarioError(root.file, "maximum_surface_contact_points", "needed to sample a contact_file 'none'")
        return assemble.sampled_points(file, body, max_count, disabled, SUBSET_SEED)
    negate = spec.get("negate_contact_normal")
    return onto_surface(assemble.filtered_points(
        file,
        assemble.points_table(file, skip_malformed=True),
        shape=body,
        unit_shape=True,
        flip_normals=False if negate is None else negate.boolean(),
        disabled=disabled,
        max_count=max_count,
        seed=SUBSET_SEED,
    ), body)


def onto_surface(points: SurfacePoints, body: Shape) -> SurfacePoints:
    """Points of a primitive's contact file moved onto its surface where they lie off it (normals kept).

    The reference takes a file point as the contact point wherever it lies (peg_out_hole's
    ninth point, (0, 0, 1) on the unit cube, is 2 above the peg's top face once scaled); a
    finger of ours touches the surface. The point moves to the nearest surface point — for
    that one, along its normal, to the top face's centre, so the normal force acts on the same
    line. Mesh files are moved onto the mesh by ``assemble.filtered_points`` already.
    """
    if isinstance(body, Mesh) or len(points) == 0:
        return points
    from hidex.scene.bodies import make_body

    sdf = make_body(body).signed_distance
    moved = points.points.copy()
    for _ in range(SURFACE_PROJECTION_STEPS):
        distance, gradient = sdf(moved)
        off = np.abs(distance) > ON_SURFACE * body.bounding_radius()
        if not off.any():
            break
        moved[off] -= distance[off, None] * gradient[off]
    if np.array_equal(moved, points.points):
        return points
    return SurfacePoints(moved, points.normals)


# ---- environment -------------------------------------------------------------------------------


def environment(spec: Field | None) -> tuple[EnvironmentPart, ...]:
    """``block_k``, ``ellipsoid_k``, ``cylinder_k`` parts, ordered by k then kind as the reference does."""
    if spec is None:
        return ()
    found = []
    for key in spec.mapping():
        match = ENVIRONMENT_PART.match(key)
        if match is None:
            raise spec.require(key).error("unknown environment part; use block_<k>, ellipsoid_<k> or cylinder_<k>")
        found.append((int(match.group(2)), ("block", "ellipsoid", "cylinder").index(match.group(1)), key))
    parts = []
    for _, _, key in sorted(found):
        part = spec.require(key)
        kind = key.rsplit("_", 1)[0]
        part.check_keys(ENVIRONMENT_KEYS[kind])
        if kind == "cylinder":
            body: Shape = Cylinder(part.require("radius").length(), part.require("height").length())
        elif kind == "block":
            body = Box(tuple(part.require("dimension").lengths(3)))
        else:
            body = Ellipsoid(tuple(part.require("dimension").lengths(3)))
        pose = identity_pose()
        pose[:3] = part.require("location").vector(3)
        parts.append(EnvironmentPart(key, body, pose))
    return tuple(parts)


# ---- robots ------------------------------------------------------------------------------------

Initial = tuple[InitialContact | None, ...] | None


def _numbered(spec: Field, prefix: str, count: int | None) -> list[Field | None]:
    """``prefix_1 … prefix_n`` entries (n = ``count``, or read until the first gap when None)."""
    mapping = spec.mapping()
    fixed = count is not None
    if count is None:
        count = 0
        while f"{prefix}_{count + 1}" in mapping:
            count += 1
    for key in mapping:
        number = key.removeprefix(f"{prefix}_")
        if key.startswith(f"{prefix}_") and number.isdigit() and int(number) > count:
            why = f"the robot has {count} fingers" if fixed else f"{prefix}_{count + 1} is missing before it"
            raise spec.require(key).error(f"one too many: {why}")
    spec.check_keys([f"{prefix}_{i}" for i in range(1, count + 1)])
    return [spec.get(f"{prefix}_{i}") for i in range(1, count + 1)]


def _initial_contacts(robot: Field, fingers: int) -> Initial:
    spec = robot.get("initial_contact_locations")
    if spec is None:
        return None
    contacts = []
    for item in _numbered(spec, "finger", fingers):
        if item is None:
            contacts.append(None)
            continue
        v = item.vector(6)
        contacts.append(assemble.initial_contact(v[:3], v[3:], item))
    return tuple(contacts)


def free_sphere_robot(spec: Field) -> tuple[RobotSpec, Initial]:
    spec.check_keys(("number_of_contacts", "radius", "patch_contact", "workspace_limits", "initial_contact_locations"))
    count = spec.require("number_of_contacts").integer(ge=1)
    limits = spec.get("workspace_limits")
    workspaces = () if limits is None else tuple(
        None if box is None else box.box_limits() for box in _numbered(limits, "box", count)
    )
    # The reference centres its collision sphere on the contact point (a clearance model): keep it.
    robot = FreeSpheres(count, spec.require("radius").length(), spec.require("patch_contact").boolean(), workspaces,
                        placement="centred")
    return robot, _initial_contacts(spec, count)


def delta_array(spec: Field) -> tuple[RobotSpec, Initial]:
    spec.check_keys(("finger_radius", "workspace_radius", "workspace_height", "patch_contact", "locations",
                     "initial_contact_locations"))  # fmt: skip
    locations = _numbered(spec.require("locations"), "robot", None)
    if not locations:
        raise spec.require("locations").error("needs robot_1, robot_2, … (none found)")
    robot = DeltaArray(
        locations=np.array([loc.vector(3) for loc in locations]),
        finger_radius=spec.require("finger_radius").number(gt=0),
        workspace_radius=spec.require("workspace_radius").number(gt=0),
        workspace_height=spec.require("workspace_height").number(gt=0),
        patch_contact=spec.require("patch_contact").boolean(),
    )
    return robot, _initial_contacts(spec, len(locations))


def fixed_ddhand(spec: Field) -> tuple[RobotSpec, Initial]:
    spec.check_keys(("hand_pose", "finger_type", "scale", "relocation_distance_to_surface", "calibration_location",
                     "default_locations", "initial_contact_locations"))  # fmt: skip
    calibration = spec.get("calibration_location")
    defaults = spec.get("default_locations")
    if defaults is not None:
        defaults.check_keys(("finger_1", "finger_2"))
    robot = DDHand(
        hand_pose=spec.require("hand_pose").pose(),
        finger_type=spec.require("finger_type").string(("horizontal", "vertical")),
        scale=spec.require("scale").number(gt=0),
        relocation_distance=spec.require("relocation_distance_to_surface").number(gt=0),
        calibration_location=None if calibration is None else calibration.vector(3),
        default_locations=None
        if defaults is None
        else np.array([defaults.require(f"finger_{i}").vector(3) for i in (1, 2)]),
    )
    return robot, _initial_contacts(spec, 2)


_ROBOTS = {"free_sphere_robot": free_sphere_robot, "delta_array": delta_array, "fixed_ddhand": fixed_ddhand}


class _ReferenceOptions:
    """Planner options read from the reference keys in ``OPTION_KEYS``."""

    def __init__(self, root: Field):
        self.root = root

    def get(self, name: str) -> Field | None:
        path = OPTION_KEYS.get(name)
        if path is None:
            return None  # an option the reference does not have: our default
        node: Field | None = self.root
        for key in path.split("."):
            node = node.get(key)
            if node is None:
                return None
        if name == "seed" and node.integer() < 0:
            return None  # "seed from the clock" → our default seed
        return node

    def missing(self, name: str) -> ScenarioError:
        return ScenarioError(self.root.file, OPTION_KEYS.get(name, name), "required field is missing")
