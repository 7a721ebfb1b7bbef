"""Rig files with calibration: the shipped examples, every bad field named, a lossless round trip."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from hidex.hardware.rig_fields import RigError
from hidex.hardware.rig_model import JointMap, ProcedureRecord
from hidex.calibration.rig_write import read_document, write_rig
from hidex.cli.calibrate import main as calibrate
from hidex.cli.run import main as run  # at import: its progress bar binds sys.stderr then
from hidex.hardware.config import load_rig

RIGS = Path(__file__).resolve().parents[1] / "calibration" / "rigs"
DDHAND = "robot: ddhand\ncan: {interface: virtual, channel: x}\n"
DELTA = "robot: delta_array\nserial: {port: /dev/null}\n"
HAND = "hand: {pose: [0, 0, 0.11, 0, 0, 0, 1]}\n"


def rig(tmp_path, text):
    path = tmp_path / "rig.yaml"
    path.write_text(text)
    return path


def test_the_example_rigs_load_with_their_calibration():
    hand = load_rig(RIGS / "ddhand.yaml", "ddhand").calibration
    assert hand.joints.count == 4 and np.allclose(hand.hand.pose, [-0.01, 0, 0.083, 0, 0, 0, 1])
    delta = load_rig(RIGS / "delta_array.yaml", "delta_array").calibration
    assert delta.deltas.count == 6 and delta.joints.count == 18 and delta.tolerance_m == 0.02


def test_a_rig_without_calibration_sections_is_nominal(tmp_path):
    c = load_rig(rig(tmp_path, DDHAND)).calibration
    assert c.joints is None and c.hand is None and c.records == {}
    assert np.array_equal(c.joint_map(4).to_drive([1.0, 2.0, 3.0, 4.0]), [1.0, 2.0, 3.0, 4.0])


@pytest.mark.parametrize(
    "text, field, words",
    [
        (DDHAND + "joints: {sign: [1, 1, 1, 1], zero_offset: [0, 0, 0, 0], signs: 1}\n", "joints.signs", "unknown key"),
        (DDHAND + "joints: {sign: [1, 1, 1], zero_offset: [0, 0, 0]}\n", "joints.sign", "4 entries"),
        (DDHAND + "joints: {sign: [1, 2, 1, 1], zero_offset: [0, 0, 0, 0]}\n", "joints.sign[1]", "1 or -1"),
        (DDHAND + "joints: {sign: [1, 1, 1, 1], zero_offset: [0, .nan, 0, 0]}\n", "joints.zero_offset[1]", "finite"),
        (DDHAND + "joints: {sign: [1, 1, 1, 1], zero_offset: [0, 0, 0]}\n", "joints.zero_offset", "4 entries"),
        (DDHAND + "joints: {sign: [1, 1, 1, 1], zero_offset: [0, 0, 0, 0], lower: [0, 0, 0, 1], upper: [1, 1, 1, 1]}\n",
         "joints.lower[3]", "below upper[3]"),
        (DDHAND + "joints: {sign: [1, 1, 1, 1], zero_offset: [0, 0, 0, zero]}\n", "joints.zero_offset[3]", "number"),
        (DDHAND + "hand: {pose: [0, 0, 0.11, 0, 0, 1, 1]}\n", "hand.pose", "unit quaternion"),
        (DDHAND + "hand: {pose: [0, 0, 0.11, 0, 0, 0, 0]}\n", "hand.pose", "length 0"),
        (DDHAND + "hand: {pose: [0, 0, .inf, 0, 0, 0, 1]}\n", "hand.pose[2]", "finite"),
        (DDHAND + "hand: {pose: [0, 0, 0.11]}\n", "hand.pose", "7 numbers"),
        (DDHAND + HAND.replace("}", ", fingertip: {end_offset_x: -1}}"), "hand.fingertip.end_offset_x", "> 0"),
        (DDHAND + "deltas: {base_poses: [[0, 0, 0, 0, 0, 0, 1]]}\n", "deltas", "unknown key"),
        (DDHAND + "control_rate_hz: .inf\n", "control_rate_hz", "finite"),
        (DELTA + "deltas: {base_poses: [[0, 0, 0, 0, 0, 0, 1]]}\njoints: {sign: [1, 1, 1, 1], zero_offset: [0, 0, 0, 0]}\n",
         "joints.sign", "3 (3 per robot"),
        (DELTA + "deltas: {base_poses: [[0, 0, 0, 0, 0, 0.8, 0.8]]}\n", "deltas.base_poses[0]", "unit quaternion"),
        (DELTA + "deltas: {base_poses: [], fingertip_length: 0}\n", "deltas.base_poses", "one pose per"),
        (DELTA + "deltas: {base_poses: [[0, 0, 0, 0, 0, 0, 1]], fingertip_length: -0.01}\n", "deltas.fingertip_length",
         "≥ 0"),
        (DDHAND + "calibrated: {frames: {date: yesterday, method: m, points: 3, rms_m: 0, max_m: 0, tolerance_m: 0.001}}\n",
         "calibrated.frames.date", "ISO 8601"),
        (DDHAND + "calibrated: {frames: {date: 2024-05-01, method: m, points: 3, rms_m: 0, max_m: 0}}\n",
         "calibrated.frames.tolerance_m", "missing"),
        (DDHAND + "calibrated: {tuning: {}}\n", "calibrated.tuning", "unknown key"),
    ],
)
def test_a_bad_calibration_field_is_named(tmp_path, text, field, words):
    with pytest.raises(RigError) as err:
        load_rig(rig(tmp_path, text))
    message = str(err.value)
    assert message.startswith(f"{tmp_path / 'rig.yaml'}: {field}: ") and words in message and "\n" not in message


def test_exponent_floats_and_dates_read_as_numbers_and_iso_text(tmp_path):
    text = DDHAND + ("joints: {sign: [1, -1, 1, 1], zero_offset: [1e-4, 0, 0, 0]}\ncalibrated:\n"
                     "  joint_zeros: {date: 2024-05-01T14:30:00Z, method: jig, points: 6, rms_m: 1e-5, max_m: 2e-5,"
                     " tolerance_m: 0.001}\n")
    c = load_rig(rig(tmp_path, text)).calibration
    assert c.joints.zero_offset[0] == 1e-4 and c.joints.sign[1] == -1
    assert c.records["joint_zeros"].date.startswith("2024-05-01T14:30:00")


def test_write_then_load_gives_the_same_calibration(tmp_path):
    source = RIGS / "ddhand.yaml"
    c = load_rig(source).calibration
    record = ProcedureRecord("2024-05-01T10:00:00Z", "jig", 6, 1e-5, 2e-5, 1e-3, (1e-5, 2e-5), (3,))
    changed = dataclasses.replace(c, joints=JointMap(np.array([1.0, -1, 1, 1]), np.array([0.01, -0.02, 0.0, 0.5]),
                                                     c.joints.lower, c.joints.upper),
                                  records={"joint_zeros": record})
    out = tmp_path / "out.yaml"
    write_rig(out, read_document(source), changed)
    back = load_rig(out)
    assert back.link == load_rig(source).link  # the link is kept
    assert np.array_equal(back.calibration.joints.sign, changed.joints.sign)
    assert np.allclose(back.calibration.joints.zero_offset, changed.joints.zero_offset, rtol=1e-9, atol=0)
    assert np.allclose(back.calibration.hand.pose, c.hand.pose)
    assert back.calibration.records["joint_zeros"].outliers == (3,)


@pytest.mark.parametrize("command", [
    ["hidex-run", "--robot", "ddhand", "peg_in_hole_side", "--hardware", "--rig", "{rig}"],
    ["hidex-calibrate", "verify", "--rig", "{rig}", "--session", "s.csv", "--measured", "m.csv"],
])
def test_a_bad_rig_field_exits_2_with_one_line_from_both_commands(tmp_path, capsys, command):
    path = rig(tmp_path, DDHAND + "hand: {pose: [0, 0, 0.11, 0, 0, 1, 1]}\n")
    main = run if command[0] == "hidex-run" else calibrate
    code = main([a.format(rig=path) for a in command[1:]])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and f"{path}: hand.pose: quaternion" in err
