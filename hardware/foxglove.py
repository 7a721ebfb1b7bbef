"""Foxglove message schemas (JSON Schema, written here: no network) and primitive builders.

Only the schemas the run log uses: ``foxglove.SceneUpdate`` (with every primitive list an
entity may carry), ``foxglove.FrameTransform`` and ``foxglove.Log``. Field names, enums
and nesting follow Foxglove's published message definitions; times are {sec, nsec}.
"""

from __future__ import annotations

from typing import Any

import numpy as np

_NUM = {"type": "number"}


def _obj(title: str, **props: Any) -> dict:
    return {"type": "object", "title": title, "properties": props}


def _arr(item: dict) -> dict:
    return {"type": "array", "items": item}


TIME = _obj("time", sec={"type": "integer", "minimum": 0}, nsec={"type": "integer", "minimum": 0, "maximum": 999_999_999})
DURATION = _obj("duration", sec={"type": "integer"}, nsec={"type": "integer", "minimum": 0, "maximum": 999_999_999})
VECTOR3 = _obj("foxglove.Vector3", x=_NUM, y=_NUM, z=_NUM)
POINT3 = _obj("foxglove.Point3", x=_NUM, y=_NUM, z=_NUM)
QUATERNION = _obj("foxglove.Quaternion", x=_NUM, y=_NUM, z=_NUM, w=_NUM)
POSE = _obj("foxglove.Pose", position=VECTOR3, orientation=QUATERNION)
COLOR = _obj("foxglove.Color", r=_NUM, g=_NUM, b=_NUM, a=_NUM)
_STR = {"type": "string"}
_BOOL = {"type": "boolean"}

CUBE = _obj("foxglove.CubePrimitive", pose=POSE, size=VECTOR3, color=COLOR)
SPHERE = _obj("foxglove.SpherePrimitive", pose=POSE, size=VECTOR3, color=COLOR)
CYLINDER = _obj("foxglove.CylinderPrimitive", pose=POSE, size=VECTOR3, bottom_scale=_NUM, top_scale=_NUM, color=COLOR)
ARROW = _obj("foxglove.ArrowPrimitive", pose=POSE, shaft_length=_NUM, shaft_diameter=_NUM, head_length=_NUM,
             head_diameter=_NUM, color=COLOR)
LINE = _obj(
    "foxglove.LinePrimitive",
    type={"type": "integer", "oneOf": [{"const": 0, "title": "LINE_STRIP"}, {"const": 1, "title": "LINE_LOOP"},
                                        {"const": 2, "title": "LINE_LIST"}]},
    pose=POSE, thickness=_NUM, scale_invariant=_BOOL, points=_arr(POINT3), color=COLOR, colors=_arr(COLOR),
    indices=_arr({"type": "integer", "minimum": 0}),
)
TRIANGLES = _obj("foxglove.TriangleListPrimitive", pose=POSE, points=_arr(POINT3), color=COLOR, colors=_arr(COLOR),
                 indices=_arr({"type": "integer", "minimum": 0}))
TEXT = _obj("foxglove.TextPrimitive", pose=POSE, billboard=_BOOL, font_size=_NUM, scale_invariant=_BOOL, color=COLOR,
            text=_STR)
MODEL = _obj("foxglove.ModelPrimitive", pose=POSE, scale=VECTOR3, color=COLOR, override_color=_BOOL, url=_STR,
             media_type=_STR, data={"type": "string", "contentEncoding": "base64"})
KEY_VALUE = _obj("foxglove.KeyValuePair", key=_STR, value=_STR)
ENTITY = _obj(
    "foxglove.SceneEntity",
    timestamp=TIME, frame_id=_STR, id=_STR, lifetime=DURATION, frame_locked=_BOOL, metadata=_arr(KEY_VALUE),
    arrows=_arr(ARROW), cubes=_arr(CUBE), spheres=_arr(SPHERE), cylinders=_arr(CYLINDER), lines=_arr(LINE),
    triangles=_arr(TRIANGLES), texts=_arr(TEXT), models=_arr(MODEL),
)
DELETION = _obj(
    "foxglove.SceneEntityDeletion",
    timestamp=TIME,
    type={"type": "integer", "oneOf": [{"const": 0, "title": "MATCHING_ID"}, {"const": 1, "title": "ALL"}]},
    id=_STR,
)
SCENE_UPDATE = _obj("foxglove.SceneUpdate", deletions=_arr(DELETION), entities=_arr(ENTITY))
FRAME_TRANSFORM = _obj("foxglove.FrameTransform", timestamp=TIME, parent_frame_id=_STR, child_frame_id=_STR,
                       translation=VECTOR3, rotation=QUATERNION)
LOG = _obj(
    "foxglove.Log",
    timestamp=TIME,
    level={"type": "integer", "oneOf": [{"const": i, "title": t} for i, t in
                                        enumerate(("UNKNOWN", "DEBUG", "INFO", "WARNING", "ERROR", "FATAL"))]},
    message=_STR, name=_STR, file=_STR, line={"type": "integer", "minimum": 0},
)
SCHEMAS = {"foxglove.SceneUpdate": SCENE_UPDATE, "foxglove.FrameTransform": FRAME_TRANSFORM, "foxglove.Log": LOG}
LOG_LEVELS = {"debug": 1, "info": 2, "warning": 3, "error": 4, "fatal": 5}


# ---- builders ---------------------------------------------------------------------------

def stamp(ns: int) -> dict:
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def vec(v) -> dict:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def pose(p: np.ndarray) -> dict:
    """A Foxglove pose from our [x, y, z, qx, qy, qz, qw]."""
    return {"position": vec(p[:3]), "orientation": {"x": float(p[3]), "y": float(p[4]), "z": float(p[5]),
                                                     "w": float(p[6])}}


def color(r: float, g: float, b: float, a: float = 1.0) -> dict:
    return {"r": r, "g": g, "b": b, "a": a}


def entity(ns: int, frame_id: str, entity_id: str, frame_locked: bool = False, **primitives: list) -> dict:
    e = {"timestamp": stamp(ns), "frame_id": frame_id, "id": entity_id, "lifetime": {"sec": 0, "nsec": 0},
         "frame_locked": frame_locked, "metadata": []}
    for name in ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"):
        e[name] = primitives.get(name, [])
    return e


def frame_transform(ns: int, parent: str, child: str, p: np.ndarray) -> dict:
    fp = pose(p)
    return {"timestamp": stamp(ns), "parent_frame_id": parent, "child_frame_id": child,
            "translation": fp["position"], "rotation": fp["orientation"]}


def log_message(ns: int, level: str, name: str, message: str) -> dict:
    return {"timestamp": stamp(ns), "level": LOG_LEVELS[level], "message": message, "name": name, "file": "",
            "line": 0}
