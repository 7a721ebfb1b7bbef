"""The paper's experiments as lists of runs, and the tables they fill (paper §V; docs/tasks.md, docs/benchmarks.md).

A table is a list of columns (one group and variant of runs each, with the paper's
values for it) and a list of metric rows. The run lists follow the paper's protocol;
what we had to choose is said where it is chosen. Lists are seed-major (seed 0 of every
cell, then seed 1, ...) so a batch stopped early still covers every cell evenly.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

from hidex.bench.runs import Run

METRICS = {
    "solution_found_time_s": "solution found time (s)",
    "success": "success rate",
    "nodes_in_tree": "nodes in tree",
    "solution_length": "solution length",
    "travel_distance_ratio": "travel distance ratio",
    "finger_relocations": "finger relocations",
    "env_contact_changes": "env contact changes",
    "grasp_centroid_distance": "grasp centroid distance",
    "final_fingertip_distance": "final fingertip distance",
}
TABLE1_METRICS = ("solution_found_time_s", "success", "nodes_in_tree", "solution_length", "travel_distance_ratio",
                  "finger_relocations", "env_contact_changes", "grasp_centroid_distance")
TABLE2_METRICS = ("solution_found_time_s", "success", "nodes_in_tree", "solution_length", "travel_distance_ratio",
                  "finger_relocations")
TABLE3_METRICS = TABLE2_METRICS + ("final_fingertip_distance",)


@dataclass(frozen=True)
class Column:
    group: str
    variant: str
    label: str
    paper: dict[str, str]  # metric -> the paper's value as printed


@dataclass(frozen=True)
class Table:
    name: str
    title: str
    metrics: tuple[str, ...]
    columns: tuple[Column, ...]


def _paper(metrics: tuple[str, ...], values: list[str]) -> dict[str, str]:
    return dict(zip(metrics, values))


# ---- Table I: extrinsic dexterity, HiDex vs CMGMP (100 runs, 10 s) ----
TABLE1_TASKS = {  # task -> (HiDex values, CMGMP values) in TABLE1_METRICS order
    "pick_card": ("5.1 1.0 108 6.2 1.1 1.1 2.4 0.2", "11 1.0 59 9.7 1.4 4.1 2.9 0.5"),
    "bookshelf": ("1.2 1.0 165 6.0 1.0 1.0 2.0 0.9", "7.5 1.0 33 7.4 1.2 3.9 2.7 1.1"),
    "peg_out_hole": ("5.9 1.0 110 11 1.1 3.3 4.6 0.6", "17 1.0 152 17.0 1.8 4.7 4.5 0.4"),
    "block_flip": ("4.6 1.0 813 12 1.8 2.6 3.2 0.3", "10 1.0 27 6.5 1.2 4.5 4.7 0.9"),
}
TABLE1 = Table(
    "table1", "Table I: extrinsic dexterity, HiDex vs the CMGMP ablation", TABLE1_METRICS,
    tuple(
        Column(task, variant, f"{task} {label}", _paper(TABLE1_METRICS, values.split()))
        for task, pair in TABLE1_TASKS.items()
        for variant, label, values in zip(("hidex", "cmgmp"), ("HiDex", "CMGMP"), pair)
    ),
)

# ---- Table II: in-hand reorientation, random start and goal (100 runs, mean ± sd) ----
TABLE2_OBJECTS = {  # scenario -> paper values in TABLE2_METRICS order
    "inhand_3_tuna_fish_can": "12.0±15.3 1.0 56±52 10.7±3.3 1.5±0.4 3.1±1.8",
    "inhand_3_b_lego_duplo": "4.9±5.5 1.0 33±15 9.1±2.8 1.3±0.3 3.1±1.9",
    "inhand_3_cylinder": "2.8±4.5 1.0 50±25 8.2±2.5 1.1±0.1 3.0±1.7",
    "inhand_4_apple": "0.3±0.2 1.0 69±29 8.4±2.1 1.0±0.1 4.3±1.7",
    "inhand_4_clamp": "3.9±4.9 1.0 69±51 9.1±3.1 1.1±0.2 3.4±2.2",
    "inhand_4_mug": "0.6±0.8 1.0 61±29 7.9±2.4 1.0±0.1 3.8±1.7",
    "inhand_4_power_drill": "3.9±4.7 1.0 72±38 9.7±3.0 1.1±0.2 3.7±2.1",
    "inhand_5_banana": "0.6±0.7 1.0 68±29 8.4±2.3 1.0±0.1 4.3±1.8",
    "inhand_5_airplanetoy_b": "0.6±0.6 1.0 70±33 8.4±2.4 1.0±0.1 4.2±1.9",
    "inhand_5_hammer": "0.6±0.5 1.0 71±30 8.7±2.3 1.0±0.1 4.3±1.8",
    "inhand_5_c_lego_duplo": "0.7±1.1 1.0 63±26 8.4±2.4 1.0±0.1 4.4±1.8",
}
TABLE2 = Table(
    "table2", "Table II: in-hand reorientation, random start and goal (paper: mean ± sd)", TABLE2_METRICS,
    tuple(
        Column(name, "hidex", name.removeprefix("inhand_").replace("_", " ", 1), _paper(TABLE2_METRICS, v.split()))
        for name, v in TABLE2_OBJECTS.items()
    ),
)

# ---- Table III: 5-finger hand, with and without reference fingertips (100 runs, means) ----
# The mug is not shipped for the 5-finger hand: we load the hammer scenario with the mug's
# mesh and points, scale 1.6 (our choice: 1.8 × 2.1 × 2.1, the size of the hand's other objects).
MUG_IN_5_FINGER_HAND = {
    "name": "inhand_5_mug",
    "object.shape.mesh.file": "${assets}/mug.stl",
    "object.shape.mesh.scale": 1.6,
    "object.surface_points.file": "${assets}/mug.csv",
}
TABLE3_OBJECTS = {"hammer": ("inhand_5_hammer", {}), "mug": ("inhand_5_hammer", MUG_IN_5_FINGER_HAND)}
TABLE3_PAPER = {  # (object, variant) -> values in TABLE3_METRICS order
    ("hammer", "with_fingertips"): "0.89 1.0 97 8.7 1.03 7.4 0.88",
    ("mug", "with_fingertips"): "0.50 1.0 82 8.2 1.04 5.7 0.70",
    ("hammer", "without_fingertips"): "0.64 1.0 92 8.5 1.03 4.9 1.41",
    ("mug", "without_fingertips"): "0.35 1.0 78 8.0 1.04 4.1 0.93",
}
TABLE3 = Table(
    "table3", "Table III: 5-finger hand with and without reference fingertip locations", TABLE3_METRICS,
    tuple(
        Column(obj, variant, f"{obj} {variant.split('_')[0]}", _paper(TABLE3_METRICS, v.split()))
        for (obj, variant), v in TABLE3_PAPER.items()
    ),
)

TABLES = {t.name: t for t in (TABLE1, TABLE2, TABLE3)}
FIG5_VARIANTS = ("relocation", "per_timestep")


def table1_runs(runs: int, seed: int, time_limit: float, baseline_time_limit: float) -> list[Run]:
    """HiDex improving until ``planner.mcts.max_time`` = the time limit, in seconds (the paper stopped at 10 s);
    CMGMP until its first solution, capped at ``baseline_time_limit``."""
    out = []
    for i in range(runs):
        for task in TABLE1_TASKS:
            overrides = json.dumps({"planner.mcts.max_time": time_limit})
            out.append(Run("table1", task, "hidex", task, seed + i, time_limit, overrides=overrides))
            out.append(Run("table1", task, "cmgmp", task, seed + i, baseline_time_limit))
    return out


def table2_runs(runs: int, seed: int, time_limit: float, assets: str | None,
                objects: tuple[str, ...] | None = None) -> list[Run]:
    names = objects or tuple(TABLE2_OBJECTS)
    return [Run("table2", name, "hidex", name, seed + i, time_limit, assets) for i in range(runs) for name in names]


def table3_runs(runs: int, seed: int, time_limit: float, assets: str | None) -> list[Run]:
    return [
        Run("table3", obj, variant, scenario, seed + i, time_limit, assets, json.dumps(overrides))
        for i in range(runs)
        for obj, (scenario, overrides) in TABLE3_OBJECTS.items()
        for variant in ("with_fingertips", "without_fingertips")
    ]


def fig5_group(steps: int, points: int) -> str:
    return f"T{steps}_N{points}"


def fig5_runs(runs: int, seed: int, time_limit: float, baseline_time_limit: float,
              steps: tuple[int, ...], points: tuple[int, ...]) -> list[Run]:
    limits = {"relocation": time_limit, "per_timestep": baseline_time_limit}
    return [
        Run("fig5", fig5_group(t, n), variant, "", seed + i, limits[variant], steps=t, points=n)
        for i in range(runs)
        for t in steps
        for n in points
        for variant in FIG5_VARIANTS
    ]
