"""Stream a retimed joint trajectory through a driver, watch it, and stop safely on any fault.

The host streams ahead into the device's queue (flow control by credits), checks every
feedback against the target the device just played (tracking watchdog), aborts when
feedback stops (feedback watchdog), brakes the device on a fault, and turns SIGINT/SIGTERM
into a controlled stop: the plan is cut, a jerk-limited stop is appended and the device
plays it out. Every outcome ends with a report, an event in the log and the log closed.
"""

from __future__ import annotations

import os
import signal
import threading
import time
from dataclasses import asdict, dataclass
from typing import Callable

import numpy as np

from hidex.errors import HidexError
from hidex.hardware import faults as F
from hidex.hardware.config import RobotConfig, stream_slack_s
from hidex.hardware.driver import Driver
from hidex.hardware.faults import ExecutionFault, Injection
from hidex.hardware.retiming import KinematicLimits, Trajectory, stop_samples
from hidex.hardware.run_log import RunLog

MAX_BATCH = 240  # samples sent per loop iteration at most (20 ms at 12 kHz; keeps feedback checks frequent)
RESET_TIMEOUT_S = 2.0
SILENCE_DRILL_S = 1.5  # how long the host-silent drill keeps the host silent (wall clock, > the sim's grace)
START_TOLERANCE = 1e-3  # rad or m: measured start farther than this from the stream's start is refused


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
    fault: str | None = None
    message: str = "completed"
    injected_fault: str | None = None
    link_errors: int = 0
    queue_slack_s: float = 0.0  # how long the host may stall before a real-time device's queue runs dry
    host_stalls_over_slack: int = 0  # host loop gaps longer than that (each an underrun risk on hardware)
    host_loop_interval_s: Spread | None = None
    queue_level: Spread | None = None

    def to_json(self) -> dict:
        return asdict(self)


class _StopRequest:
    """SIGINT/SIGTERM set a flag the loop polls; handlers are restored afterwards."""

    def __init__(self) -> None:
        self.signal: int | None = None
        self._old: dict[int, object] = {}

    def __enter__(self) -> "_StopRequest":
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._old[sig] = signal.signal(sig, self._handle)
        return self

    def _handle(self, signum, frame) -> None:
        self.signal = signum

    def __exit__(self, *exc) -> None:
        for sig, old in self._old.items():
            signal.signal(sig, old)


class Executor:
    def __init__(
        self,
        driver: Driver,
        trajectory: Trajectory,
        config: RobotConfig,
        limits: KinematicLimits,
        log: RunLog | None = None,
        injection: Injection | None = None,
        progress: Callable[[float], None] | None = None,
        approach: Callable[[np.ndarray], Trajectory] | None = None,
        silence_drill_s: float = SILENCE_DRILL_S,
    ):
        self.driver = driver
        self.trajectory = trajectory
        self.config = config
        self.limits = limits
        self.log = log
        self.injection = injection
        self.progress = progress
        self.approach = approach
        self.silence_drill_s = silence_drill_s
        self.rate = config.control_rate_hz
        if abs(trajectory.rate_hz - self.rate) > 1e-9:
            raise ValueError(f"trajectory sampled at {trajectory.rate_hz} Hz, robot runs at {self.rate} Hz")
        n = len(trajectory.positions)
        self._inject_tick = injection.tick(self.rate, trajectory.duration) if injection else None
        self.stream = trajectory.positions
        self.velocities, self.accelerations = trajectory.velocities, trajectory.accelerations
        self.end = n - 1
        self.report = RunReport(config.kind, self.rate, planned_duration_s=trajectory.duration,
                                injected_fault=injection.kind if injection else None)

    # ---- the run ---------------------------------------------------------------------------
    def run(self) -> RunReport:
        started = time.monotonic()
        self._intervals: list[float] = []
        self._levels: list[int] = []
        self._max_error = 0.0
        self._played = -1
        self._muted = False
        self._muted_since: float | None = None
        try:
            with _StopRequest() as stop, self.driver:
                self._event("info", "start", f"streaming {len(self.stream)} samples at {self.rate:g} Hz")
                try:
                    self._stream(stop)
                except ExecutionFault as fault:
                    if fault.kind != F.INTERRUPTED:
                        self.driver.brake()
                    raise
                finally:
                    self._snapshot()
        except ExecutionFault as fault:
            self.report.fault, self.report.message = fault.kind, fault.message
            self._event("error", fault.kind, fault.message)
        finally:
            self._finish_report(started)
            if self.log is not None:
                self.log.report(self._played / self.rate if self._played > 0 else 0.0, self.report.to_json())
        return self.report

    def _stream(self, stop: _StopRequest) -> None:
        d = self.driver
        measured = d.reset(RESET_TIMEOUT_S)
        offset = float(np.abs(measured - self.stream[0]).max())
        if offset > START_TOLERANCE:
            if self.approach is None:
                raise ExecutionFault(F.DEVICE_FAULT, f"the robot is {offset:.4g} away from the trajectory start "
                                                     f"(tolerance {START_TOLERANCE:g}); move it to the start first")
            try:
                lead_in = self.approach(measured)
            except HidexError as exc:
                raise ExecutionFault(F.PREFLIGHT, str(exc)) from None
            self._prepend(lead_in)
        sent = self._send(0, d.credits())
        d.start()
        finished = stopping = False
        finished_at = 0.0
        last_loop = time.perf_counter()
        while True:
            now = time.perf_counter()
            self._intervals.append(now - last_loop)
            last_loop = now
            if stop.signal is not None and not stopping:
                stopping = True
                sent = self._controlled_stop(sent, stop.signal)
                finished = False
            for fb in d.receive(0.0 if (d.credits() and sent <= self.end) else 0.001):
                self._check_feedback(fb)
            health = d.health()
            self._played = max(self._played, health.played)
            if self._muted_since is not None:
                self._end_silence_drill()
            elif health.feedback_age_s > self.config.safety.feedback_timeout_s:
                raise ExecutionFault(F.DEVICE_SILENT, f"no feedback from the {self.config.kind} for "
                                                      f"{health.feedback_age_s:.3f} s (watchdog "
                                                      f"{self.config.safety.feedback_timeout_s:g} s)")
            if health.state == "fault":
                raise ExecutionFault(F.DEVICE_FAULT, f"the {self.config.kind} reports a fault")
            if finished and health.state == "done" and health.played >= self.end:
                break
            self._drills(sent)
            if sent <= self.end:
                sent = self._send(sent, min(d.credits(), MAX_BATCH))
            elif not finished:
                d.finish(self.end)
                finished, finished_at = True, time.monotonic()
            elif time.monotonic() - finished_at > self.config.safety.done_timeout_s:
                raise ExecutionFault(F.DEVICE_FAULT, f"the {self.config.kind} did not report the end of the stream "
                                                     f"within {self.config.safety.done_timeout_s:g} s")
            if self.progress is not None:
                self.progress(max(self._played, 0) / max(self.end, 1))
        if stopping:
            name = signal.Signals(stop.signal).name
            raise ExecutionFault(F.INTERRUPTED, f"{name}: stopped under control after "
                                                f"{self._played / self.rate:.3f} s of {self.trajectory.duration:.3f} s")

    def _prepend(self, lead_in: Trajectory) -> None:
        """Play ``lead_in`` (the approach to the start) before the trajectory."""
        n = len(lead_in.positions)
        self.stream = np.concatenate((lead_in.positions, self.stream))
        self.velocities = np.concatenate((lead_in.velocities, self.velocities))
        self.accelerations = np.concatenate((lead_in.accelerations, self.accelerations))
        self.end += n
        if self._inject_tick is not None:
            self._inject_tick += n
        self._event("info", "approach", f"approaching the start: {n / self.rate:.3f} s")

    def _send(self, first: int, count: int) -> int:
        count = min(count, self.end + 1 - first)
        if count <= 0 or self._muted:
            return first
        block = self.stream[first : first + count]
        self.driver.send(first, block)
        self.report.samples_sent = first + count
        if self.log is not None:
            self.log.targets(first, block)
        return first + count

    def _check_feedback(self, fb) -> None:
        if fb.index < 0:
            return
        target = self.stream[min(fb.index, self.end)]
        diff = np.abs(fb.positions - target)  # NaN for joints this feedback does not cover
        error = float(np.nanmax(diff))
        self._max_error = max(self._max_error, error)
        self._levels.append(fb.queue_level)
        self._played = max(self._played, fb.index)
        if self.log is not None:
            self.log.feedback(fb.index, fb.positions, target, error, fb.queue_level)
        bound = self.config.safety.tracking_error_bound
        if error > bound:
            joint = int(np.nanargmax(diff))
            raise ExecutionFault(F.TRACKING_ERROR, f"joint {joint} is {error:.4g} from its target at "
                                                   f"{fb.index / self.rate:.3f} s (bound {bound:g}); braked")

    def _controlled_stop(self, sent: int, signum: int) -> int:
        """Cut the stream after the last sample sent and append the fastest jerk-limited stop."""
        name = signal.Signals(signum).name
        self._event("warning", "stop", f"{name} received: stopping under control")
        last = sent - 1
        tail = stop_samples(self.stream[last], self.velocities[last], self.accelerations[last], self.limits, self.rate)
        if len(tail) and (np.any(tail < self.limits.lower) or np.any(tail > self.limits.upper)):
            # Braking here would cross a position limit: finish the current segment instead.
            rest = np.flatnonzero(np.abs(self.velocities[sent:]).max(axis=1) < 1e-9)
            tail = self.stream[sent : sent + (rest[0] + 1 if rest.size else 0)]
        self.stream = np.concatenate((self.stream[:sent], tail))
        self.end = len(self.stream) - 1
        self._inject_tick = None
        return sent

    def _drills(self, sent: int) -> None:
        """Host-side fault drills (simulation only): a host that hangs, an operator's Ctrl-C."""
        if self._inject_tick is None or self.injection is None:
            return
        kind = self.injection.kind
        if kind == "host-silent" and sent >= self._inject_tick and not self._muted:
            self._muted = True
            self._muted_since = time.monotonic()
            self.driver.mute()
            self._event("warning", "drill", "host-silent: the host stops sending")
        elif kind == "sigint" and self._played >= self._inject_tick:
            self._inject_tick = None
            os.kill(os.getpid(), signal.SIGINT)

    def _end_silence_drill(self) -> None:
        """A silent host hears only what the device volunteers; after the drill, ask the device."""
        if time.monotonic() - self._muted_since < self.silence_drill_s + self.config.safety.device_watchdog_s:
            return
        self._muted_since = None
        self.driver.unmute()
        self.driver.receive(0.05)  # raises the device's fault (host-silent) if it braked
        raise ExecutionFault(F.DEVICE_FAULT, f"host-silent drill: the {self.config.kind} did not brake after "
                                             f"{self.silence_drill_s:g} s of host silence")

    # ---- reporting -------------------------------------------------------------------------
    def _event(self, level: str, name: str, message: str) -> None:
        if self.log is not None:
            self.log.event(max(self._played, 0) / self.rate, level, name, message)

    def _finish_report(self, started: float) -> None:
        r = self.report
        r.wall_time_s = time.monotonic() - started
        r.samples_played = self._played + 1
        r.duration_s = max(self._played, 0) / self.rate
        r.max_joint_tracking_error = self._max_error if self._levels else None
        r.host_loop_interval_s = Spread.of(self._intervals[1:])
        r.queue_slack_s = stream_slack_s(self.config)
        r.host_stalls_over_slack = int(np.sum(np.asarray(self._intervals[1:]) > r.queue_slack_s))
        r.queue_level = Spread.of(self._levels)

    def _snapshot(self) -> None:
        """Counters from the driver while it is still open (also after a fault)."""
        try:
            h = self.driver.health()
        except ExecutionFault:
            return
        r = self.report
        r.frames_sent, r.deadline_misses, r.link_errors = h.frames_sent, h.underruns, h.link_errors
        self._played = max(self._played, h.played)
