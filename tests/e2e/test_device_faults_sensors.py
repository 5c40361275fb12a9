"""Fault targets `anemometer`, `wind_vane`, `gyro`, `accelerometer` and `camera` in the closed
loop (issue 11): one flight of the check-out bench (1 m/s from the east, the hull facing it, so
the sensors sit still and a fault's effect stands out), the faults in windows on their own
devices. What the firmware sends, and what the ground station shows."""
import statistics

import pytest

from tests.e2e.device_fault_rig import NO_SCRIPT, fault_flight

ARRIVAL_S = 0.05            # an IMU packet's trip (T1 -> UART1 -> radio -> station) and sampling
CODES_PER_V = 1024 / 5.0    # the ADC's 10 bits over 0..5 V
PERIOD_1MPS_S = 0.85        # thesis table 4.1: the pulse period at 1 m/s

EVENTS = [
    {"at_s": 3.0, "until_s": 6.0, "target": "anemometer", "mode": "stall"},
    {"at_s": 9.0, "until_s": 11.0, "target": "anemometer", "mode": "spurious", "spurious_rate_hz": 5.0},
    {"at_s": 3.0, "until_s": 7.0, "target": "wind_vane", "mode": "stuck"},
    {"at_s": 9.0, "until_s": 12.0, "target": "wind_vane", "mode": "noisy", "noise_v": 1.0},
    {"at_s": 2.0, "until_s": 4.0, "target": "gyro", "mode": "bias_step", "bias": 10.0},
    {"at_s": 5.0, "until_s": 7.0, "target": "gyro", "mode": "drift", "drift_per_s": 2.0},
    {"at_s": 8.0, "until_s": 9.0, "target": "gyro", "mode": "saturate", "rail": "high"},
    {"at_s": 10.0, "until_s": 11.0, "target": "gyro", "mode": "disconnected"},
    {"at_s": 2.0, "until_s": 4.0, "target": "accelerometer", "mode": "bias_step", "bias": 0.2, "axis": "x"},
    {"at_s": 5.0, "until_s": 6.0, "target": "accelerometer", "mode": "saturate", "rail": "low", "axis": "y"},
    {"at_s": 8.0, "until_s": 9.0, "target": "accelerometer", "mode": "disconnected", "disconnected_v": 5.0},
    {"at_s": 3.0, "until_s": 5.0, "target": "camera", "mode": "lost"},
    {"at_s": 7.0, "until_s": 10.0, "target": "camera", "mode": "no_packets"},
]


@pytest.fixture(scope="module")
def flight():
    return fault_flight("checkout", 13.0, EVENTS, NO_SCRIPT + ("wind.from_deg=90", "initial.yaw_deg=90"))


def mean(flight, field, t0, t1):
    return statistics.fmean(f[field] for f in flight.imu_between(t0, t1))


def test_a_stalled_anemometer_reads_0_with_its_flag_and_the_station_shows_it(flight):
    assert flight.status_share("anemo_stall", 1.5, 3.0) == 0.0
    lost = flight.status_first("anemo_stall", 1, 3.0)
    # the T3 time-out fires 1 s after the last pulse, which came at most one period before 3 s
    assert 3.0 + 1.0 - PERIOD_1MPS_S <= lost <= 3.0 + 1.0 + ARRIVAL_S, lost
    assert all(f["anemo_period_ticks"] == 0 for f in flight.imu_between(lost, 6.0))
    back = flight.status_first("anemo_stall", 0, 6.0)
    assert back <= 6.0 + PERIOD_1MPS_S + 0.02 + ARRIVAL_S, back      # the first pulse (20 ms sampling)
    assert flight.fault_share("anemometer", lost + 0.1, 6.0) == 1.0
    assert flight.event_times("gondola_status", bit="anemo_stall", state="raised")


def test_spurious_pulses_shorten_the_periods_the_firmware_reports(flight):
    true_ticks = PERIOD_1MPS_S * 28_800
    periods = [f["anemo_period_ticks"] for f in flight.imu_between(9.5, 11.0)]
    assert statistics.median(periods) < 0.5 * true_ticks, periods
    before = [f["anemo_period_ticks"] for f in flight.imu_between(7.5, 9.0)]
    assert statistics.median(before) == pytest.approx(true_ticks, rel=0.08)
    assert flight.board.devices.anemometer.spurious_pulses >= 5


def test_a_stuck_vane_gives_one_code_and_the_station_flags_it_after_vane_stuck_s(flight):
    codes = {f["vane_raw"] for f in flight.imu_between(3.0 + ARRIVAL_S, 7.0)}
    assert len(codes) == 1
    seen = flight.fault_first("wind_vane", True, 3.0)
    assert 3.0 + 2.0 <= seen <= 3.0 + 2.0 + 0.1 + ARRIVAL_S, seen       # vane_stuck_s = 2 s
    assert flight.fault_first("wind_vane", False, seen) <= 7.0 + 0.1 + ARRIVAL_S


def test_a_noisy_vane_scatters_its_codes(flight):
    quiet = statistics.pstdev(f["vane_raw"] for f in flight.imu_between(7.5, 9.0))
    noisy = statistics.pstdev(f["vane_raw"] for f in flight.imu_between(9.0 + ARRIVAL_S, 12.0))
    # 50 mV of cable noise over 4 averaged samples: 5 codes; 1 V more: about 100 codes
    assert quiet < 10 and noisy > 60, (quiet, noisy)


def test_gyro_faults_move_its_code_as_the_fault_says(flight):
    codes_per_dps = 0.0125 * CODES_PER_V
    step = mean(flight, "gyro_raw", 2.05, 2.5) - mean(flight, "gyro_raw", 1.5, 1.95)
    assert step == pytest.approx(10.0 * codes_per_dps, abs=2.0)           # 25.6 codes
    drift = mean(flight, "gyro_raw", 6.8, 7.0) - mean(flight, "gyro_raw", 4.5, 4.95)
    assert drift == pytest.approx(2.0 * 1.9 * codes_per_dps, abs=2.5)      # 4 deg/s after 2 s
    assert {f["gyro_raw"] for f in flight.imu_between(8.0 + ARRIVAL_S, 9.0)} == {int(4.75 * CODES_PER_V)}
    assert {f["gyro_raw"] for f in flight.imu_between(10.0 + ARRIVAL_S, 11.0)} == {0}
    after = mean(flight, "gyro_raw", 11.5, 12.5)
    assert after == pytest.approx(mean(flight, "gyro_raw", 1.5, 1.95), abs=3.0)
    # the station's plausibility checks refuse the packet at each rail step (a jump no hull makes)
    rejected = flight.event_times("implausible", packet="IMU", check="gyro_raw")
    assert any(8.0 <= t <= 8.1 for t in rejected) and any(10.0 <= t <= 10.1 for t in rejected)


def test_accelerometer_faults_act_on_the_axis_they_name(flight):
    codes_per_g = 0.27 * CODES_PER_V
    dx = mean(flight, "accel_x_raw", 2.05, 4.0) - mean(flight, "accel_x_raw", 1.0, 1.95)
    dy = mean(flight, "accel_y_raw", 2.05, 4.0) - mean(flight, "accel_y_raw", 1.0, 1.95)
    assert dx == pytest.approx(0.2 * codes_per_g, abs=1.0) and abs(dy) < 1.0   # 11 codes on x only
    y = {f["accel_y_raw"] for f in flight.imu_between(5.0 + ARRIVAL_S, 6.0)}
    x = {f["accel_x_raw"] for f in flight.imu_between(5.0 + ARRIVAL_S, 6.0)}
    assert y == {0} and max(x) - min(x) <= 2
    both = flight.imu_between(8.0 + ARRIVAL_S, 9.0)
    assert {(f["accel_x_raw"], f["accel_y_raw"]) for f in both} == {(1023, 1023)}


def test_the_camera_losing_the_airship_and_going_silent_are_what_the_station_shows(flight):
    assert flight.fault_share("camera", 3.1, 5.0) == 1.0
    assert flight.fault_first("camera", False, 3.1) <= 5.0 + 0.1 + ARRIVAL_S
    # silent: the camera link is lost after the station's link_timeout_s (1 s)
    silent = flight.fault_first("camera_link", True, 7.0)
    assert 7.0 + 1.0 <= silent <= 7.0 + 1.0 + 0.1 + ARRIVAL_S, silent
    assert flight.fault_first("camera_link", False, silent) <= 10.0 + 0.1 + ARRIVAL_S
    assert flight.board.camera.frames_not_sent == pytest.approx(3.0 / 0.02, abs=1)
