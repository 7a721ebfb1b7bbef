"""Pre-flight checks: reject a plan or trajectory before anything moves, naming what is wrong.

Order: identity (the plan belongs to this scenario and robot), the plan itself (``check_plan``:
every check of ``hidex-plan --verify``, so a tampered or broken plan file is refused whatever
made it), free fingers clear of the moving object, reachability of every waypoint, then on the retimed samples — position,
velocity and acceleration limits, the workspace (every sample's fingertips must be
IK-feasible, which catches a joint-space curve leaving the reachable set between
waypoints), the fingertip path deviation, the set-point decimation of a chunked link, and
the link budget. Finger forces beyond the grip are warned of (``force_warnings``).
"""

from __future__ import annotations

import math

import numpy as np

from hidex.errors import HidexError
from hidex.hardware.config import ChunkStream, Grip, RobotConfig
from hidex.hardware.fingertips import OBJECT_MOTION, FingertipPath, normal_force
from hidex.hardware.retiming import POSITION_TOLERANCE, Kinematics, KinematicLimits, RetimingReport, Trajectory
from hidex.plan import Plan
from hidex.robots.base import RobotModel, SceneQueries
from hidex.scenario.model import DDHand, Scenario
from hidex.units import METRES_PER_UNIT
from hidex.search.verify import verify_plan

LIMIT_TOLERANCE = POSITION_TOLERANCE  # absolute, joint units: what retiming keeps to
RATE_TOLERANCE = 1e-6  # relative, on velocity and acceleration limits
FORCE_TOLERANCE = 1e-6  # relative, on the grip's largest force


class PreflightError(HidexError):
    """A plan or trajectory refused before the first frame; the message says which check failed."""


class PlanRefused(PreflightError):
    """A plan that fails the verifier's checks: one line per problem, then the refusal."""

    def __init__(self, source: str, problems: list[str]):
        self.source = source
        self.problems = list(problems)
        count = len(self.problems)
        self.lines = [f"preflight: {source}: {p}" for p in self.problems] + [
            f"preflight: {source}: refused ({count} problem{'s' if count != 1 else ''}, "
            "the checks of hidex-plan --verify); nothing moved"]
        super().__init__("\n".join(self.lines))

    def __reduce__(self):
        return type(self), (self.source, self.problems)


def check_plan(plan: Plan, scenario: Scenario, source: str = "plan") -> None:
    """The plan passes every check of ``hidex-plan --verify`` (``hidex.search.verify.verify_plan``):
    poses, contacts, modes, fingers and the controls the execution acts on; else ``PlanRefused``."""
    problems = verify_plan(plan, scenario)
    if problems:
        raise PlanRefused(source, problems)


def check_identity(plan: Plan, scenario: Scenario, robot_kind: str) -> None:
    if plan.robot != robot_kind:
        raise PreflightError(f"plan: made for robot '{plan.robot}', not '{robot_kind}'")
    if scenario.robot.kind != robot_kind:
        raise PreflightError(f"scenario {scenario.name}: its robot is '{scenario.robot.kind}', not '{robot_kind}'")
    if plan.scenario_hash != scenario.content_hash:
        raise PreflightError(
            f"plan: made for scenario '{plan.scenario_name}' with content hash {plan.scenario_hash[:12]}…, "
            f"but '{scenario.name}' has {scenario.content_hash[:12]}… (re-plan, or pass the scenario it was made for)"
        )
    if plan.units != scenario.units:
        raise PreflightError(f"plan: lengths in '{plan.units}', scenario '{scenario.name}' in '{scenario.units}'")
    if isinstance(scenario.robot, DDHand) and not math.isclose(
        METRES_PER_UNIT[plan.units] * scenario.robot.scale, 1.0, rel_tol=1e-9
    ):
        raise PreflightError(f"scenario {scenario.name}: DDHand scale {scenario.robot.scale:g} does not match "
                             f"units '{plan.units}'")


def force_warnings(plan: Plan, grip: Grip | None) -> list[str]:
    """Fingers planned to press harder than the grip can (commanded at ``grip.max_force`` instead).

    A warning, not a refusal: the planned forces are one balance among those the statics allow,
    and another within the cap may exist (a reference-folder occluded_grasp plan asks 2.4 N of a
    finger and still reaches its goal in physics); where none does, the object slips mid-run.
    """
    if grip is None:  # fingers go onto the planned points and press with no force at all
        return []
    over: dict[int, list[tuple[int, float]]] = {}  # finger -> (step, force) beyond the grip
    for t, step in enumerate(plan.steps):
        holding = zip(plan.steps[t - 1].fingers, step.holding_forces) if t > 0 and step.holding_forces else ()
        for pairs in (zip(step.fingers, step.forces), holding):
            for k, (contact, force) in enumerate(pairs):
                f = 0.0 if contact is None else normal_force(step.pose, contact, force)
                if f > grip.max_force * (1 + FORCE_TOLERANCE):
                    over.setdefault(k, []).append((t, f))
    out = []
    for k, hits in sorted(over.items()):
        steps = sorted({t for t, _ in hits})
        where = f"step {steps[0]}" if len(steps) == 1 else f"{len(steps)} steps from step {steps[0]}"
        out.append(f"finger {k + 1} is planned to press with up to {max(f for _, f in hits):.3g} N ({where}), the "
                   f"grip with at most {grip.max_force:g} N (rig grip.max_force): the object may slip; "
                   f"planner.max_finger_force: {grip.max_force:g} in the scenario plans within it")
    return out


def joint_waypoints(path: FingertipPath, robot: Kinematics) -> np.ndarray:
    """IK of every fingertip waypoint; the first unreachable one is reported with its plan step."""
    ik = robot.inverse_kinematics(path.points)
    if not ik.ok.all():
        k = int(np.argmin(ik.ok))
        what = "relocation" if path.kind[k] else "object motion"
        raise PreflightError(f"plan step {path.step[k]} ({what}, waypoint {k}): unreachable: {ik.reasons[k]}")
    return ik.joints


def check_free_fingers(path: FingertipPath, plan: Plan, robot: RobotModel, scene: SceneQueries | None) -> None:
    """Fingers off the object — parked, or held where a release left them — keep clear of the
    object along its whole planned motion, and of the environment (``free_finger_collides``)."""
    if scene is None:
        return
    metres = METRES_PER_UNIT[plan.units]
    park = getattr(robot, "park_positions", None)
    parked = park() if park is not None else np.full((robot.finger_count, 3), np.nan)
    moving = np.flatnonzero(path.kind == OBJECT_MOTION)
    for k in moving:
        step = int(path.step[k])
        held = plan.steps[max(step - 1, 0)].fingers
        for f in (f for f, c in enumerate(held) if c is None):
            where = path.points[k, f] / metres
            where = parked[f] if not np.isfinite(where).all() else where
            if np.isfinite(where).all() and robot.free_finger_collides(path.object_poses[k], f, where[None], scene)[0]:
                raise PreflightError(f"plan step {step} (object motion, waypoint {k}): free finger {f + 1} at "
                                     f"{np.round(where, 3).tolist()} is in the way of the object or the environment")


def check_samples(
    traj: Trajectory, limits: KinematicLimits, joint_names: tuple[str, ...] = (), kinematics: Kinematics | None = None
) -> None:
    """Every sample within the position, velocity and acceleration limits (and the workspace)."""
    names = joint_names or tuple(f"joint {j}" for j in range(traj.positions.shape[1]))
    checks = (
        ("position", traj.positions, limits.lower - LIMIT_TOLERANCE, limits.upper + LIMIT_TOLERANCE),
        ("velocity", traj.velocities, -limits.velocity * (1 + RATE_TOLERANCE), limits.velocity * (1 + RATE_TOLERANCE)),
        ("acceleration", traj.accelerations, -limits.acceleration * (1 + RATE_TOLERANCE),
         limits.acceleration * (1 + RATE_TOLERANCE)),
    )
    for what, values, lo, hi in checks:
        bad = (values < lo) | (values > hi)
        if bad.any():
            k, j = np.argwhere(bad)[0]
            bound = lo[j] if values[k, j] < lo[j] else hi[j]
            raise PreflightError(f"{names[j]}: {what} {values[k, j]:.6g} at {k / traj.rate_hz:.4f} s exceeds the "
                                 f"limit {bound:.6g}")
    if kinematics is not None:
        ik = kinematics.inverse_kinematics(kinematics.forward_kinematics(traj.positions))
        if not ik.ok.all():
            k = int(np.argmin(ik.ok))
            raise PreflightError(f"workspace: the sample at {k / traj.rate_hz:.4f} s leaves the reachable set: "
                                 f"{ik.reasons[k]}")


def check_deviation(report: RetimingReport) -> None:
    if not report.within_bound:
        raise PreflightError(f"path deviation: the retimed fingertips leave the planned path by "
                             f"{report.max_deviation_m * 1e3:.3f} mm (bound {report.deviation_bound_m * 1e3:.3f} mm) "
                             f"after {report.rounds} repair rounds")


def interpolation_error(traj: Trajectory, interval: int, kinematics: Kinematics | None = None) -> float:
    """Largest difference (m, or joint units without kinematics) between the samples and what a
    device interpolating linearly between every ``interval``-th sample plays."""
    n = len(traj.positions)
    knots = np.arange(0, n + interval - 1, interval)
    knot_pos = traj.positions[np.minimum(knots, n - 1)]
    k = np.arange(n)
    played = np.column_stack([np.interp(k, knots, knot_pos[:, j]) for j in range(traj.positions.shape[1])])
    if kinematics is None:
        return float(np.abs(played - traj.positions).max())
    d = kinematics.forward_kinematics(played) - kinematics.forward_kinematics(traj.positions)
    return float(np.nan_to_num(np.linalg.norm(d, axis=2)).max())


def check_interpolation(traj: Trajectory, config: RobotConfig, kinematics: Kinematics | None) -> float | None:
    """For chunked links: the module's linear interpolation must stay within the deviation bound."""
    if not isinstance(config.stream, ChunkStream):
        return None
    error = interpolation_error(traj, config.stream.waypoint_interval, kinematics)
    bound = config.safety.path_deviation_bound_m
    if kinematics is not None and error > bound:
        raise PreflightError(f"set-point decimation: interpolating every {config.stream.waypoint_interval} ticks "
                             f"moves the fingertips {error * 1e3:.3f} mm (bound {bound * 1e3:.3f} mm); "
                             f"lower stream.waypoint_interval")
    return error
