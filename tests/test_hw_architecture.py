"""The execution stack's seams: the driver registry, ``execute`` and its listeners, fault kinds as
enums, and what each mode of hidex-run imports (pybullet only for the physics simulation)."""

import json
import pickle
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from hidex.errors import HidexError
from hidex.hardware import driver
from hidex.hardware.config import SerialLink, default_config
from hidex.hardware.driver import DriverKind, open_driver, register_driver
from hidex.hardware.executor import execute
from hidex.hardware.faults import Drill, ExecutionFault, FaultKind, Injection, parse_injection
from hidex.hardware.listener import Listener, RunReport
from hidex.hardware.prepare import prepare_joint_path
from hidex.sim.peers.harness import simulated_device

TESTS = Path(__file__).resolve().parent
REPO = TESTS.parent


def test_every_robot_kind_has_a_driver_from_the_registry():
    from hidex.hardware.can_driver import DDHandCanDriver
    from hidex.hardware.serial_driver import DeltaSerialDriver

    assert set(driver.driver_kinds()) >= {"ddhand", "delta_array"}
    assert isinstance(open_driver(default_config("ddhand")), DDHandCanDriver)  # 4 joints: the DDHand's
    delta = open_driver(default_config("delta_array"), 6, link=SerialLink(port="/dev/null"))
    assert isinstance(delta, DeltaSerialDriver) and delta.link.port == "/dev/null" and delta.joints == 6
    with pytest.raises(HidexError, match="needs the number of joints"):
        open_driver(default_config("delta_array"))


def test_a_registered_driver_kind_is_what_open_driver_and_probe_use(monkeypatch):
    made, probed = [], []
    monkeypatch.setitem(driver._REGISTRY, "ddhand", driver.driver_kind("ddhand"))  # restored afterwards
    register_driver(DriverKind("ddhand", lambda config, joints, **options: made.append((joints, options)) or "drv",
                               probed.append, lambda config, joints: None, joints=4))
    assert open_driver(default_config("ddhand"), bus_factory="bus") == "drv" and made == [(4, {"bus_factory": "bus"})]
    driver.probe(default_config("ddhand"))
    assert probed == [default_config("ddhand").link]


def test_an_unknown_kind_has_no_driver():
    with pytest.raises(HidexError, match="robot: 'free_spheres' has no driver"):
        driver.driver_kind("free_spheres")


def test_probing_a_missing_port_is_a_fault_with_exit_code_1():
    config = default_config("delta_array")
    with pytest.raises(ExecutionFault) as caught:
        driver.probe(type(config)(**{**config.__dict__, "link": SerialLink(port="/dev/hidex-no-such-port")}))
    fault = caught.value
    assert isinstance(fault, HidexError) and fault.exit_code == 1 and fault.kind is FaultKind.BUS_OFF
    again = pickle.loads(pickle.dumps(fault))  # crosses worker pools intact
    assert again.kind is FaultKind.BUS_OFF and again.message == fault.message


def test_fault_kinds_are_enums_that_serialise_as_their_old_strings():
    assert FaultKind.TRACKING_ERROR == "tracking-error" and f"{FaultKind.BUS_OFF}" == "bus-off"
    assert parse_injection("stuck-joint@0.5") == Injection(Drill.STUCK_JOINT, 0.5)
    assert Injection("bus-off", None).kind is Drill.BUS_OFF
    report = RunReport("ddhand", 12_000.0, fault=FaultKind.BUS_OFF, injected_fault=Drill.BUS_OFF)
    assert json.loads(json.dumps(report.to_json()))["fault"] == "bus-off"
    assert [k.value for k in Drill] == ["host-silent", "device-silent", "bus-off", "corrupt-frame", "drop-bytes",
                                       "stuck-joint", "sigint"]


def test_a_stuck_joint_drill_holds_a_joint_that_moves_after_it():
    """A joint the plan keeps still from the drill on would never show the fault (passage_6 joint 0)."""
    t = np.linspace(0.0, 1.0, 101)[:, None]
    positions = np.hstack([np.where(t < 0.5, t, 0.5), np.zeros_like(t), np.where(t < 0.5, 0.0, 0.2 * (t - 0.5))])
    assert Injection(Drill.STUCK_JOINT, 0.2).aimed(positions, 100.0).joint == 0
    assert Injection(Drill.STUCK_JOINT, 0.6).aimed(positions, 100.0).joint == 2
    assert Injection(Drill.STUCK_JOINT, None).aimed(positions, 100.0).joint == 2  # halfway: after the switch
    assert Injection(Drill.BUS_OFF, 0.6).aimed(positions, 100.0).joint == 0


@pytest.mark.parametrize("at_s", [0.69, 2.0])
def test_a_stuck_joint_drill_on_the_delta_array_stops_the_run(tmp_path, capsys, at_s):
    from hidex.cli.run import main
    from recorded_plans import recorded_plan

    code = main(["--robot", "delta_array", "--plan", str(recorded_plan("passage_6")), "--no-physics", "--json",
                 "--log", str(tmp_path / "run.mcap"), "--inject-fault", f"stuck-joint@{at_s}"])
    report = json.loads(capsys.readouterr().out)
    assert code == 1 and report["fault"] == "tracking-error"


class Recorder(Listener):
    def __init__(self):
        self.calls = []

    def on_start(self, start):
        self.calls.append(("start", start.samples))

    def on_targets(self, first_index, positions):
        self.calls.append(("targets", first_index, len(positions)))

    def on_feedback(self, feedback):
        self.calls.append(("feedback", feedback.index, feedback.progress))

    def on_event(self, event):
        self.calls.append(("event", event.name))

    def on_end(self, report):
        self.calls.append(("end", report.fault))


def _ddhand_move():
    from test_hw_support import ddhand_limits

    config = default_config("ddhand")
    lim = ddhand_limits()
    start = 0.5 * (lim.lower + lim.upper)
    return config, prepare_joint_path(np.stack((start, start + 0.4)), config, lim.lower, lim.upper)


@pytest.mark.parametrize("drill", [None, Injection(Drill.STUCK_JOINT, 0.02)], ids=["clean", "stuck-joint"])
def test_execute_tells_its_listeners_everything_in_order(drill):
    config, run = _ddhand_move()
    traj = run.trajectory
    recorder = Recorder()
    with simulated_device(config, run.limits.lower, run.limits.upper, traj.positions[0], drill,
                          traj.duration) as peer:
        report = execute(run, open_driver(config, link=peer.link, **peer.driver_options), [recorder], drill)
    kinds = [c[0] for c in recorder.calls]
    assert kinds[:2] == ["start", "event"] and recorder.calls[0] == ("start", len(traj.positions))
    assert kinds[-1] == "end" and kinds.count("end") == 1 and recorder.calls[-1] == ("end", report.fault)
    sent = sum(c[2] for c in recorder.calls if c[0] == "targets")
    assert sent == report.samples_sent
    progress = [c[2] for c in recorder.calls if c[0] == "feedback"]
    assert progress and all(0.0 <= p <= 1.0 for p in progress) and progress == sorted(progress)
    if drill is None:
        assert report.fault is None and progress[-1] == 1.0
    else:
        assert report.fault is FaultKind.TRACKING_ERROR and ("event", "tracking-error") in recorder.calls


def test_nothing_but_the_registry_builds_a_driver():
    """No module picks a driver class by robot kind: they all ask ``open_driver``."""
    own = {REPO / "hardware" / "can_driver.py", REPO / "hardware" / "serial_driver.py"}
    for folder in ("hidex", "hardware", "sim", "calibration", "benchmarks"):
        for path in (REPO / folder).rglob("*.py"):
            if path in own:
                continue
            text = path.read_text()
            assert "DDHandCanDriver(" not in text and "DeltaSerialDriver(" not in text, path


def _imports_pybullet(args: list[str], rig: Path | None = None) -> tuple[int, bool, str]:
    code = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {str(TESTS)!r})
        from recorded_plans import plan_check_skipped
        from hidex.cli.run import main
        with plan_check_skipped():
            code = main({args!r})
        print("exit", code, "pybullet", "pybullet" in sys.modules)
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600, cwd=REPO)
    last = out.stdout.strip().splitlines()[-1].split()
    return int(last[1]), last[3] == "True", out.stderr


def test_pybullet_loads_for_the_physics_simulation_only(tmp_path):
    from recorded_plans import recorded_plan

    plan = str(recorded_plan("peg_in_hole_side"))
    log = str(tmp_path / "run.mcap")
    code, loaded, err = _imports_pybullet(["--robot", "ddhand", "--plan", plan, "--no-physics", "--json", "--log", log])
    assert code == 0 and not loaded, err
    rig = tmp_path / "rig.yaml"  # a virtual CAN bus nobody answers on: the --hardware path to its device-silent fault
    rig.write_text("robot: ddhand\ncan: {interface: virtual, channel: hidex-nobody}\n")
    code, loaded, err = _imports_pybullet(["--robot", "ddhand", "--plan", plan, "--hardware", "--rig", str(rig),
                                           "--json", "--log", log])
    assert code == 1 and not loaded, err
    out = subprocess.run([sys.executable, "-c", "import sys, hidex.sim.simulation; print('pybullet' in sys.modules)"],
                         capture_output=True, text=True, timeout=120, cwd=REPO)
    assert out.stdout.strip() == "True"  # the physics simulation does load it


def test_the_one_signal_handler_requests_once_then_aborts_or_ignores():
    import signal

    from hidex.cli.interrupt import Interrupt

    before = signal.getsignal(signal.SIGTERM)
    with Interrupt(repeat="ignore") as stop:
        assert not stop() and stop.signal is None
        signal.raise_signal(signal.SIGTERM)
        signal.raise_signal(signal.SIGINT)  # a second one while stopping: ignored
        assert stop() and stop.signal == signal.SIGTERM
    assert signal.getsignal(signal.SIGTERM) is before
    with Interrupt((signal.SIGTERM,), abort=True):
        with pytest.raises(KeyboardInterrupt):
            signal.raise_signal(signal.SIGTERM)
