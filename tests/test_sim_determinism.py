"""The same frames give the same physics: two simulated runs of one trajectory record identical worlds.

The host and the simulated device share the GIL, so their interleaving differs from run to run;
the peers pace their clocks by the host's frames (not the wall clock), and a brake after a
fault lands at the same device tick. Compared bit for bit: every recorded object pose and joint
reading, and where the run stopped.
"""

import numpy as np
import pytest

from hidex.hardware.can_driver import DDHandCanDriver
from hidex.hardware.config import default_config
from hidex.hardware.executor import execute
from hidex.hardware.prepare import PreparedRun
from hidex.hardware.faults import Injection
from hidex.hardware.retiming import retime
from hidex.robots import make_robot
from hidex.scenario import load
from hidex.sim.peers.harness import simulated_ddhand
from hidex.sim.simulation import Simulation
from test_hw_support import ddhand_limits, planned_joint_path


def _recorded(recording) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return np.asarray(recording.times), np.asarray(recording.object_poses), np.asarray(recording.joints)


def assert_same_recording(a, b) -> None:
    for x, y in zip(_recorded(a), _recorded(b)):
        assert x.shape == y.shape and np.array_equal(x, y, equal_nan=True)


def test_a_delta_plan_executed_twice_records_the_same_physics():
    from hidex.hardware.prepare import prepare_plan
    from hidex.scene.scene import Scene
    from hidex.sim.simulation import simulate
    from test_sim_e2e import passage_push

    scenario, plan = load("passage_2"), passage_push(0.5)
    robot, config = make_robot(scenario), default_config("delta_array")
    prepared = prepare_plan(plan, scenario, robot, config, Scene.from_scenario(scenario), config.grip, verify=False)
    first, second = (simulate(prepared, scenario, config, robot) for _ in range(2))
    assert first.report.fault is None and first.report.deadline_misses == 0
    assert_same_recording(first.recording, second.recording)
    assert first.report.samples_played == second.report.samples_played


@pytest.fixture(scope="module")
def hand_trajectory():
    q = planned_joint_path("peg_in_hole_side")[:25]  # 1.3 s, to past the first relocation
    return retime(q, ddhand_limits(), 12_000)[0]


def _ddhand_run(trajectory, injection):
    scenario = load("peg_in_hole_side")
    config = default_config("ddhand")
    lim = ddhand_limits()
    with Simulation(scenario, make_robot(scenario), config.control_rate_hz) as sim:
        sim.dynamics.reset(trajectory.positions[0])
        with simulated_ddhand(config, lim.lower, lim.upper, trajectory.positions[0], injection, trajectory.duration,
                              dynamics=sim.dynamics) as peer:
            import dataclasses

            driver = DDHandCanDriver(dataclasses.replace(config, link=peer.link), peer.bus_factory)
            report = execute(PreparedRun(trajectory, lim, None, (), None, None, config=config), driver, (), injection,
                             approach=False)
            peer.settle(2.0)
        return report, sim.recording, peer.peer.tick


@pytest.mark.parametrize("injection", [None, Injection("stuck-joint", 0.4)], ids=["clean", "stuck-joint"])
def test_a_ddhand_stream_executed_twice_records_the_same_physics(hand_trajectory, injection):
    (r1, rec1, tick1), (r2, rec2, tick2) = (_ddhand_run(hand_trajectory, injection) for _ in range(2))
    assert (r1.fault is None) == (injection is None) and r1.fault == r2.fault
    assert r1.deadline_misses == 0
    assert tick1 == tick2  # a fault brakes at the same device tick in both runs
    assert_same_recording(rec1, rec2)
