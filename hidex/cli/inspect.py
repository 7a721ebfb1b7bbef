"""``hidex-inspect``: what the planner sees at a pose — the contacts and their contact modes.

    hidex-inspect SCENARIO [--pose x y z qx qy qz qw] [--sliding] [--json]

Contacts are printed in the world frame with normals pointing into the object and signed
distances (positive = separated, negative = penetrating); modes list 0 = contacting,
1 = separating per contact, in the contacts' order. ``--json`` prints
``{"pose": […], "contacts": [{"point", "normal", "distance"}, …], "cs_modes": […], "full_modes": […]}``
(``full_modes`` only with ``--sliding``).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

import numpy as np

from hidex.cli.common import add_scenario_argument, load_scenario, run_cli
from hidex.cli.plan import summary
from hidex.contact.modes import cs_modes, full_modes
from hidex.errors import HidexError
from hidex.scenario.working_units import contacts_in, in_working_units, pose_in
from hidex.scene import Scene


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hidex-inspect", description="Show the contacts and contact modes at a pose.")
    add_scenario_argument(parser)
    parser.add_argument("--pose", nargs=7, type=float, metavar=("X", "Y", "Z", "QX", "QY", "QZ", "QW"),
                        help="object pose (default: the scenario's start pose)")
    parser.add_argument("--sliding", action="store_true",
                        help="also list the full modes: every sticking/sliding pattern of every cs mode")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    return parser


def parse_pose(values: Sequence[float]) -> np.ndarray:
    pose = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(pose)):
        raise HidexError("--pose: every number must be finite")
    n = float(np.linalg.norm(pose[3:]))
    if n < 1e-9:
        raise HidexError("--pose: the quaternion (qx qy qz qw) has zero length")
    pose[3:] /= n
    return pose


def run(args: argparse.Namespace) -> int:
    scenario = load_scenario(args)
    pose = scenario.start if args.pose is None else parse_pose(args.pose)
    working = in_working_units(scenario)  # contacts as the planner finds them
    working_pose = pose_in(pose, scenario.units, working.units)
    contacts = Scene.from_scenario(working).contacts(working_pose)
    modes = cs_modes(contacts)
    report: dict = {"pose": [float(v) for v in pose],
                    "contacts": contacts_in(contacts.to_json(working_pose), working.units, scenario.units),
                    "cs_modes": [list(m) for m in modes]}
    if args.sliding:
        report["full_modes"] = [list(m) for m in full_modes(contacts, enumerate_sliding=True)]
    if args.json:
        print(json.dumps(report))
        return 0
    print(summary(scenario))
    print(f"pose {' '.join(f'{v:g}' for v in pose)}: {len(contacts)} contacts")
    for i, c in enumerate(report["contacts"]):
        part = scenario.environment[int(contacts.parts[i])].name
        point = " ".join(f"{v:9.4g}" for v in c["point"])
        normal = " ".join(f"{v:7.4f}" for v in c["normal"])
        print(f"  {i:2d}  {part:<12}  point {point}   normal {normal}   distance {c['distance']:+.2e}")
    print(f"{len(modes)} contact modes (0 contacting, 1 separating):")
    for m in modes:
        print("  " + "".join(str(v) for v in m))
    if args.sliding:
        print(f"{len(report['full_modes'])} full modes (cs part, then per contact the tangential sliding signs)")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    return run_cli(build_parser(), run, argv)


if __name__ == "__main__":
    sys.exit(main())
