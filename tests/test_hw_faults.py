"""Every injected fault stops the stream within its watchdog bound, braked, with a readable log."""

import numpy as np
import pytest

from hidex.hardware import protocol_can as C
from hidex.hardware import protocol_serial as S
from hidex.hardware.config import default_config
from hidex.hardware.faults import Injection
from hidex.hardware.retiming import retime
from test_hw_support import (
    EndPointHand,
    ddhand_limits,
    delta_joint_path,
    delta_limits,
    planned_joint_path,
    read_log,
    run_ddhand,
    run_delta,
)

AT_S = 0.3
DETECTED = {
    "host-silent": "host-silent",
    "device-silent": "device-silent",
    "bus-off": "bus-off",
    "corrupt-frame": "link-error",
    "drop-bytes": "link-error",
    "stuck-joint": "tracking-error",
    "sigint": "interrupted",
}


@pytest.fixture(scope="module")
def ddhand_traj():
    q = planned_joint_path("peg_in_hole_side")[:20]
    lim = ddhand_limits()
    return retime(q, lim, 12_000, EndPointHand(), 0.5e-3)[0], lim


@pytest.fixture(scope="module")
def delta_traj():
    q = delta_joint_path(6, 6)
    lim = delta_limits(q.shape[1])
    return retime(q, lim, 500.0)[0], lim


def assert_log_records(path, kind):
    summary, topics = read_log(path)
    assert summary is not None and summary.statistics.message_count > 0  # finished: summary written
    report = topics["/run/report"][-1]
    assert report["fault"] == DETECTED[kind] and report["injected_fault"] == kind
    levels = [e["level"] for e in topics["/events"] if e["name"] == DETECTED[kind]]
    assert levels and max(levels) >= 4  # an ERROR entry names the fault


@pytest.mark.parametrize("kind", list(DETECTED))
def test_ddhand_fault_stops_the_stream_within_the_watchdog_bound(ddhand_traj, tmp_path, kind):
    traj, lim = ddhand_traj
    cfg = default_config("ddhand")
    at = int(AT_S * cfg.control_rate_hz)
    lead, fb = cfg.stream.stream_lead, cfg.stream.feedback_divisor
    report, peer = run_ddhand(traj, lim, Injection(kind, AT_S), tmp_path / "run.mcap")
    assert report.fault == DETECTED[kind], report.message
    assert report.samples_played < len(traj.positions)
    if kind == "host-silent":  # the drive played out its queue, then braked one watchdog after the last frame
        watchdog = round(cfg.safety.device_watchdog_s * cfg.control_rate_hz)
        dry = peer.fault_tick - peer.underruns  # when the queue ran dry
        silence = peer.fault_tick - peer.fault_host_tick
        assert peer.error == C.DriveError.HOST_SILENT
        assert watchdog < silence <= max(watchdog, dry - peer.fault_host_tick) + fb
    elif kind == "device-silent":  # the host noticed within its feedback watchdog
        assert peer.tick == at
        assert report.wall_time_s < 3.0
    elif kind == "bus-off":  # nothing more reached the drive, which braked on host silence
        assert peer.next_seq == at and peer.error == C.DriveError.HOST_SILENT
    elif kind in ("corrupt-frame", "drop-bytes"):
        assert peer.error in (C.DriveError.CRC, C.DriveError.BAD_FRAME) and at <= peer.tick <= at + lead + fb
    elif kind == "stuck-joint":  # detected on the first feedback past the bound, then braked
        overshoot = report.max_joint_tracking_error - cfg.safety.tracking_error_bound
        assert 0 < overshoot <= lim.velocity.max() * (lead + 2 * fb) / cfg.control_rate_hz
        assert peer.error == C.DriveError.BRAKE_COMMANDED
    else:  # sigint: the plan was cut, a jerk-limited stop appended and played to rest
        assert peer.state == C.DriveState.DONE and at <= peer.tick <= at + lead + 0.2 * cfg.control_rate_hz
    assert_log_records(tmp_path / "run.mcap", kind)


@pytest.mark.parametrize("kind", list(DETECTED))
def test_delta_fault_stops_the_stream_within_the_watchdog_bound(delta_traj, tmp_path, kind):
    traj, lim = delta_traj
    cfg = default_config("delta_array")
    at = int(AT_S * cfg.control_rate_hz)
    span = cfg.stream.waypoint_interval * cfg.stream.waypoints_per_chunk
    report, bank = run_delta(traj, lim, Injection(kind, AT_S), tmp_path / "run.mcap")
    assert report.fault == DETECTED[kind], report.message
    modules = list(bank.modules.values())
    ahead = cfg.stream.stream_lead_chunks * span
    if kind == "host-silent":
        watchdog = round(cfg.safety.device_watchdog_s * cfg.control_rate_hz)
        for m in modules:
            dry = m.fault_tick - m.underruns
            silence = m.fault_tick - m.fault_host_tick
            assert m.error == S.ModuleError.HOST_SILENT
            assert watchdog < silence <= max(watchdog, dry - m.fault_host_tick) + 10
    elif kind == "device-silent":
        assert bank.tick <= at + 10
    elif kind == "bus-off":  # the line is gone: the modules brake on host silence by themselves
        assert report.samples_played <= at + ahead
        assert all(m.error == S.ModuleError.HOST_SILENT for m in modules)
    elif kind == "sigint":
        assert all(m.state == S.ModuleState.DONE for m in modules)
        assert report.samples_played < len(traj.positions)
    else:  # corrupted / dropped bytes and the stuck joint end with every module braked
        assert all(m.state == S.ModuleState.FAULT for m in modules)
        assert bank.tick <= at + ahead + span
    assert_log_records(tmp_path / "run.mcap", kind)


def test_sigterm_mid_run_is_a_controlled_stop(ddhand_traj):
    """The real signal path: SIGTERM from outside while streaming; the plan is cut and the hand comes to rest."""
    import os
    import signal
    import threading
    import time

    from hidex.cli.interrupt import Interrupt
    from hidex.hardware.can_driver import DDHandCanDriver
    from hidex.hardware.executor import execute
    from hidex.hardware.prepare import PreparedRun
    from hidex.sim.peers.harness import simulated_ddhand
    from test_hw_support import TEST_GRACE_S

    traj, lim = ddhand_traj
    cfg = default_config("ddhand")
    with simulated_ddhand(cfg, lim.lower, lim.upper, traj.positions[0], None, traj.duration, TEST_GRACE_S) as sim:
        def terminate_mid_run():
            while sim.peer.tick < 1200:  # 0.1 s of device time: the executor's handlers are installed
                time.sleep(0.001)
            os.kill(os.getpid(), signal.SIGTERM)

        killer = threading.Thread(target=terminate_mid_run, daemon=True)
        killer.start()
        with Interrupt(repeat="ignore") as stop:  # hidex-run's handler
            report = execute(PreparedRun(traj, lim, None, (), None, None, config=cfg),
                             DDHandCanDriver(cfg, sim.bus_factory), approach=False, stop=stop)
        killer.join(timeout=5)
        assert sim.settle(1.0)
        assert report.fault == "interrupted" and "SIGTERM" in report.message
        assert sim.peer.state == C.DriveState.DONE and sim.peer.tick < len(traj.positions)
        assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL  # handlers restored


def test_the_drive_refuses_a_setpoint_outside_its_joint_limits_and_brakes():
    from hidex.sim.peers.ddhand_drive import DrivePeer, DriveSettings

    limit = np.full(C.JOINTS, 1.0)
    peer = DrivePeer(DriveSettings(lower=-limit, upper=limit))
    frame_id = C.FrameId.SETPOINT + 0
    peer.receive(frame_id, C.encode_setpoint(0, 0, np.array([1.0, -1.0, 0.5, 0.0])))  # on the limits: queued
    assert peer.queue_level == 1 and peer.error == C.DriveError.NONE
    peer.receive(frame_id, C.encode_setpoint(0, 1, np.array([0.0, 1.0001, 0.0, 0.0])))  # 1e-4 rad past one
    assert peer.state == C.DriveState.FAULT and peer.error == C.DriveError.LIMIT and peer.queue_level == 0
