"""Our scenario format (``format: hidex/1``, docs/scenario-format.md) → ``Scenario``."""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from hidex.errors import ScenarioError
from hidex.geometry.pose import identity_pose
from hidex.geometry.shapes import Box, Cylinder, Ellipsoid, Shape
from hidex.scenario import assemble, options
from hidex.scenario.checks import check_scenario
from hidex.scenario.fields import Field, LoadContext, check_sections, describe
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
from hidex.scenario.shipped import shipped_path
from hidex.scenario.yamldoc import Origin, apply_overrides, merge, read_mapping
from hidex.units import METRES_PER_UNIT

FORMAT = "hidex/1"
TOP_KEYS = (
    "format", "name", "description", "units", "extends", "object", "environment", "friction",
    "dynamics", "robot", "initial_contacts", "start", "goal", "planner",
)
SHAPE_KINDS = ("box", "cylinder", "ellipsoid", "mesh")
DYNAMICS = ("quasistatic", "quasidynamic", "force_closure", "none")
DEFAULT_FRICTION = Friction(environment=0.5, robot=0.8)  # the reference task defaults
DEFAULT_INERTIA = np.diag([1.0, 1.0, 1.0, 0.167, 0.167, 0.167])  # unit mass, the reference's usual value
OVERRIDES_LABEL = "overrides"
EXTENDS_MERGED = ("planner",)  # with extends, these sections merge key by key; the others are replaced whole


def load_yaml(path: Path, label: str, assets: Path | None = None, overrides: Mapping[str, Any] | None = None) -> Scenario:
    """Load and validate one scenario file; ``label`` is how errors name it."""
    ctx = LoadContext(assets)
    doc = read_document(path, label, ctx)
    if overrides:
        doc = apply_overrides(doc, overrides, Origin(OVERRIDES_LABEL, path.parent))
    root = Field(doc, "", label, path.parent, ctx)
    scenario = build(root, default_name=path.stem)
    scenario = replace(scenario, source=path, content_hash=ctx.content_hash())
    check_scenario(scenario, label)
    return scenario


def read_document(path: Path, label: str, ctx: LoadContext, chain: tuple[Path, ...] = ()) -> dict:
    """The file's mapping with its ``extends`` chain merged underneath (this file wins)."""
    if path.resolve() in chain:
        raise ScenarioError(label, "extends", "extends itself (circular chain)")
    doc = read_mapping(path, label, ctx.read)
    if doc.get("extends") is None:
        return doc
    base_path, base_label = _extends_target(Field(doc, "", label, path.parent, ctx).require("extends"))
    base = read_document(base_path, base_label, ctx, (*chain, path.resolve()))
    base.pop("name", None)  # a name belongs to its own file
    top = {k: v for k, v in doc.items() if k != "extends"}
    return merge(base, top, Origin(base_label, base_path.parent), Origin(label, path.parent), EXTENDS_MERGED)


def _extends_target(field: Field) -> tuple[Path, str]:
    """``extends: other.yaml`` (next to this file) or ``extends: pick_card`` (a shipped name)."""
    text = field.string()
    if text.endswith((".yaml", ".yml")):
        stem = Path(text).stem
        if Path(text).name == text and shipped_path(stem) is not None and not (field.folder / text).is_file():
            # a shipped scenario copied elsewhere: its base is no longer next to it
            raise field.error(f"file not found: {field.folder / text}; for the shipped scenario write 'extends: {stem}'")
        return field.file_path(), os.path.normpath(os.path.join(os.path.dirname(field.file), text))
    path = shipped_path(text)
    if path is None:
        raise field.error(f"no shipped scenario named {describe(text)} (a file must end in .yaml)")
    return path, path.name


def build(root: Field, default_name: str) -> Scenario:
    root.check_keys(TOP_KEYS)
    fmt = root.require("format")
    if fmt.string() != FORMAT:
        raise fmt.error(f"unsupported format {fmt.value!r}; this version reads {FORMAT}")
    # Read in the order the format documents the sections, so the first error is the topmost.
    name = _optional(root, "name", Field.string, default_name)
    description = _optional(root, "description", Field.string, "")
    units = _optional(root, "units", lambda f: f.string(tuple(METRES_PER_UNIT)), "unitless")
    obj = object_spec(root.require("object"))
    parts = environment(root.get("environment"))
    contact_friction = friction(root.get("friction"))
    dynamics = _optional(root, "dynamics", lambda f: f.string(DYNAMICS), "quasistatic")
    robot = robot_spec(root.require("robot"), units)
    initial = initial_contacts(root.get("initial_contacts"), robot.finger_count)
    return Scenario(
        name=name,
        description=description,
        units=units,
        object=replace(obj, surface=assemble.with_initial_contacts(obj.surface, initial)),
        environment=parts,
        friction=contact_friction,
        dynamics=dynamics,
        robot=robot,
        start=root.require("start").pose(),
        goal=goal(root.require("goal"), robot.finger_count),
        planner=planner_options(root),
        initial_contacts=initial,
    )


def _optional(parent: Field, key: str, read, default):
    child = parent.get(key)
    return default if child is None else read(child)


# ---- object ------------------------------------------------------------------------------------


def shape(spec: Field, extra_keys: tuple[str, ...] = ()) -> Shape:
    """One of ``box: {size}``, ``cylinder: {radius, height}``, ``ellipsoid: {semi_axes}``, ``mesh: {file, scale}``."""
    spec.check_keys(SHAPE_KINDS + extra_keys)
    kind, body = spec.one_of(SHAPE_KINDS)
    if kind == "box":
        body.check_keys(("size",))
        return Box(tuple(body.require("size").lengths(3)))
    if kind == "cylinder":
        body.check_keys(("radius", "height"))
        return Cylinder(body.require("radius").length(), body.require("height").length())
    if kind == "ellipsoid":
        body.check_keys(("semi_axes",))
        return Ellipsoid(tuple(body.require("semi_axes").lengths(3)))
    body.check_keys(("file", "scale"))
    return assemble.mesh_shape(body.require("file"), _optional(body, "scale", lambda f: f.number(gt=0), 1.0))


def object_spec(obj: Field) -> ObjectSpec:
    obj.check_keys(("shape", "surface_points", "weight", "inertia"))
    body = shape(obj.require("shape"))
    return ObjectSpec(
        shape=body,
        surface=surface_points(obj.require("surface_points"), body),
        weight=obj.require("weight").vector(6),
        inertia=inertia(obj.get("inertia")),
    )


def surface_points(spec: Field, body: Shape) -> SurfacePoints:
    spec.check_keys(
        ("file", "points", "sample", "coordinates", "normals", "disabled_normals", "max_count", "subset_seed")
    )
    source, value = spec.one_of(("file", "points", "sample"))
    disabled = assemble.directions(spec.get("disabled_normals"))
    if source == "sample":
        for key in ("coordinates", "normals", "max_count", "subset_seed"):
            if spec.has(key):
                raise spec.require(key).error("only applies to file or points, not to sample")
        value.check_keys(("count", "seed"))
        count = value.require("count").integer(ge=1, le=assemble.MAX_SURFACE_POINTS)
        return assemble.sampled_points(value, body, count, disabled, _optional(value, "seed", _seed, 0))
    table = assemble.points_table(value) if source == "file" else assemble.inline_points(value)
    coordinates = _optional(spec, "coordinates", lambda f: f.string(("unit_shape", "object")), "object")
    normals = _optional(spec, "normals", lambda f: f.string(("inward", "outward")), "inward")
    return assemble.filtered_points(
        spec,
        table,
        shape=body,
        unit_shape=coordinates == "unit_shape",
        flip_normals=normals == "outward",
        disabled=disabled,
        max_count=_optional(spec, "max_count", lambda f: f.integer(ge=1, le=assemble.MAX_SURFACE_POINTS), None),
        seed=_optional(spec, "subset_seed", _seed, 0),
    )


def _seed(f: Field) -> int:
    return f.integer(ge=0)


def inertia(spec: Field | None) -> np.ndarray:
    """``{diagonal: [6]}`` or ``{matrix: 36 numbers or 6 rows}``, symmetric positive definite."""
    if spec is None:
        return DEFAULT_INERTIA.copy()
    kind, value = spec.one_of(("diagonal", "matrix"))
    spec.check_keys(("diagonal", "matrix"))
    if kind == "diagonal":
        return np.diag(value.vector(6, gt=0))
    rows = value.items()
    matrix = value.matrix(6, 6) if rows and isinstance(rows[0].value, list) else value.vector(36).reshape(6, 6)
    return assemble.inertia_matrix(value, matrix)


# ---- environment, friction ---------------------------------------------------------------------


def environment(spec: Field | None) -> tuple[EnvironmentPart, ...]:
    if spec is None:
        return ()
    parts, names = [], set()
    for i, item in enumerate(spec.items()):
        body = shape(item, extra_keys=("name", "pose"))
        name = _optional(item, "name", Field.string, f"part_{i + 1}")
        if name in names:
            raise item.require("name").error(f"the name {name!r} is used by another part")
        names.add(name)
        parts.append(EnvironmentPart(name, body, _optional(item, "pose", Field.pose, identity_pose())))
    return tuple(parts)


def friction(spec: Field | None) -> Friction:
    if spec is None:
        return DEFAULT_FRICTION
    spec.check_keys(("environment", "robot"))
    return Friction(
        environment=_optional(spec, "environment", lambda f: f.number(ge=0), DEFAULT_FRICTION.environment),
        robot=_optional(spec, "robot", lambda f: f.number(ge=0), DEFAULT_FRICTION.robot),
    )


# ---- robot -------------------------------------------------------------------------------------


def robot_spec(spec: Field, units: str) -> RobotSpec:
    spec.check_keys(("free_spheres", "ddhand", "delta_array"))
    kind, body = spec.one_of(("free_spheres", "ddhand", "delta_array"))
    if kind == "ddhand":
        return ddhand(body, units)
    return free_spheres(body) if kind == "free_spheres" else delta_array(body)


def free_spheres(spec: Field) -> FreeSpheres:
    spec.check_keys(("count", "radius", "patch_contact", "workspaces", "placement"))
    count = spec.require("count").integer(ge=1)
    workspaces: tuple[np.ndarray | None, ...] = ()
    if spec.has("workspaces"):
        boxes = _per_finger(spec.require("workspaces"), count, "workspace boxes")
        workspaces = tuple(None if b.value is None else b.box_limits() for b in boxes)
    return FreeSpheres(
        count=count,
        radius=spec.require("radius").length(),
        patch_contact=_optional(spec, "patch_contact", Field.boolean, True),
        workspaces=workspaces,
        placement=_optional(spec, "placement", lambda f: f.string(("outside", "centred")), "outside"),
    )


def ddhand(spec: Field, units: str) -> DDHand:
    """The hand's ``scale`` follows from ``units`` unless they are unitless."""
    spec.check_keys(
        ("hand_pose", "finger_type", "scale", "relocation_distance", "calibration_location", "default_locations")
    )
    scale = _optional(spec, "scale", lambda f: f.number(gt=0), None)
    if units != "unitless":
        expected = 1.0 / METRES_PER_UNIT[units]
        if scale is not None and not np.isclose(scale, expected):
            raise spec.require("scale").error(f"must be {expected:g} (scenario units per metre) for units {units}")
        scale = expected
    defaults = spec.get("default_locations")
    return DDHand(
        hand_pose=spec.require("hand_pose").pose(),
        finger_type=_optional(spec, "finger_type", lambda f: f.string(("horizontal", "vertical")), "horizontal"),
        scale=100.0 if scale is None else scale,
        relocation_distance=_optional(spec, "relocation_distance", lambda f: f.number(gt=0), 0.8),
        calibration_location=_optional(spec, "calibration_location", lambda f: f.vector(3), None),
        default_locations=None
        if defaults is None
        else np.array([f.vector(3) for f in _per_finger(defaults, 2, "default locations")]),
    )


def delta_array(spec: Field) -> DeltaArray:
    spec.check_keys(("locations", "finger_radius", "workspace_radius", "workspace_height", "patch_contact"))
    locations = spec.require("locations").items()
    if not locations:
        raise spec.require("locations").error("needs at least one robot location")
    return DeltaArray(
        locations=np.array([loc.vector(3) for loc in locations]),
        finger_radius=spec.require("finger_radius").number(gt=0),
        workspace_radius=spec.require("workspace_radius").number(gt=0),
        workspace_height=spec.require("workspace_height").number(gt=0),
        patch_contact=_optional(spec, "patch_contact", Field.boolean, True),
    )


def _per_finger(spec: Field, fingers: int, what: str) -> list[Field]:
    items = spec.items()
    if len(items) != fingers:
        raise spec.error(f"the robot has {fingers} fingers but {len(items)} {what} are given")
    return items


def initial_contacts(spec: Field | None, fingers: int) -> tuple[InitialContact | None, ...] | None:
    """Per finger ``{point, normal}`` (object frame, inward normal) or null for a free finger."""
    if spec is None:
        return None
    contacts = []
    for item in _per_finger(spec, fingers, "initial contacts"):
        if item.value is None:
            contacts.append(None)
            continue
        item.check_keys(("point", "normal"))
        contacts.append(assemble.initial_contact(item.require("point").vector(3), item.require("normal").vector(3), item))
    return tuple(contacts)


# ---- goal, planner -----------------------------------------------------------------------------


def goal(spec: Field, fingers: int) -> Goal:
    spec.check_keys(("pose", "tolerance", "fingertips"))
    tips = spec.get("fingertips")
    return Goal(
        pose=spec.require("pose").pose(),
        tolerance=spec.require("tolerance").number(gt=0),
        fingertips=None
        if tips is None
        else tuple(None if t.value is None else t.vector(3) for t in _per_finger(tips, fingers, "goal fingertips")),
    )


class _PlannerSection:
    """Options under ``planner:``, nested like the dataclasses (``planner.rrt.goal_bias``)."""

    def __init__(self, root: Field):
        self.root = root
        self.planner = root.get("planner")
        if self.planner is not None:
            check_sections(self.planner, options.option_names())

    def get(self, name: str) -> Field | None:
        node = self.planner
        for key in name.split("."):
            if node is None:
                return None
            node = node.get(key)
        return node

    def missing(self, name: str) -> ScenarioError:
        return ScenarioError((self.planner or self.root).file, f"planner.{name}", "required field is missing")


def planner_options(root: Field):
    return options.build(_PlannerSection(root))
