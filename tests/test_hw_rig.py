"""Rig files: a minimal YAML names the link; every mistake names the file and the field."""

import pytest

from hidex.hardware.config import CanLink, RigError, SerialLink, load_rig


def rig(tmp_path, text):
    path = tmp_path / "rig.yaml"
    path.write_text(text)
    return path


def test_minimal_ddhand_rig(tmp_path):
    cfg = load_rig(rig(tmp_path, "robot: ddhand\ncan: {interface: socketcan, channel: can0, data_bitrate: 8000000}\n"))
    assert isinstance(cfg.link, CanLink) and cfg.link.channel == "can0" and cfg.link.data_bitrate == 8_000_000
    assert cfg.hardware and cfg.control_rate_hz == 12_000 and cfg.source.endswith("rig.yaml")


def test_delta_rig_with_overrides(tmp_path):
    text = ("robot: delta_array\nserial: {port: /dev/ttyUSB0, baudrate: 115200}\n"
            "limits: {velocity: [0.01, 0.02, 0.03]}\nstream: {module_ids: [3, 4]}\n")
    cfg = load_rig(rig(tmp_path, text), "delta_array")
    assert isinstance(cfg.link, SerialLink) and cfg.link.baudrate == 115_200
    assert cfg.limits.velocity == (0.01, 0.02, 0.03) and cfg.stream.module_ids == (3, 4)


@pytest.mark.parametrize(
    "text, field",
    [
        ("robot: hand\n", "robot"),
        ("robot: ddhand\n", "can"),
        ("robot: ddhand\ncan: {chanel: can0}\n", "can.chanel"),
        ("robot: ddhand\ncan: {fd: yes please}\n", "can.fd"),
        ("robot: ddhand\ncan: {data_bitrate: -5}\n", "can.data_bitrate"),
        ("robot: ddhand\ncan: {node_id: 16}\n", "can.node_id"),
        ("robot: ddhand\ncan: {}\nlimits: {velocity: fast}\n", "limits.velocity"),
        ("robot: ddhand\ncan: {}\nspeed: 3\n", "speed"),
        ("robot: delta_array\nserial: {baudrate: 57600}\n", "serial.port"),
        ("robot: delta_array\nserial: {port: /dev/x}\nstream: {retries: 1.5}\n", "stream.retries"),
        ("robot: delta_array\nserial: {port: /dev/x}\ngrip: {stiffness: 0}\n", "grip.stiffness"),
        ("robot: ddhand\ncan: {}\ngrip: {min_force: -0.1}\n", "grip.min_force"),
        ("robot: ddhand\ncan: {}\ngrip: {hold_margin: -0.1}\n", "grip.hold_margin"),
        ("- just a list\n", ""),
    ],
)
def test_bad_rig_names_file_and_field(tmp_path, text, field):
    with pytest.raises(RigError) as err:
        load_rig(rig(tmp_path, text))
    message = str(err.value)
    assert message.startswith(str(tmp_path / "rig.yaml")) and "\n" not in message
    assert f": {field}:" in message if field else True


def test_a_rig_sets_the_grip_and_a_zero_floor_is_allowed(tmp_path):
    cfg = load_rig(rig(tmp_path, "robot: ddhand\ncan: {}\ngrip: {stiffness: 900, min_force: 0}\n"))
    assert cfg.grip.stiffness == 900.0 and cfg.grip.min_force == 0.0 and cfg.grip.max_force == 1.0
    assert cfg.grip.hold_margin == 0.2  # the rig's default where the file does not set it
    assert load_rig(rig(tmp_path, "robot: ddhand\ncan: {}\ngrip: {hold_margin: 0}\n")).grip.hold_margin == 0.0


def test_the_progress_bar_writes_to_stderr_as_it_is_when_the_bar_is_made(monkeypatch):
    import io

    from hidex.progress import ProgressBar

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    stream = Terminal()
    monkeypatch.setattr("sys.stderr", stream)
    bar = ProgressBar("run", 2.0)
    bar(0.5)
    bar.close()
    assert bar.stream is stream and "50%" in stream.getvalue()


def test_rig_for_the_other_robot_is_refused(tmp_path):
    with pytest.raises(RigError, match="rig is for 'ddhand' but --robot is 'delta_array'"):
        load_rig(rig(tmp_path, "robot: ddhand\ncan: {}\n"), "delta_array")


def test_missing_and_unparsable_files(tmp_path):
    with pytest.raises(RigError, match="no such rig file"):
        load_rig(tmp_path / "none.yaml")
    with pytest.raises(RigError, match="not YAML"):
        load_rig(rig(tmp_path, "robot: [ddhand\n"))
