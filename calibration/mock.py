"""A simulated rig with a known truth, to run the procedures end to end without hardware.

The truth is itself a rig calibration: its ``joints`` are the mock device's true encoder map
(``sim.peers.encoders.Encoders`` under the protocol peers), its ``hand``/``deltas`` the true
frames the simulated tracker sees. The host side is unchanged: it talks to the peers through
the real drivers over a virtual CAN FD bus or a pty, exactly as ``hidex-run --sim`` does.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from hidex.calibration.kinematics import HandKinematics, RobotKinematics, rig_kinematics, world_points
from hidex.calibration.poses import DELTA_JIG
from hidex.hardware.rig_model import RigCalibration
from hidex.hardware.config import ChunkStream, RobotConfig
from hidex.hardware.driver import Driver, open_driver
from hidex.sim.peers.dynamics import FirstOrderDynamics
from hidex.sim.peers.encoders import Encoders
from hidex.sim.peers.harness import device_blocks, simulated_device

DDHAND_TIME_CONSTANT_S, DELTA_TIME_CONSTANT_S = 0.002, 0.02  # the peers' own defaults
SIM_TIMEOUT_S = 2.0  # the mock shares the host's process and CPU: a busy machine starves it for a while


def sim_config(config: RobotConfig) -> RobotConfig:
    """``config`` for the in-process mock: the host's feedback watchdog and reply timeout relaxed, nothing else."""
    safety = dataclasses.replace(config.safety, feedback_timeout_s=max(config.safety.feedback_timeout_s, SIM_TIMEOUT_S))
    stream = config.stream
    if isinstance(stream, ChunkStream):
        stream = dataclasses.replace(stream, reply_timeout_s=max(stream.reply_timeout_s, SIM_TIMEOUT_S))
    return dataclasses.replace(config, safety=safety, stream=stream)


@dataclass
class MockRig:
    driver: Driver
    truth: RobotKinematics
    encoders: list[Encoders]
    joints: list[np.ndarray]  # the rig joints each encoder block holds

    def physical(self) -> np.ndarray:
        """True model-frame joint positions (J,)."""
        out = np.zeros(sum(len(j) for j in self.joints))
        for enc, joints in zip(self.encoders, self.joints):
            out[joints] = enc.physical[: len(joints)]
        return out

    def seat(self, model_joints: np.ndarray) -> None:
        """The jig: put the joints exactly at these true model positions."""
        for enc, joints in zip(self.encoders, self.joints):
            physical = enc.physical
            physical[: len(joints)] = model_joints[joints]
            enc.seat(physical)

    def track(self, noise_m: float, rng: np.random.Generator) -> np.ndarray:
        """What an external tracker measures: the true world fingertips (F, 3) plus noise."""
        tips = world_points(self.truth, self.truth.frame_poses(), self.truth.local_fk(self.physical()[None]))[0]
        return tips + rng.normal(0.0, noise_m, tips.shape)


def rest_pose(kin: RobotKinematics) -> np.ndarray:
    """Model joints (J,) of a safe rest: DDHand fingers parked, delta fingertips low on their axes."""
    if isinstance(kin, HandKinematics):
        x, z = kin.geometry.park_contact_points().T
        local = np.stack((x, np.zeros(2), z), axis=1)
    else:
        local = np.repeat((DELTA_JIG[0] + [0.0, 0.0, kin.fingertip_length])[None], kin.fingers, axis=0)
    joints, ok = kin.local_ik(local[None])
    assert ok[0].all(), "the rest pose must be reachable"
    return joints[0]


@contextmanager
def mock_rig(config: RobotConfig, truth: RigCalibration, robots: int | None, encoder_noise: float,
             rng: np.random.Generator, home: np.ndarray | None = None) -> Iterator[MockRig]:
    """Mock device(s) whose encoders and frames are ``truth``; yields the host driver and the truth handles.

    ``home``: the drive-frame reading the joints start at (default: the rest pose).
    """
    kin = rig_kinematics(truth, robots)
    true_map = kin.joint_map
    lower, upper = true_map.drive_limits(*kin.model_limits())  # the device guards its real range
    home = true_map.to_drive(rest_pose(kin)) if home is None else home
    time_constant = DDHAND_TIME_CONSTANT_S if kin.kind == "ddhand" else DELTA_TIME_CONSTANT_S
    layout, encoders = [], []
    for joints, width in device_blocks(config, len(home)):  # one encoder block per simulated controller
        sign, offset = np.ones(width), np.zeros(width)
        sign[: len(joints)], offset[: len(joints)] = true_map.sign[joints], true_map.zero_offset[joints]
        encoders.append(Encoders(FirstOrderDynamics(width, 1.0 / config.control_rate_hz, time_constant),
                                 sign, offset, encoder_noise, rng))
        layout.append(joints)
    with simulated_device(config, lower, upper, home, dynamics=lambda i: encoders[i]) as sim:
        driver = open_driver(config, len(home), link=sim.link, **sim.driver_options)
        yield MockRig(driver, kin, encoders, layout)
