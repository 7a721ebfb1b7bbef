"""Bus-load and serial-budget arithmetic: classic CAN frame bits, CAN FD frame times, link loads."""

import pytest

from hidex.hardware.busload import (
    BudgetError,
    CanTiming,
    Traffic,
    check_can_load,
    check_serial_load,
    classic_frame_bits,
    fd_frame_time,
    serial_load,
)
from hidex.hardware.can_driver import check_can_budget
from hidex.hardware.config import CanLink, default_config
from hidex.hardware.serial_driver import check_serial_budget

PERIOD_12K = 1 / 12_000


def test_classic_can_frame_lengths_without_and_with_worst_case_stuffing():
    assert classic_frame_bits(2) == (63, 75)
    assert classic_frame_bits(8) == (111, 135)
    # 8-byte frames at 1 Mbit/s: 7.4 k ... 9.0 k frames/s
    assert 1e6 / 135 == pytest.approx(7.4e3, rel=0.01)
    assert 1e6 / 111 == pytest.approx(9.0e3, rel=0.01)


@pytest.mark.parametrize(
    "payload, data_rate, nominal_us, worst_us, per_period",
    [
        (8, 2e6, 77.5, 90.0, (0.93, 1.08)),
        (8, 5e6, 48.4, 55.8, (1.49, 1.72)),
        (8, 8e6, 41.1, 47.2, (1.76, 2.03)),
        (16, 5e6, 61.2, 71.8, (1.16, 1.36)),
        (16, 8e6, 49.1, 57.2, (1.46, 1.70)),
    ],
)
def test_can_fd_frame_times_and_frames_per_12khz_period(payload, data_rate, nominal_us, worst_us, per_period):
    nominal, worst = fd_frame_time(payload, 1e6, data_rate)
    assert nominal * 1e6 == pytest.approx(nominal_us, abs=0.06)
    assert worst * 1e6 == pytest.approx(worst_us, abs=0.06)
    assert PERIOD_12K / worst == pytest.approx(per_period[0], abs=0.01)
    assert PERIOD_12K / nominal == pytest.approx(per_period[1], abs=0.01)


def test_one_packed_classic_frame_per_cycle_overloads_1_mbit():
    load = check_can_load([Traffic("cmd", 8, 12_000)], CanTiming(False, 1e6), limit=10.0)
    assert (load.nominal, load.worst) == pytest.approx((1.33, 1.62), abs=0.01)  # 133-162 %: one classic frame per 12 kHz cycle does not fit 1 Mbit/s


def test_four_frames_per_cycle_is_5_to_6_5_times_the_bus():
    load = check_can_load([Traffic("per axis", 8, 48_000)], CanTiming(False, 1e6), limit=10.0)
    assert 5.3 <= load.nominal and load.worst <= 6.5


def test_classic_can_at_12khz_is_refused_with_the_numbers():
    cfg = default_config("ddhand")
    classic = cfg.__class__(**{**cfg.__dict__, "link": CanLink(fd=False, nominal_bitrate=1_000_000)})
    with pytest.raises(BudgetError) as err:
        check_can_budget(classic)
    assert "classic CAN 1 Mbit/s" in str(err.value) and "set-points" in str(err.value)


def test_default_can_fd_stream_fits_with_feedback_and_status():
    load = check_can_budget(default_config("ddhand"))
    assert 0.6 < load.nominal < load.worst <= 0.9


def test_can_fd_2_mbit_data_phase_is_refused():
    cfg = default_config("ddhand")
    slow = cfg.__class__(**{**cfg.__dict__, "link": CanLink(data_bitrate=2_000_000)})
    with pytest.raises(BudgetError, match=r"CAN FD 1/2 Mbit/s would be \d+\.\.\d+ % loaded"):
        check_can_budget(slow)


def test_serial_frame_time_of_a_module_frame_at_57600_and_115200_baud():
    # one 79-byte module frame (protobuf + delimiters) at 57600 baud, 8N1: 13.7 ms; 16 modules 219 ms
    load = serial_load([Traffic("frame", 79, 1.0)], 57_600)
    assert load.worst * 1e3 == pytest.approx(13.7, abs=0.05)
    assert 16 * load.worst * 1e3 == pytest.approx(219, abs=1)
    assert serial_load([Traffic("frame", 79, 1.0)], 115_200).worst * 1e3 == pytest.approx(6.9, abs=0.05)
    # 500 Hz x 16 modules x 79 B on one line needs about 6.3 Mbaud
    assert serial_load([Traffic("all", 79, 500 * 16)], 6.32e6).worst == pytest.approx(1.0, abs=0.01)


def test_500hz_setpoints_over_57600_baud_are_refused():
    with pytest.raises(BudgetError, match="57600 baud would be"):
        check_serial_load([Traffic("set-points", 79, 500 * 2)], 57_600, 0.7)


def test_chunked_delta_stream_fits_two_modules_but_not_three_at_57600():
    cfg = default_config("delta_array")
    assert check_serial_budget(cfg, 18).worst < 0.7  # 6 robots = 2 modules
    with pytest.raises(BudgetError, match="3 modules"):
        check_serial_budget(cfg, 36)  # 12 robots = 3 modules
