"""Did the object reach the goal, and if not, why: the physics outcome of a simulated run.

Reached: the scenario's own goal test, its pose metric (L·w_t·‖Δp‖ + w_r·θ, scenario units)
to the goal pose within the goal tolerance. Errors are also reported in SI (metres, radians).
Diagnosis: along the run the simulated object is compared with the plan's object pose at the
same device time; where the deviation last rose above the tolerance for good (a brief
excursion the object came back from is not the cause of the miss) the run is classified:

- ``fault: <kind>`` — the executor stopped (tracking error, link, ...), prefixed with the
  physics cause below when the object had already left the plan;
- ``collision`` — a robot body pressed on the environment, or a finger the plan has free
  touched the object;
- ``lost contact`` — a finger the plan has on the object was not touching it;
- ``slip`` — every planned finger touched the object, which moved away from the plan anyway;
- ``drift`` — the object ended within tolerance of the plan but outside the goal.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

import numpy as np

from hidex.geometry.pose import PoseMetric, rotation_angle
from hidex.hardware.listener import Listener, RunReport
from hidex.hardware.prepare import PreparedRun
from hidex.plan import Plan
from hidex.scenario.model import Scenario

if TYPE_CHECKING:
    from hidex.sim.simulation import Recording


@dataclass
class PhysicsOutcome:
    object_final_pose: list[float]  # scenario units
    object_final_position_error: float  # metres, to the goal
    object_final_rotation_error_rad: float
    goal_metric: float  # the scenario's pose metric to the goal (scenario units)
    goal_tolerance: float
    reached_goal: bool
    plan_final_metric: float  # how far the plan itself ends from the goal
    max_plan_deviation: float  # largest metric between the simulated object and the plan along the run
    failure: str | None  # None when reached
    failure_time_s: float | None
    failure_step: int | None  # plan step the run was executing then

    def to_json(self) -> dict:
        return asdict(self)

    def report_fields(self) -> dict:
        """The run report's outcome fields (``RunReport.object_final_position_error`` …) from this outcome."""
        return {"object_final_position_error": self.object_final_position_error,
                "object_final_rotation_error_rad": self.object_final_rotation_error_rad,
                "reached_goal": self.reached_goal}


class OutcomeListener(Listener):
    """Judges a simulated run when it ends (``judge``): ``outcome`` is then the ``PhysicsOutcome``."""

    def __init__(self, recording: "Recording", prepared: PreparedRun, plan: Plan, scenario: Scenario):
        self.recording, self.prepared, self.plan, self.scenario = recording, prepared, plan, scenario
        self.outcome: PhysicsOutcome | None = None

    def on_end(self, report: RunReport) -> None:
        self.outcome = judge(report, self.recording, self.prepared, self.plan, self.scenario)


def scenario_metric(scenario: Scenario) -> PoseMetric:
    o = scenario.planner
    return PoseMetric(o.characteristic_length, o.rrt.weight_translation, o.rrt.weight_rotation)


def _planned_at(prepared: PreparedRun, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The plan's object pose and step at each device time (held during relocations)."""
    path = prepared.fingertips
    waypoint_times = prepared.trajectory.waypoint_times
    k = np.clip(np.searchsorted(waypoint_times, times, side="right") - 1, 0, len(path.object_poses) - 1)
    return path.object_poses[k], path.step[k]


def judge(run_report: RunReport, recording: Recording, prepared: PreparedRun, plan: Plan,
          scenario: Scenario) -> PhysicsOutcome:
    """The outcome of one simulated run of ``plan`` (the device's clock starts with the plan)."""
    metric = scenario_metric(scenario)
    goal = scenario.goal
    poses = np.array(recording.object_poses) if recording.object_poses else scenario.start[None]
    final = poses[-1]
    metres = scenario.metres_per_unit
    goal_metric = metric(final, goal.pose)
    reached = goal_metric <= goal.tolerance and run_report.fault is None
    times = np.asarray(recording.times, dtype=float)
    planned, steps = _planned_at(prepared, times) if len(times) else (poses, np.zeros(len(poses), int))
    deviation = np.array([metric(a, b) for a, b in zip(poses, planned)]) if len(times) else np.zeros(1)
    failure, when, step = None, None, None
    if not reached:
        failure, index = _diagnose(run_report, recording, plan, deviation, steps, goal.tolerance)
        if index is not None:
            when, step = float(times[index]), int(steps[index])
    return PhysicsOutcome(
        object_final_pose=[float(x) for x in final],
        object_final_position_error=float(np.linalg.norm(final[:3] - goal.pose[:3]) * metres),
        object_final_rotation_error_rad=float(rotation_angle(final[3:], goal.pose[3:])),
        goal_metric=float(goal_metric), goal_tolerance=float(goal.tolerance), reached_goal=bool(reached),
        plan_final_metric=float(metric(plan.steps[-1].pose, goal.pose)),
        max_plan_deviation=float(deviation.max()), failure=failure, failure_time_s=when, failure_step=step)


def _diagnose(report: RunReport, recording: Recording, plan: Plan, deviation: np.ndarray, steps: np.ndarray,
              tolerance: float) -> tuple[str, int | None]:
    """The cause of a miss; a fault also names what the physics did before it (the fault is often a symptom)."""
    cause, index = _physics_cause(recording, plan, deviation, steps, tolerance)
    if report.fault is None:
        return cause, index
    return (f"fault: {report.fault}" if cause == "drift" else f"{cause}, then fault: {report.fault}"), index


def _physics_cause(recording: Recording, plan: Plan, deviation: np.ndarray, steps: np.ndarray,
                   tolerance: float) -> tuple[str, int | None]:
    within = np.flatnonzero(deviation <= tolerance)
    if within.size and within[-1] == len(deviation) - 1:
        return "drift", None  # it ended on the plan: the plan itself ends too far from the goal
    i = int(within[-1]) + 1 if within.size else 0  # where it left the plan for good
    window = range(max(0, i - 10), i + 1)  # the samples leading up to it
    if any(recording.robot_hits_environment[j] for j in window):
        return "collision", i
    step = int(steps[i])
    held = plan.steps[max(0, step - 1)].fingers if step > 0 else plan.steps[0].fingers
    for j in window:
        for finger, contact in enumerate(held):
            if contact is None and recording.touching[j][finger]:
                return f"collision (free finger {finger + 1} on the object)", i
    for j in window:
        for finger, contact in enumerate(held):
            if contact is not None and not recording.touching[j][finger]:
                return f"lost contact (finger {finger + 1})", i
    return "slip", i

