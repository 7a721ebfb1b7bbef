"""Where the fingertips go during calibration, in each robot's own frame (metres).

* Jig poses (joint zeros, carriage offsets): a few known fingertip positions that move every
  joint by more than its ``min_spread``, so signs are measured, not assumed. The DDHand's
  first pose is the occluded-grasp calibration location in the hand frame (−2.4, −7.3 cm);
  the delta's are two heights on the robot axis and one off it.
* Measurement poses (frames): spread over a box well inside the reachable set by farthest-
  point sampling from one of its corners (deterministic; no three of the first four on one
  line, so a rejected outlier never leaves a degenerate set), fingers mirrored about the hand's centre
  line so they never cross; every delta robot takes the same local pose at the same time
  (neighbours are 4.3 cm apart, the poses stay within 1.2 cm of the axis).
"""

from __future__ import annotations

import numpy as np

from hidex.calibration.kinematics import HandKinematics, RobotKinematics
from hidex.errors import HidexError

HAND_JIG = np.array([[-0.024, -0.073], [-0.010, -0.055], [-0.012, -0.080]])  # finger 1 (X, Z); finger 2 mirrored
DELTA_JIG = np.array([[0.0, 0.0, 0.065], [0.0, 0.0, 0.095], [0.010, 0.0, 0.080]])  # platform-centre tip, no length
HAND_BOX = ((-0.022, -0.006), (-0.078, -0.055))  # finger 1 X and Z ranges
DELTA_RADIUS, DELTA_HEIGHTS = 0.012, (0.065, 0.100)
GRID = 5


def _hand_pose(x: float, z: float) -> np.ndarray:
    return np.array([[x, 0.0, z], [-x, 0.0, z]])


def _delta_pose(kin: RobotKinematics, p: np.ndarray) -> np.ndarray:
    return np.repeat((p + np.array([0.0, 0.0, kin.fingertip_length]))[None], kin.fingers, axis=0)


def jig_poses(kin: RobotKinematics) -> np.ndarray:
    """(K, F, 3) robot-frame fingertip positions of the default jig."""
    if isinstance(kin, HandKinematics):
        return np.array([_hand_pose(x, z) for x, z in HAND_JIG])
    return np.array([_delta_pose(kin, p) for p in DELTA_JIG])


def _farthest_first(candidates: np.ndarray, count: int) -> np.ndarray:
    chosen = [int(np.argmax(np.linalg.norm(candidates - candidates.mean(axis=0), axis=1)))]  # a corner
    distance = np.linalg.norm(candidates - candidates[chosen[0]], axis=1)
    while len(chosen) < count:
        chosen.append(int(np.argmax(distance)))
        distance = np.minimum(distance, np.linalg.norm(candidates - candidates[chosen[-1]], axis=1))
    return candidates[chosen]


def measurement_poses(kin: RobotKinematics, count: int) -> np.ndarray:
    """(count, F, 3) robot-frame fingertip positions spread over the calibration box."""
    if isinstance(kin, HandKinematics):
        (x0, x1), (z0, z1) = HAND_BOX
        grid = np.array([(x, 0.0, z) for x in np.linspace(x0, x1, GRID) for z in np.linspace(z0, z1, GRID)])
    else:
        r = np.linspace(-DELTA_RADIUS, DELTA_RADIUS, GRID)
        grid = np.array([(x, y, z) for x in r for y in r for z in np.linspace(*DELTA_HEIGHTS, GRID)
                         if np.hypot(x, y) <= DELTA_RADIUS + 1e-12])
    if not 3 <= count <= len(grid):
        raise HidexError(f"--poses: between 3 and {len(grid)} measurement poses, got {count}")
    picked = _farthest_first(grid, count)
    if isinstance(kin, HandKinematics):
        poses = np.array([_hand_pose(x, z) for x, _, z in picked])
    else:
        poses = np.array([_delta_pose(kin, p) for p in picked])
    _, ok = kin.local_ik(poses)
    if not ok.all():
        raise HidexError(f"measurement pose {int(np.argmin(ok.all(axis=1)))} is outside this rig's reach or joint limits")
    return poses
