"""What miscalibration does: a plan streamed with one rig's calibration to mock devices whose truth is another.

The host prepares the plan exactly as ``hidex-run --hardware`` would with the rig it believes
(``calibrated_robot``), streams it through the real driver to the mock peers, and every
feedback is judged twice: where the host believes the fingertips are (the believed rig's
forward kinematics of the reading) and where they really are (the truth's kinematics of the
physical joints). Their distance is the fingertip error open-loop execution would suffer; at
the first planned sample it is the start error the paper bounds (1 mm DDHand, 2 cm delta).
The peers here have first-order joints, no physics: the object's fate needs the pybullet
backend (``hidex.sim``), which can be passed the same truth through ``Encoders``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hidex.calibration.adapter import calibrated_robot
from hidex.calibration.kinematics import rig_kinematics, world_points
from hidex.calibration.mock import mock_rig, sim_config
from hidex.hardware.rig_model import RigCalibration
from hidex.hardware.config import RobotConfig
from hidex.hardware.executor import RunReport, execute
from hidex.hardware.listener import Feedback, Listener
from hidex.hardware.prepare import prepare_plan
from hidex.plan import Plan
from hidex.scenario.model import Scenario
from hidex.scene.scene import Scene


class FeedbackRecorder(Listener):
    """A listener of the run keeping only the feedback (index and readings)."""

    def __init__(self) -> None:
        self.index: list[int] = []
        self.readings: list[np.ndarray] = []

    def on_feedback(self, feedback: Feedback) -> None:
        self.index.append(feedback.index)
        self.readings.append(np.asarray(feedback.positions, dtype=float).copy())


@dataclass(frozen=True)
class ExecutionError:
    start_error_m: float  # at the plan's first sample: believed vs true fingertips (max over fingers)
    max_error_m: float  # over every feedback of the run
    median_error_m: float
    feedback_samples: int
    tolerance_m: float
    report: RunReport

    @property
    def within_tolerance(self) -> bool:
        return self.max_error_m <= self.tolerance_m


def execution_error(plan: Plan, scenario: Scenario, config: RobotConfig, believed: RigCalibration,
                    truth: RigCalibration) -> ExecutionError:
    robot = calibrated_robot(scenario, believed)
    prepared = prepare_plan(plan, scenario, robot, config, Scene.from_scenario(scenario))
    robots = robot.finger_count if truth.kind == "delta_array" else None
    true_kin = rig_kinematics(truth, robots)
    true_map = true_kin.joint_map
    frames = true_kin.frame_poses()

    def true_tips(drive_joints: np.ndarray) -> np.ndarray:
        physical = true_map.to_model(drive_joints)
        return world_points(true_kin, frames, true_kin.local_fk(physical))

    def errors(drive_joints: np.ndarray) -> np.ndarray:
        return np.nanmax(np.linalg.norm(robot.forward_kinematics(drive_joints) - true_tips(drive_joints), axis=2), axis=1)

    recorder = FeedbackRecorder()
    config = sim_config(config)
    with mock_rig(config, truth, robots, 0.0, np.random.default_rng(0), prepared.trajectory.positions[0]) as mock:
        report = execute(prepared, mock.driver, [recorder], config=config)
    along = errors(np.array(recorder.readings)) if recorder.readings else np.zeros(0)
    start = float(errors(prepared.trajectory.positions[:1])[0])
    return ExecutionError(start, float(along.max(initial=start)), float(np.median(along)) if along.size else start,
                          len(along), believed.tolerance_m, report)
