"""Jerk-limited time parametrisation of a joint path with ruckig, sampled at the control rate.

The community ruckig has no local waypoints and ignores position limits (docs/benchmarks.md, Library measurements),
so a path is a chain of state-to-state segments, one per pair of waypoints, each
time-synchronised across joints (phase-synchronised, i.e. a straight joint-space line,
whenever the boundary velocities allow). Interior waypoints are passed with velocities
estimated from their neighbours so the motion does not stop at each one; a joint that
reverses there passes it at rest. Because contacts depend on the path, the fingertip
deviation from the planned (piecewise-linear) fingertip path is measured on every
control sample; a segment that exceeds the bound is first made rest-to-rest, then
subdivided at the fingertip midpoint, until the bound holds or the round limit is hit.
A segment whose samples leave the position limits is made rest-to-rest as well: a joint
passing a waypoint near its limit with velocity can overshoot it, while a rest-to-rest segment
between two waypoints inside the limits stays between them. Preflight checks the samples again.

Samples are evaluated from ruckig's phase profiles with numpy (piecewise cubic
polynomials) instead of per-sample ``at_time`` calls (1.9 µs each): this hand-written
evaluator is the hot path and is tested against ``at_time``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import ruckig

from hidex.hardware.config import MotionLimits
from hidex.robots.base import IKResult

DUPLICATE_TOLERANCE = 1e-12  # joint units; consecutive waypoints closer than this are merged
POSITION_TOLERANCE = 1e-9  # joint units a sample may pass a position limit by (rounding)
COARSE_CHECK_HZ = 2_000.0  # deviation-repair rounds sample at most this fast


class Kinematics(Protocol):
    """The execution half of ``RobotModel``: SI fingertip points (T, F, 3) <-> joints (T, J)."""

    def forward_kinematics(self, joints: np.ndarray) -> np.ndarray: ...

    def inverse_kinematics(self, fingertips: np.ndarray) -> IKResult: ...


@dataclass(frozen=True)
class KinematicLimits:
    lower: np.ndarray  # (J,) position limits
    upper: np.ndarray
    velocity: np.ndarray  # (J,) symmetric limits
    acceleration: np.ndarray
    jerk: np.ndarray

    @staticmethod
    def build(lower: np.ndarray, upper: np.ndarray, motion: MotionLimits) -> "KinematicLimits":
        lower = np.asarray(lower, dtype=float)
        v, a, j = motion.per_joint(len(lower))
        return KinematicLimits(lower, np.asarray(upper, dtype=float), v, a, j)


@dataclass(frozen=True)
class Trajectory:
    """Joint states at exactly ``rate_hz``: sample k is at time k / rate_hz."""

    rate_hz: float
    positions: np.ndarray  # (N, J)
    velocities: np.ndarray
    accelerations: np.ndarray
    waypoint_times: np.ndarray  # (K,) time at which each input waypoint is passed

    @property
    def dt(self) -> float:
        return 1.0 / self.rate_hz

    @property
    def duration(self) -> float:
        return (len(self.positions) - 1) / self.rate_hz

    @property
    def times(self) -> np.ndarray:
        return np.arange(len(self.positions)) / self.rate_hz


@dataclass(frozen=True)
class RetimingReport:
    segments: int
    subdivisions: int  # waypoints inserted to meet the deviation bound
    rest_waypoints: int  # interior waypoints passed at rest
    rounds: int
    max_deviation_m: float | None  # None when no kinematics was given
    deviation_bound_m: float | None
    compute_s: float

    @property
    def within_bound(self) -> bool:
        return self.max_deviation_m is None or self.deviation_bound_m is None or (
            self.max_deviation_m <= self.deviation_bound_m
        )


def retime(
    waypoints: np.ndarray,
    limits: KinematicLimits,
    rate_hz: float,
    kinematics: Kinematics | None = None,
    deviation_bound_m: float | None = None,
    max_rounds: int = 8,
) -> tuple[Trajectory, RetimingReport]:
    """Sample a jerk-limited trajectory through ``waypoints`` (K, J) at ``rate_hz``."""
    started = time.perf_counter()
    wp = np.asarray(waypoints, dtype=float)
    if wp.ndim != 2 or len(wp) == 0:
        raise ValueError(f"waypoints must be (K, J), got shape {wp.shape}")
    keep, index_of = _merge_duplicates(wp)
    q = wp[keep]
    original = np.arange(len(q))  # position of each kept input waypoint in the working path
    rest = np.zeros(len(q), dtype=bool)
    rest[[0, -1]] = True
    tips = None if kinematics is None else kinematics.forward_kinematics(q)
    inserted = 0
    rounds = 0
    deviation = None
    # Repair rounds check the deviation at a coarser rate; the final answer is checked at full rate.
    check_rate = min(rate_hz, COARSE_CHECK_HZ)
    check_deviation = tips is not None and deviation_bound_m is not None

    def bad_segments(segments: list[ruckig.Trajectory], starts: np.ndarray, rate: float) -> np.ndarray:
        times = _sample_times(starts[-1], rate)
        pos, _, _ = _evaluate(segments, starts, q[-1], times, positions_only=True)
        bad = _segments_outside_limits(pos, times, starts, limits)
        if check_deviation:
            bad |= _segment_deviation(kinematics, pos, times, starts, tips) > deviation_bound_m
        return np.flatnonzero(bad)

    while True:
        rounds += 1
        segments = _segments(q, _through_velocities(q, rest, limits), limits)
        starts = np.concatenate(([0.0], np.cumsum([s.duration for s in segments])))
        bad = bad_segments(segments, starts, check_rate)
        if bad.size == 0 and check_rate != rate_hz:
            check_rate = rate_hz
            bad = bad_segments(segments, starts, check_rate)
        if bad.size == 0 or rounds >= max_rounds:
            break
        if check_deviation:
            q, rest, tips, original, added = _repair(q, rest, tips, original, bad, kinematics)
            inserted += added
        else:
            rest[bad] = rest[bad + 1] = True
    times = _sample_times(starts[-1], rate_hz)
    pos, vel, acc = _evaluate(segments, starts, q[-1], times)
    if tips is not None:
        deviation = float(_segment_deviation(kinematics, pos, times, starts, tips).max(initial=0.0))
    traj = Trajectory(rate_hz, pos, vel, acc, starts[original][index_of])
    report = RetimingReport(
        segments=len(segments),
        subdivisions=inserted,
        rest_waypoints=int(rest[1:-1].sum()),
        rounds=rounds,
        max_deviation_m=deviation,
        deviation_bound_m=deviation_bound_m,
        compute_s=time.perf_counter() - started,
    )
    return traj, report


def _sample_times(duration: float, rate_hz: float) -> np.ndarray:
    """k / rate for k = 0..ceil(duration · rate): the last sample is at or after the end."""
    return np.arange(int(np.ceil(duration * rate_hz - 1e-9)) + 1) / rate_hz


def _merge_duplicates(wp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Indices of waypoints kept, and for every input waypoint the kept one it maps to."""
    step = np.abs(np.diff(wp, axis=0)).max(axis=1, initial=0.0) if len(wp) > 1 else np.zeros(0)
    new = np.concatenate(([True], step > DUPLICATE_TOLERANCE))
    return np.flatnonzero(new), np.cumsum(new) - 1


def _nominal_durations(d: np.ndarray, limits: KinematicLimits) -> np.ndarray:
    """A lower bound on each segment's rest-to-rest time: velocity-, acceleration- or jerk-limited."""
    dist = np.abs(d)
    t = np.maximum.reduce(
        [dist / limits.velocity, 2.0 * np.sqrt(dist / limits.acceleration), np.cbrt(32.0 * dist / limits.jerk)]
    )
    return t.max(axis=1)


def _through_velocities(q: np.ndarray, rest: np.ndarray, limits: KinematicLimits) -> np.ndarray:
    """Velocity at each waypoint: central difference over neighbouring segments, 0 where a joint reverses."""
    v = np.zeros_like(q)
    if len(q) < 3:
        return v
    d = np.diff(q, axis=0)
    t = _nominal_durations(d, limits)
    central = (d[:-1] + d[1:]) / np.maximum(t[:-1] + t[1:], 1e-12)[:, None]
    same_direction = np.sign(d[:-1]) * np.sign(d[1:]) > 0
    v[1:-1] = np.where(same_direction, np.clip(central, -limits.velocity, limits.velocity), 0.0)
    v[rest] = 0.0
    return v


def _segments(q: np.ndarray, v: np.ndarray, limits: KinematicLimits) -> list[ruckig.Trajectory]:
    dof = q.shape[1]
    otg = ruckig.Ruckig(dof)
    inp = ruckig.InputParameter(dof)
    inp.max_velocity = limits.velocity
    inp.max_acceleration = limits.acceleration
    inp.max_jerk = limits.jerk
    inp.synchronization = ruckig.Synchronization.Phase
    zero = np.zeros(dof)
    inp.current_acceleration = zero
    inp.target_acceleration = zero
    out = []
    for i in range(len(q) - 1):
        inp.current_position, inp.current_velocity = q[i], v[i]
        inp.target_position, inp.target_velocity = q[i + 1], v[i + 1]
        traj = ruckig.Trajectory(dof)
        result = otg.calculate(inp, traj)
        if result not in (ruckig.Result.Working, ruckig.Result.Finished):
            raise RuntimeError(f"ruckig failed on segment {i}: {result}")
        out.append(traj)
    return out


def _pieces(segments: list[ruckig.Trajectory], starts: np.ndarray, final: np.ndarray, dof: int):
    """Per joint, arrays of polynomial pieces (start time, p, v, a, jerk) covering the whole chain."""
    per_joint = [[] for _ in range(dof)]
    for seg, t0 in zip(segments, starts[:-1]):
        for d, prof in enumerate(seg.profiles[0]):
            rows = per_joint[d]
            t = t0
            brake = prof.brake
            if brake.duration > 0:
                for k in range(2):
                    rows.append((t, brake.p[k], brake.v[k], brake.a[k], brake.j[k]))
                    t += brake.t[k]
            p, v, a, j, dur = prof.p, prof.v, prof.a, prof.j, prof.t
            for k in range(7):
                rows.append((t, p[k], v[k], a[k], j[k]))
                t += dur[k]
    for d in range(dof):
        per_joint[d].append((starts[-1], final[d], 0.0, 0.0, 0.0))  # hold after the end
    return [np.array(rows) for rows in per_joint]


def _evaluate(
    segments: list[ruckig.Trajectory],
    starts: np.ndarray,
    final: np.ndarray,
    times: np.ndarray,
    positions_only: bool = False,
) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    dof = len(final)
    pos = np.empty((len(times), dof))
    vel = None if positions_only else np.empty_like(pos)
    acc = None if positions_only else np.empty_like(pos)
    for d, rows in enumerate(_pieces(segments, starts, final, dof)):
        k = np.searchsorted(rows[:, 0], times, side="right") - 1
        k = np.clip(k, 0, len(rows) - 1)
        tau = times - rows[k, 0]
        p0, v0, a0, j = rows[k, 1], rows[k, 2], rows[k, 3], rows[k, 4]
        pos[:, d] = p0 + tau * (v0 + tau * (a0 / 2 + tau * j / 6))
        if not positions_only:
            vel[:, d] = v0 + tau * (a0 + tau * j / 2)
            acc[:, d] = a0 + tau * j
    return pos, vel, acc


def _segments_outside_limits(pos: np.ndarray, times: np.ndarray, starts: np.ndarray,
                             limits: KinematicLimits) -> np.ndarray:
    """(segments,) bool: some sample of the segment passes a joint's position limit."""
    outside = ((pos < limits.lower - POSITION_TOLERANCE) | (pos > limits.upper + POSITION_TOLERANCE)).any(axis=1)
    seg = np.clip(np.searchsorted(starts, times, side="right") - 1, 0, len(starts) - 2)
    out = np.zeros(len(starts) - 1, dtype=bool)
    out[seg[outside]] = True
    return out


def _segment_deviation(
    kinematics: Kinematics, pos: np.ndarray, times: np.ndarray, starts: np.ndarray, tips: np.ndarray
) -> np.ndarray:
    """Max distance (m) of the sampled fingertips from each planned straight fingertip segment."""
    seg = np.clip(np.searchsorted(starts, times, side="right") - 1, 0, len(starts) - 2)
    pts = kinematics.forward_kinematics(pos)  # (N, F, 3)
    a, b = tips[seg], tips[seg + 1]
    ab = b - a
    length2 = np.einsum("nfi,nfi->nf", ab, ab)
    s = np.clip(np.einsum("nfi,nfi->nf", pts - a, ab) / np.where(length2 > 0, length2, 1.0), 0.0, 1.0)
    dist = np.linalg.norm(pts - (a + s[..., None] * ab), axis=2)
    dist = np.nan_to_num(dist, nan=0.0).max(axis=1)  # NaN fingertips (free fingers without a model) ignored
    out = np.zeros(len(starts) - 1)
    np.maximum.at(out, seg, dist)
    return out


def _repair(q, rest, tips, original, bad, kinematics):
    """Make bad segments rest-to-rest; split those that already are at the fingertip midpoint."""
    rest = rest.copy()
    split = [i for i in bad if rest[i] and rest[i + 1]]
    for i in bad:
        rest[i] = rest[i + 1] = True
    if not split:
        return q, rest, tips, original, 0
    mid_tips = 0.5 * (tips[split] + tips[np.add(split, 1)])
    ik = kinematics.inverse_kinematics(mid_tips)
    mid_q = np.where(ik.ok[:, None], ik.joints, 0.5 * (q[split] + q[np.add(split, 1)]))
    mid_tips = np.where(ik.ok[:, None, None], mid_tips, kinematics.forward_kinematics(mid_q))
    at = np.add(split, 1)
    q = np.insert(q, at, mid_q, axis=0)
    tips = np.insert(tips, at, mid_tips, axis=0)
    rest = np.insert(rest, at, False)
    original = original + np.searchsorted(at, original, side="right")
    return q, rest, tips, original, len(split)


def stop_samples(
    position: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray, limits: KinematicLimits, rate_hz: float
) -> np.ndarray:
    """Positions (n, J) of the fastest jerk-limited stop from a moving state, one per control tick after it.

    Used for a controlled stop (Ctrl-C); short, so it is sampled with ruckig's own ``at_time``.
    """
    dof = len(position)
    inp = ruckig.InputParameter(dof)
    inp.control_interface = ruckig.ControlInterface.Velocity
    inp.current_position, inp.current_velocity, inp.current_acceleration = position, velocity, acceleration
    inp.target_velocity = np.zeros(dof)
    inp.target_acceleration = np.zeros(dof)
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = limits.velocity, limits.acceleration, limits.jerk
    traj = ruckig.Trajectory(dof)
    result = ruckig.Ruckig(dof).calculate(inp, traj)
    if result not in (ruckig.Result.Working, ruckig.Result.Finished):
        raise RuntimeError(f"ruckig could not plan a stop: {result}")
    ticks = _sample_times(traj.duration, rate_hz)[1:]
    return np.array([traj.at_time(t)[0] for t in ticks]).reshape(len(ticks), dof)
