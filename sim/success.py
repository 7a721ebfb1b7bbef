"""Open-loop success table: plan each robot task with several seeds, execute every plan in physics.

    python -m hidex.sim.success [--tasks occluded_grasp passage_2 ...] [--seeds 10] [--first-seed 0]
                                [--time-limit S] [--plan-dir DIR] [--saved-only] [--jobs 2] [--json table.json]
                                [--rod-spheres N] [--trials N [--perturb-friction F] [--perturb-mass M]]
                                [--rehearse N [--attempts K]]

Each run is the whole stack of ``hidex-run --sim``: plan → fingertips → IK → retiming →
protocol (virtual CAN FD / pty serial) → pybullet. A run that does not reach the goal is
counted under its cause: ``no plan`` (the planner found none), ``not executable`` (the
execution stack refused the plan before anything moved), ``fault: …`` (the run stopped),
or the physics diagnosis of ``hidex.sim.outcome`` (slip, lost contact, collision, drift).
``--plan-dir`` keeps the plans (``<task>-<seed>.json``) and reuses them on the next call;
``--saved-only`` re-executes the saved plans without planning (a seed without one: ``no plan``).
``--trials N`` runs every plan again in N worlds with friction and mass drawn around the
scenario's (``hidex.sim.perturb``; the worlds of seed s are drawn from s) and adds their count.
``--rehearse N`` first chooses each seed's plan as ``hidex-run --rehearse N`` does
(``hidex.sim.rehearse``: the nominal world and N perturbed ones, replanning with derived seeds);
the nominal run then only repeats a rehearsal run, and the trials' worlds are held out from it.
With ``--plan-dir`` every attempt's plan is kept under its own planner seed.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from hidex.errors import HidexError
from hidex.scenario import load
from hidex.sim.forked import default_workers
from hidex.sim.perturb import Perturbation, draws, run_trials, summary, wilson
from hidex.sim.perturb import add_arguments as add_trial_arguments
from hidex.sim.rehearse import DEFAULT_ATTEMPTS, Rehearsal, planner, rehearse, simulated

DDHAND_TASKS = ("occluded_grasp", "cube_reorient", "flip_pinch", "peg_in_hole_side", "peg_in_hole_upward")
DELTA_TASKS = ("passage_2", "passage_6", "planar_reorient_5", "planar_reorient_6")


def run_one(task: str, seed: int, time_limit: float | None, plan_dir: Path | None, saved_only: bool = False,
            rod_spheres: int | None = None, trials: int = 0, spread: Perturbation = Perturbation(),
            rehearsal: Rehearsal | None = None, workers: int = 1) -> dict:
    """One seed of one task, end to end; a dict row of the table (never raises for a failed run).

    ``saved_only``: execute the plan saved in ``plan_dir`` only, never plan. ``rod_spheres``: the
    DDHand's rods as that many spheres (0: cylinders; None: ``ServoGains``' default chain). ``trials``:
    that many more runs in worlds drawn with ``spread`` (row ``robustness``). ``rehearsal``:
    the plan is the one ``hidex.sim.rehearse`` chooses (row ``rehearsal``). ``workers``: worlds
    simulated at once, in the rehearsal and the trials.
    """
    from hidex.hardware.config import default_config
    from hidex.hardware.prepare import prepare_plan
    from hidex.plan import Plan
    from hidex.robots import make_robot
    from hidex.scene.scene import Scene
    from hidex.sim.outcome import judge
    from hidex.sim.simulation import SimSettings, simulate

    scenario = load(task)
    row = {"task": task, "seed": seed, "reached_goal": False}
    plan_fresh = planner(scenario, time_limit)

    def plan_for(planner_seed: int) -> Plan | str:
        """The plan saved in ``plan_dir`` under this planner seed, else a new one (saved there)."""
        cached = plan_dir / f"{task}-{planner_seed}.json" if plan_dir is not None else None
        if cached is not None and cached.exists():
            return Plan.read(cached)
        if saved_only:
            return "no saved plan"
        planned = plan_fresh(planner_seed)
        if cached is not None and not isinstance(planned, str):
            planned.write(cached)
        return planned

    robot = make_robot(scenario)
    config = default_config(scenario.robot.kind)
    settings = SimSettings()
    if rod_spheres is not None:
        settings = dataclasses.replace(settings, hand=dataclasses.replace(settings.hand, rod_spheres=rod_spheres))
    if rehearsal is not None:
        checked = rehearse(plan_for, simulated(scenario, config, robot, config.grip, settings=settings), seed,
                           rehearsal, workers)
        row["rehearsal"] = checked.to_json()
        if checked.plan is None:
            planned = any(a.plan is not None for a in checked.attempts)
            return {**row, "cause": "not executable" if planned else "no plan", "detail": checked.describe()}
        plan = checked.plan
    else:
        plan = plan_for(seed)
        if isinstance(plan, str):
            return {**row, "cause": "no plan", "detail": plan}
    try:
        prepared = prepare_plan(plan, scenario, robot, config, Scene.from_scenario(scenario), config.grip)
    except HidexError as exc:
        return {**row, "cause": "not executable", "detail": str(exc)}
    run = simulate(prepared, scenario, config, robot, settings=settings)
    outcome = judge(run.report, run.recording, prepared, plan, scenario)
    row = {**row, **outcome.to_json(), "cause": outcome.failure or "reached", "detail": run.report.message,
           "real_time_factor": run.real_time_factor, "duration_s": run.report.duration_s,
           "max_joint_tracking_error": run.report.max_joint_tracking_error}
    if trials:
        rows = run_trials(prepared, plan, scenario, config, robot, draws(spread, trials, seed), settings=settings,
                          workers=workers)
        row["robustness"] = summary(rows, spread, seed)
    return row


def table(rows: list[dict]) -> str:
    """Markdown: per task the runs, the fraction that reached the goal with its 95 % Wilson interval,
    and the causes of the others. The interval says how far a count of a few seeds can be trusted:
    8 of 10 is anything from 49 % to 94 %, so two planners 8/10 and 6/10 apart are not told apart."""
    perturbed = any("robustness" in r for r in rows)
    rehearsed = any("rehearsal" in r for r in rows)
    lines = ["| task | runs | reached goal | 95 % interval | failures (cause: count) |"
             + (" perturbed worlds: reached | plans reaching in all |" if perturbed else "")
             + (" rehearsals passed | plans made |" if rehearsed else ""),
             "| --- | --- | --- | --- | --- |" + (" --- | --- |" if perturbed else "")
             + (" --- | --- |" if rehearsed else "")]
    for task in dict.fromkeys(r["task"] for r in rows):
        mine = [r for r in rows if r["task"] == task]
        reached = sum(r["reached_goal"] for r in mine)
        causes = Counter(r["cause"] for r in mine if not r["reached_goal"])
        why = ", ".join(f"{c}: {n}" for c, n in causes.most_common()) or "—"
        line = f"| {task} | {len(mine)} | {_count(reached, len(mine))} | {_interval(reached, len(mine))} | {why} |"
        if perturbed:
            trials = [r["robustness"] for r in mine if "robustness" in r]
            hit, runs = sum(t["reached"] for t in trials), sum(t["runs"] for t in trials)
            every = sum(t["reached"] == t["runs"] for t in trials)
            line += f" {_count(hit, runs)}, {_interval(hit, runs)} | {every}/{len(mine)} |"
        if rehearsed:
            checks = [r["rehearsal"] for r in mine if "rehearsal" in r]
            made = sum(len(c["attempts"]) for c in checks)
            line += f" {sum(c['passed'] for c in checks)}/{len(mine)} | {made} |"
        lines.append(line)
    return "\n".join(lines)


def _count(k: int, n: int) -> str:
    return f"{k}/{n} ({k / n:.0%})" if n else "—"


def _interval(k: int, n: int) -> str:
    if not n:
        return "—"
    low, high = wilson(k, n)
    return f"{low:.0%}–{high:.0%}"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m hidex.sim.success", description=__doc__.splitlines()[0])
    p.add_argument("--tasks", nargs="+", default=list(DDHAND_TASKS + DELTA_TASKS))
    p.add_argument("--seeds", type=int, default=10, help="seeds per task: FIRST .. FIRST+N-1")
    p.add_argument("--first-seed", type=int, default=0, metavar="FIRST", help="the first seed (default 0)")
    p.add_argument("--time-limit", type=float, default=None,
                   help="planning safety cap per seed (s; default: the planner's); the search is budgeted in rollouts")
    p.add_argument("--plan-dir", type=Path, help="keep and reuse plans here")
    p.add_argument("--saved-only", action="store_true", help="execute the plans saved in --plan-dir only, never plan")
    p.add_argument("--jobs", type=int, default=1, help="runs in parallel (processes)")
    p.add_argument("--json", type=Path, help="also write every run's row here")
    p.add_argument("--rod-spheres", type=int, default=None, metavar="N",
                   help="DDHand rods as N spheres (default: the simulation's 9; 0: pybullet cylinders, which "
                        "over-press; docs/simulation.md)")
    add_trial_arguments(p)
    p.add_argument("--rehearse", type=int, metavar="N",
                   help="choose each seed's plan as hidex-run --rehearse N does (then the trials are held out)")
    p.add_argument("--attempts", type=int, default=DEFAULT_ATTEMPTS, metavar="K",
                   help=f"with --rehearse: plans tried per seed at most (default {DEFAULT_ATTEMPTS})")
    args = p.parse_args(argv)
    if args.saved_only and args.plan_dir is None:
        p.error("--saved-only needs --plan-dir")
    if args.plan_dir is not None and args.plan_dir.exists() and not args.plan_dir.is_dir():
        p.error(f"--plan-dir {args.plan_dir} is a file, not a folder")
    if args.rod_spheres is not None and args.rod_spheres < 0:
        p.error("--rod-spheres must be 0 (cylinders) or a positive count")
    if args.trials < 0:
        p.error("--trials must be a count ≥ 0")
    if args.rehearse is not None and args.rehearse < 0:
        p.error("--rehearse must be a count ≥ 0 of perturbed worlds")
    if args.attempts < 1:
        p.error("--attempts must be a count ≥ 1")
    try:
        spread = Perturbation(args.perturb_friction, args.perturb_mass)
        rehearsal = None if args.rehearse is None else Rehearsal(args.rehearse, args.attempts, spread)
        for task in args.tasks:  # every name is checked before the first run, not in a worker
            load(task)
    except HidexError as error:
        print(f"error: {error}", file=sys.stderr)
        return error.exit_code
    if args.plan_dir is not None:
        args.plan_dir.mkdir(parents=True, exist_ok=True)
    work = [(t, s, args.time_limit, args.plan_dir, args.saved_only, args.rod_spheres, args.trials, spread,
             None if rehearsal is None else dataclasses.replace(rehearsal, seed=s),
             default_workers() if args.jobs == 1 else 1)  # parallel sweeps already use the cores
            for t in args.tasks for s in range(args.first_seed, args.first_seed + args.seeds)]
    rows = []
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        for row in pool.map(run_one, *zip(*work)):
            rows.append(row)
            trials = row.get("robustness")
            more = f" (perturbed: {trials['reached']}/{trials['runs']})" if trials else ""
            if "rehearsal" in row:
                check = row["rehearsal"]
                more += f" (rehearsal passed: {check['passed']}, {len(check['attempts'])} plans)"
            print(f"{row['task']} seed {row['seed']}: {row['cause']}{more}", file=sys.stderr, flush=True)
            if args.json is not None:  # after every run, so an interrupted sweep keeps what it did
                args.json.write_text(json.dumps(rows, indent=1, default=str) + "\n")
    print(table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
