"""What a run tells the world while it goes: the records, the report, and the ``Listener`` protocol.

Modelled on python-can's ``Listener``: ``execute`` calls every listener it is given, in order,
with what it does — the run starts, targets go out, feedback comes back, events happen, the
run ends with its report. The MCAP log (``run_log.RunLog``), the command line's progress bar
(``hidex.cli.progress``) and the simulation's outcome (``hidex.sim.outcome.OutcomeListener``) are
listeners; so is anything a test or a calibration procedure wants to watch. A listener
overrides what it needs; the base class ignores the rest. The executor knows none of them.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from hidex.hardware.faults import Drill, FaultKind


@dataclass(frozen=True)
class RunStart:
    robot: str  # RobotConfig.kind
    rate_hz: float
    samples: int  # samples to stream (the approach to the start, when there is one, is announced as an event)
    duration_s: float  # planned device time


@dataclass(frozen=True)
class Feedback:
    """One feedback of the device, checked against the target it had just played."""

    index: int  # sample index of that target
    time_s: float  # device time index / rate
    positions: np.ndarray  # (J,) measured; NaN for joints this feedback does not cover
    target: np.ndarray  # (J,) what was commanded for ``index``
    error: float  # the largest |measured − target| (rad or m)
    queue_level: int  # samples queued on the device
    progress: float  # fraction of the stream played, 0–1


@dataclass(frozen=True)
class Event:
    time_s: float  # device time
    level: str  # "info", "warning" or "error"
    name: str  # "start", "approach", "stop", "drill", or the fault kind
    message: str


@dataclass
class Spread:
    """Median and spread of a measured quantity."""

    median: float
    p10: float
    p90: float
    p99: float
    max: float
    count: int

    @staticmethod
    def of(values) -> "Spread | None":
        v = np.asarray(values, dtype=float)
        if v.size == 0:
            return None
        q = np.percentile(v, [50, 10, 90, 99])
        return Spread(*(float(x) for x in q), float(v.max()), int(v.size))


@dataclass
class RunReport:
    robot: str
    control_rate_hz: float
    frames_sent: int = 0
    deadline_misses: int = 0
    duration_s: float = 0.0  # device time played
    planned_duration_s: float = 0.0
    wall_time_s: float = 0.0
    samples_sent: int = 0
    samples_played: int = 0
    max_joint_tracking_error: float | None = None
    object_final_position_error: float | None = None  # needs physics (sim) or sensing (hardware)
    object_final_rotation_error_rad: float | None = None
    reached_goal: bool | None = None
    fault: FaultKind | None = None
    message: str = "completed"
    injected_fault: Drill | None = None
    link_errors: int = 0
    queue_slack_s: float = 0.0  # how long the host may stall before a real-time device's queue runs dry
    host_stalls_over_slack: int = 0  # host loop gaps longer than that (each an underrun risk on hardware)
    host_loop_interval_s: Spread | None = None
    queue_level: Spread | None = None

    def to_json(self) -> dict:
        return asdict(self)


class Listener:
    """Receives a run as it happens; every method is optional (the defaults do nothing)."""

    def on_start(self, start: RunStart) -> None:
        """The driver is open; the device is reset next and the stream begins."""

    def on_targets(self, first_index: int, positions: np.ndarray) -> None:
        """Samples ``first_index`` … ``first_index + len(positions) − 1`` went to the device."""

    def on_feedback(self, feedback: Feedback) -> None:
        """The device reported where its joints are."""

    def on_event(self, event: Event) -> None:
        """Something worth a line in the log: the start, the approach, a stop, a drill, a fault."""

    def on_end(self, report: RunReport) -> None:
        """The run is over, however it ended; ``report`` is final."""


class ProgressListener(Listener):
    """Shows the run on a progress bar: ``bar(fraction)`` at each feedback, ``bar.close()`` at the end
    (``hidex.progress.ProgressBar``, or any object with those two)."""

    def __init__(self, bar) -> None:
        self.bar = bar

    def on_feedback(self, feedback: Feedback) -> None:
        self.bar(feedback.progress)

    def on_end(self, report: RunReport) -> None:
        self.bar.close()
