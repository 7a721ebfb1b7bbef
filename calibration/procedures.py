"""The device side of the procedures: read joints, move to poses, step through jig and measurement poses.

Everything goes through the execution stack's drivers (``hidex.hardware``): readings are the
drive's FEEDBACK after a RESET (or a module's REPLY), averaged over several resets to beat
encoder noise; moves are checked, retimed joint paths streamed by ``execute`` with all its
watchdogs (``stop``: the command line's Ctrl-C handler, a controlled stop). What happens at each pose — the operator seats a jig or a tracker measures,
or the mock rig does it — is a callback, so hardware and simulation share this code.

The jig procedure never moves the robot: commanding motion while the zeros are unknown is
exactly what calibration exists to avoid. The operator brings the fingertips to each jig pose.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from hidex.calibration.fitting import CalibrationFailed
from hidex.calibration.kinematics import RobotKinematics
from hidex.calibration.points import Session
from hidex.hardware.config import RobotConfig
from hidex.hardware.driver import Driver, open_driver
from hidex.hardware.executor import StopRequest, execute
from hidex.hardware.prepare import prepare_joint_path

RESET_TIMEOUT_S = 2.0
AT_TARGET = 1e-5  # rad or m: closer than this, no move is needed


def read_joints(driver: Driver, readings: int) -> np.ndarray:
    """Mean of ``readings`` drive-frame joint readings (J,), the robot standing still."""
    with driver:
        samples = [driver.reset(RESET_TIMEOUT_S) for _ in range(readings)]
    return np.mean(samples, axis=0)


def move(driver: Driver, config: RobotConfig, kin: RobotKinematics, target: np.ndarray, what: str,
         stop: StopRequest | None = None) -> None:
    """Stream a checked rest-to-rest joint move from where the robot is to ``target`` (drive frame)."""
    with driver:
        start = driver.reset(RESET_TIMEOUT_S)
    if np.abs(target - start).max() < AT_TARGET:
        return
    lower, upper = kin.joint_map.drive_limits(*kin.model_limits())
    run = prepare_joint_path(np.stack((start, target)), config, lower, upper, tuple(kin.joint_names))
    report = execute(run, driver, stop=stop)
    if report.fault is not None:
        raise CalibrationFailed(f"moving to {what} stopped: {report.fault}: {report.message}")


def jig_readings(driver: Driver, poses: int, readings: int, seat: Callable[[int], None]) -> np.ndarray:
    """Readings (K, J) with the fingertips seated at each of the K jig poses in turn."""
    out = []
    for k in range(poses):
        seat(k)
        out.append(read_joints(driver, readings))
    return np.array(out)


def record_session(driver: Driver, config: RobotConfig, kin: RobotKinematics, targets: np.ndarray, readings: int,
                   at_pose: Callable[[int], None], stop: StopRequest | None = None) -> Session:
    """Move to each target (K, J drive frame), let ``at_pose`` measure, record the joint readings."""
    rows = []
    for k, target in enumerate(targets):
        move(driver, config, kin, target, f"pose {k}", stop)
        at_pose(k)
        rows.append(read_joints(driver, readings))
    return Session(np.arange(len(targets)), np.array(rows), tuple(kin.joint_names))


def hardware_driver(config: RobotConfig, joints: int) -> Driver:
    """The real link's driver, as ``hidex-run --hardware`` builds it (``open_driver``)."""
    return open_driver(config, joints)
