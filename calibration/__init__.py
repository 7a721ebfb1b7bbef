"""Rig calibration: joint zeros, hand and delta frames, checks against the paper's start tolerances.

Modules (docs/calibration.md): ``rig_write`` (writes the rig file's calibration sections, which
``hidex.hardware.rig_model`` / ``rig_fields`` define and read with the rest of the rig), ``fitting`` (joint-map and Kabsch fits, degeneracy and tolerance
checks), ``kinematics`` (robot-frame kinematics of a rig), ``estimate`` (readings and points to a
calibrated rig), ``procedures`` (the device side, through the drivers), ``adapter``
(``calibrated_robot``: the model to execute with), ``mock`` / ``perturb`` / ``effect`` (mock rigs
with a hidden truth, what miscalibration does), ``points`` (file formats); the benchmark is
``benchmarks/calibration.py``. The rig model is re-exported here; the package sits above
``hidex.hardware`` and ``hidex.sim`` (it drives the robot and its mocks), never below them.
"""

from hidex.hardware.rig_model import TOLERANCE_M, JointMap, RigCalibration

__all__ = ["TOLERANCE_M", "JointMap", "RigCalibration"]
