"""A plan as Foxglove 3D content: environment, object and fingertips per step, object transforms.

Everything is converted to metres here (Foxglove's unit) with the scenario's
``metres_per_unit``. The object is drawn in its own frame ``object``, moved by
``FrameTransform`` messages from ``world``; the environment and fingertips live in ``world``.
"""

from __future__ import annotations

from typing import Iterator

import numpy as np

from hidex.geometry.shapes import Box, Cylinder, Ellipsoid, Mesh, Shape
from hidex.hardware import foxglove as fg
from hidex.plan import Plan
from hidex.scenario.model import DDHand, DeltaArray, FreeSpheres, Scenario

DDHAND_TIP_RADIUS_M = 0.002  # docs/robots.md (Constants): the DDHand's rod radius r_tip
ENV_COLOR = fg.color(0.6, 0.6, 0.65, 0.6)
OBJECT_COLOR = fg.color(0.85, 0.35, 0.2, 0.9)
FINGER_COLOR = fg.color(0.15, 0.45, 0.9, 1.0)
PATH_COLOR = fg.color(0.2, 0.8, 0.3, 1.0)


def shape_primitives(shape: Shape, pose: np.ndarray, metres: float, rgba: dict) -> dict[str, list]:
    """Primitive lists drawing ``shape`` at ``pose`` (scenario units) in metres."""
    p = fg.pose(_scaled(pose, metres))
    if isinstance(shape, Box):
        return {"cubes": [{"pose": p, "size": fg.vec(np.asarray(shape.size) * metres), "color": rgba}]}
    if isinstance(shape, Cylinder):
        d = 2 * shape.radius * metres
        return {"cylinders": [{"pose": p, "size": fg.vec((d, d, shape.height * metres)), "bottom_scale": 1.0,
                               "top_scale": 1.0, "color": rgba}]}
    if isinstance(shape, Ellipsoid):
        return {"spheres": [{"pose": p, "size": fg.vec(2 * np.asarray(shape.semi_axes) * metres), "color": rgba}]}
    if isinstance(shape, Mesh):
        tri = shape.mesh.vertices[shape.mesh.faces].reshape(-1, 3) * metres
        return {"triangles": [{"pose": p, "points": [fg.vec(v) for v in tri], "color": rgba, "colors": [],
                               "indices": []}]}
    raise TypeError(f"no drawing for shape {type(shape).__name__}")


def fingertip_radius_m(scenario: Scenario) -> float:
    robot, m = scenario.robot, scenario.metres_per_unit
    if isinstance(robot, FreeSpheres):
        return robot.radius * m
    if isinstance(robot, DeltaArray):
        return robot.finger_radius * m
    if isinstance(robot, DDHand):
        return DDHAND_TIP_RADIUS_M
    return 0.005


def nominal_timeline(plan: Plan, seconds_per_pose: float) -> tuple[list[tuple[float, np.ndarray]], list[float]]:
    """Object poses with times when no execution timing exists: one dense pose every ``seconds_per_pose``."""
    timeline = [(0.0, plan.steps[0].pose)]
    step_times = [0.0]
    for step in plan.steps[1:]:
        for p in step.path[1:] if len(step.path) > 1 else step.path:
            timeline.append((timeline[-1][0] + seconds_per_pose, p))
        step_times.append(timeline[-1][0])
    return timeline, step_times


def scene_messages(
    plan: Plan,
    scenario: Scenario,
    timeline: list[tuple[float, np.ndarray]],
    step_times: list[float],
    base_ns: int = 0,
    fingertip_path: np.ndarray | None = None,
) -> Iterator[tuple[str, int, dict]]:
    """(topic, log time ns, message) for the plan's 3D replay, in time order per topic.

    ``fingertip_path`` (K, F, 3), metres, world: the executed fingertip waypoints, drawn as one
    line per finger (relocations included).
    """
    m = scenario.metres_per_unit
    t0 = base_ns
    static = [fg.entity(t0, "world", f"environment/{part.name}", **shape_primitives(part.shape, part.pose, m, ENV_COLOR))
              for part in scenario.environment]
    static.append(fg.entity(t0, "object", "object", frame_locked=True,
                            **shape_primitives(scenario.object.shape, np.array([0, 0, 0, 0, 0, 0, 1.0]), m, OBJECT_COLOR)))
    path = np.array([np.asarray(p[:3]) * m for _, p in timeline])
    static.append(fg.entity(t0, "world", "object_path", lines=[_line(path, PATH_COLOR)]))
    if fingertip_path is not None:
        static.append(fg.entity(t0, "world", "fingertip_paths", lines=[
            _line(fingertip_path[np.isfinite(fingertip_path[:, f]).all(axis=1), f], FINGER_COLOR)
            for f in range(fingertip_path.shape[1])]))
    yield "/scene", t0, {"deletions": [], "entities": static}
    for t, p in timeline:
        yield "/tf", t0 + _ns(t), fg.frame_transform(t0 + _ns(t), "world", "object", _scaled(p, m))
    radius = fingertip_radius_m(scenario)
    for step, t in zip(plan.steps, step_times):
        ns = t0 + _ns(t)
        spheres = [{"pose": fg.pose(np.r_[np.asarray(tip) * m, 0, 0, 0, 1.0]), "size": fg.vec([2 * radius] * 3),
                    "color": FINGER_COLOR} for tip in step.fingertips if tip is not None]
        yield "/scene", ns, {"deletions": [], "entities": [fg.entity(ns, "world", "fingertips", spheres=spheres)]}


def _line(points: np.ndarray, rgba: dict) -> dict:
    """A line strip through ``points`` (n, 3), metres, world."""
    return {"type": 0, "pose": fg.pose(np.array([0, 0, 0, 0, 0, 0, 1.0])), "thickness": 0.001,
            "scale_invariant": False, "points": [fg.vec(p) for p in points], "color": rgba, "colors": [],
            "indices": []}


def _scaled(pose: np.ndarray, metres: float) -> np.ndarray:
    out = np.array(pose, dtype=float)
    out[:3] *= metres
    return out


def _ns(seconds: float) -> int:
    return int(round(seconds * 1e9))
