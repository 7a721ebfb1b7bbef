"""Rig calibration: joint zeros, hand and delta frames, checks against the paper's start tolerances.

Modules (docs/calibration.md): ``rig_model`` / ``rig_fields`` / ``rig_write`` (the rig file's
calibration sections), ``fitting`` (joint-map and Kabsch fits, degeneracy and tolerance
checks), ``kinematics`` (robot-frame kinematics of a rig), ``estimate`` (readings and points to a
calibrated rig), ``procedures`` (the device side, through the drivers), ``adapter``
(``calibrated_robot``: the model to execute with), ``mock`` / ``perturb`` / ``effect`` (mock rigs
with a hidden truth, what miscalibration does), ``points`` (file formats), ``bench``.
Only the rig model is imported here: ``hidex.hardware.config`` reads rig files through this package.
"""

from hidex.calibration.rig_model import TOLERANCE_M, JointMap, RigCalibration

__all__ = ["TOLERANCE_M", "JointMap", "RigCalibration"]
