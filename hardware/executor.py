"""Stream a prepared trajectory through a driver, watch it, and stop safely on any fault.

    report = execute(prepared, driver, listeners, fault)

The host streams ahead into the device's queue (flow control by credits), checks every
feedback against the target the device just played (tracking watchdog), aborts when
feedback stops (feedback watchdog), brakes the device on a fault, and on a stop request
(``stop``: the command line's SIGINT/SIGTERM handler, ``hidex.cli.interrupt``) makes a
controlled stop: the plan is cut, a jerk-limited stop is appended and the device plays it
out. Everything it does goes to its listeners (``hidex.hardware.listener``): the MCAP log,
a progress bar, the simulation's outcome; every outcome ends with a report, ``on_end``.
"""

from __future__ import annotations

import os
import signal
import time
from collections.abc import Callable, Iterable
from typing import Protocol

import numpy as np

from hidex.errors import HidexError
from hidex.hardware.config import RobotConfig, stream_slack_s
from hidex.hardware.driver import DeviceState, Driver
from hidex.hardware.faults import Drill, ExecutionFault, FaultKind, Injection
from hidex.hardware.listener import Event, Feedback, Listener, RunReport, RunStart, Spread
from hidex.hardware.prepare import PreparedRun, approach as approach_start
from hidex.hardware.retiming import KinematicLimits, Trajectory, stop_samples

__all__ = ["execute", "Executor", "RunReport", "Spread", "StopRequest"]

MAX_BATCH = 240  # samples sent per loop iteration at most (20 ms at 12 kHz; keeps feedback checks frequent)
RESET_TIMEOUT_S = 2.0
SILENCE_DRILL_S = 1.5  # how long the host-silent drill keeps the host silent (wall clock, > the sim's grace)
START_TOLERANCE = 1e-3  # rad or m: measured start farther than this from the stream's start is refused


class StopRequest(Protocol):
    """Asks a run to stop under control: ``signal`` is the signal number that asked, None while none did."""

    signal: int | None


class _NoStop:
    signal = None


def execute(
    prepared: PreparedRun,
    driver: Driver,
    listeners: Iterable[Listener] = (),
    fault: Injection | None = None,
    *,
    config: RobotConfig | None = None,
    approach: bool = True,
    stop: StopRequest | None = None,
    silence_drill_s: float = SILENCE_DRILL_S,
) -> RunReport:
    """Stream ``prepared`` through ``driver`` (opened and closed here) and return the report.

    ``listeners`` hear everything the run does; ``fault`` is a drill to inject (simulation);
    ``config`` defaults to the one ``prepared`` was made with (a simulation relaxes its
    wall-clock watchdogs); ``approach``: a robot standing off the first sample (within
    ``safety.max_approach``) is first moved there by a checked straight line, else refused;
    ``stop``: a controlled stop when its ``signal`` is set (a fault drill ``sigint`` raises a
    real SIGINT, so it needs one). A fault never raises: it is the report's ``fault``.
    """
    config = config if config is not None else prepared.config
    if config is None:
        raise ValueError("execute: the prepared run has no RobotConfig; pass config=")

    def lead_in(measured: np.ndarray) -> Trajectory:
        return approach_start(prepared, measured, config, prepared.kinematics)

    return Executor(driver, prepared.trajectory, config, prepared.limits, listeners, fault,
                    lead_in if approach else None, silence_drill_s, stop).run()


class Executor:
    """One run (``execute`` builds it): the streaming loop, its watchdogs and its report."""

    def __init__(
        self,
        driver: Driver,
        trajectory: Trajectory,
        config: RobotConfig,
        limits: KinematicLimits,
        listeners: Iterable[Listener] = (),
        injection: Injection | None = None,
        approach: Callable[[np.ndarray], Trajectory] | None = None,
        silence_drill_s: float = SILENCE_DRILL_S,
        stop: StopRequest | None = None,
    ):
        self.driver = driver
        self.trajectory = trajectory
        self.config = config
        self.limits = limits
        self.listeners = tuple(listeners)
        self.injection = injection
        self.approach = approach
        self.silence_drill_s = silence_drill_s
        self.stop = stop if stop is not None else _NoStop()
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
            with self.driver:
                for listener in self.listeners:
                    listener.on_start(RunStart(self.config.kind, self.rate, len(self.stream), self.trajectory.duration))
                self._event("info", "start", f"streaming {len(self.stream)} samples at {self.rate:g} Hz")
                try:
                    self._stream(self.stop)
                except BaseException as exc:  # a fault, or anything else (a bug, a second Ctrl-C): brake first
                    if not (isinstance(exc, ExecutionFault) and exc.kind == FaultKind.INTERRUPTED):
                        self.driver.brake()
                    raise
                finally:
                    self._snapshot()
        except ExecutionFault as fault:
            self.report.fault, self.report.message = fault.kind, fault.message
            self._event("error", fault.kind, fault.message)
        finally:
            self._finish_report(started)
            for listener in self.listeners:
                listener.on_end(self.report)
        return self.report

    def _stream(self, stop: StopRequest) -> None:
        d = self.driver
        measured = d.reset(RESET_TIMEOUT_S)
        offset = float(np.abs(measured - self.stream[0]).max())
        if offset > START_TOLERANCE:
            if self.approach is None:
                raise ExecutionFault(FaultKind.DEVICE_FAULT, f"the robot is {offset:.4g} away from the trajectory start "
                                                     f"(tolerance {START_TOLERANCE:g}); move it to the start first")
            try:
                lead_in = self.approach(measured)
            except HidexError as exc:
                raise ExecutionFault(FaultKind.PREFLIGHT, str(exc)) from None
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
                raise ExecutionFault(FaultKind.DEVICE_SILENT, f"no feedback from the {self.config.kind} for "
                                                      f"{health.feedback_age_s:.3f} s (watchdog "
                                                      f"{self.config.safety.feedback_timeout_s:g} s)")
            if health.state == DeviceState.FAULT:
                raise ExecutionFault(FaultKind.DEVICE_FAULT, f"the {self.config.kind} reports a fault")
            if finished and health.state == DeviceState.DONE and health.played >= self.end:
                break
            self._drills(sent)
            if sent <= self.end:
                sent = self._send(sent, min(d.credits(), MAX_BATCH))
            elif not finished:
                d.finish(self.end)
                finished, finished_at = True, time.monotonic()
            elif time.monotonic() - finished_at > self.config.safety.done_timeout_s:
                raise ExecutionFault(FaultKind.DEVICE_FAULT, f"the {self.config.kind} did not report the end of the stream "
                                                     f"within {self.config.safety.done_timeout_s:g} s")
        if stopping:
            name = signal.Signals(stop.signal).name
            raise ExecutionFault(FaultKind.INTERRUPTED, f"{name}: stopped under control after "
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
        for listener in self.listeners:
            listener.on_targets(first, block)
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
        sample = Feedback(fb.index, fb.index / self.rate, fb.positions, target, error, fb.queue_level,
                          max(self._played, 0) / max(self.end, 1))
        for listener in self.listeners:
            listener.on_feedback(sample)
        bound = self.config.safety.tracking_error_bound
        if error > bound:
            joint = int(np.nanargmax(diff))
            raise ExecutionFault(FaultKind.TRACKING_ERROR, f"joint {joint} is {error:.4g} from its target at "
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
        if kind == Drill.HOST_SILENT and sent >= self._inject_tick and not self._muted:
            self._muted = True
            self._muted_since = time.monotonic()
            self.driver.mute()
            self._event("warning", "drill", "host-silent: the host stops sending")
        elif kind == Drill.SIGINT and self._played >= self._inject_tick:
            self._inject_tick = None
            os.kill(os.getpid(), signal.SIGINT)

    def _end_silence_drill(self) -> None:
        """A silent host hears only what the device volunteers; after the drill, ask the device."""
        if time.monotonic() - self._muted_since < self.silence_drill_s + self.config.safety.device_watchdog_s:
            return
        self._muted_since = None
        self.driver.unmute()
        self.driver.receive(0.05)  # raises the device's fault (host-silent) if it braked
        raise ExecutionFault(FaultKind.DEVICE_FAULT, f"host-silent drill: the {self.config.kind} did not brake after "
                                             f"{self.silence_drill_s:g} s of host silence")

    # ---- reporting -------------------------------------------------------------------------
    def _event(self, level: str, name: str, message: str) -> None:
        event = Event(max(self._played, 0) / self.rate, level, name, message)
        for listener in self.listeners:
            listener.on_event(event)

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
