"""The device fault targets' settings (issue 11): every board target has a settings dataclass
checked at load, whose errors name the field in one line; and the device-level pieces the e2e
fault tests (tests/e2e/test_device_faults_*.py) rest on."""
import math
import subprocess
import sys

import pytest

from firmware_emu.bench.ends.board_assembly import FAULT_SETTINGS, GondolaBoard
from firmware_emu.devices.analog_fault import AnalogFault
from firmware_emu.devices.fault_timeline import FaultTimeline
from firmware_emu.devices.params import ScenarioError

LABEL = "faults.events[3]"

BAD = [
    ("gps", {"mode": "glitch"}, "faults.events[3].mode: must be one of outage, no_fix, jump"),
    ("gps", {"mode": "no_fix", "fix_type": 3}, "faults.events[3].fix_type: must be 0 (no fix) or 1"),
    ("gps", {"mode": "reset", "baud": 1234}, "faults.events[3].baud: must be 0 (the configured baud)"),
    ("gps", {"mode": "corrupt", "bit_error_rate": 2.0}, "faults.events[3].bit_error_rate: must be a probability"),
    ("gps", {"mode": "jump", "jump_ned_m": [1.0, 2.0]}, "faults.events[3].jump_ned_m"),
    ("compass", {"mode": "slow", "measure_ms": 5.0}, "faults.events[3].measure_ms: must be longer than the datasheet's 6 ms"),
    ("compass", {"mod": "no_ack"}, "faults.events[3].mod: unknown key"),
    ("compass", {"mode": "stuck", "heading_tenths": 3600}, "faults.events[3].heading_tenths"),
    ("anemometer", {"mode": "spin"}, "faults.events[3].mode: must be stall or spurious"),
    ("anemometer", {"mode": "spurious", "spurious_rate_hz": 0}, "faults.events[3].spurious_rate_hz: must be > 0"),
    ("wind_vane", {"mode": "noisy", "noise_v": -1.0}, "faults.events[3].noise_v: must be > 0"),
    ("wind_vane", {"mode": "frozen"}, "faults.events[3].mode"),
    ("gyro", {"mode": "bias_step"}, "faults.events[3].bias: must be non-zero for mode bias_step"),
    ("gyro", {"mode": "saturate", "rail": "middle"}, "faults.events[3].rail"),
    ("accelerometer", {"mode": "drift", "drift_per_s": 0.0}, "faults.events[3].drift_per_s: must be non-zero"),
    ("accelerometer", {"mode": "bias_step", "bias": 0.1, "axis": "z"}, "faults.events[3].axis"),
    ("accelerometer", {"mode": "disconnected", "disconnected_v": 7.0}, "faults.events[3].disconnected_v"),
    ("motor1", {"mode": "thrust_loss", "loss_fraction": 1.5}, "faults.events[3].loss_fraction: must be in (0, 1]"),
    ("motor2", {"mode": "relay_stuck", "direction": "up"}, "faults.events[3].direction: must be forward or reverse"),
    ("motor2", {"mode": "stuck_duty", "duty": "half"}, "faults.events[3].duty"),
    ("mcu", {"mode": "power_on"}, "faults.events[3].mode: must be brown_out or watchdog"),
    ("camera", {"mode": "blind"}, "faults.events[3].mode: must be lost or no_packets"),
]


def test_every_board_target_has_its_settings():
    assert set(GondolaBoard.fault_targets) == set(FAULT_SETTINGS)
    assert {"gps", "compass", "anemometer", "wind_vane", "gyro", "accelerometer", "motor1",
            "motor2", "mcu", "camera", "radio-down", "radio-up"} == set(FAULT_SETTINGS)


@pytest.mark.parametrize("target, settings, message", BAD, ids=[f"{t}-{i}" for i, (t, _, _) in enumerate(BAD)])
def test_bad_settings_fail_at_load_naming_the_field(target, settings, message):
    with pytest.raises(ScenarioError) as e:
        FAULT_SETTINGS[target].from_table(settings, LABEL)
    assert str(e.value).startswith(message) and "\n" not in str(e.value)


def test_a_bad_fault_setting_is_one_line_and_exit_2_before_the_run(tmp_path):
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "firmware_emu", "run", "--scenario", "checkout",
                        "--duration", "1", "--out", str(out), "--set",
                        'faults.events=[{at_s=0.5, target="compass", mode="slow", measure_ms=2.0}]'],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [
        "error: faults.events[0].measure_ms: must be longer than the datasheet's 6 ms, got 2.0"]
    assert not (out / "summary.json").exists()


def test_the_fault_timeline_answers_by_time_and_refuses_going_back():
    tl = FaultTimeline()
    assert not tl and tl.at(5.0) == (None, 0.0)
    a, b = AnalogFault(mode="bias_step", bias=1.0), AnalogFault(mode="saturate")
    tl.set(a, 1.0)
    tl.set(None, 2.0)
    tl.set(b, 3.0)
    assert tl.at(0.5) == (None, 0.0) and tl.at(1.0) == (a, 1.0) and tl.at(1.99) == (a, 1.0)
    assert tl.at(2.5) == (None, 0.0) and tl.at(9.0) == (b, 3.0)
    with pytest.raises(ValueError):
        tl.set(None, 2.5)


def test_analog_faults_act_through_the_sensors_transfer_function_and_clip_at_its_swing():
    k = 0.0125                                    # gyro: V per deg/s
    assert AnalogFault(mode="bias_step", bias=8.0).volts(2.5, 3.0, k, 0.25, 4.75) == pytest.approx(2.6)
    assert AnalogFault(mode="drift", drift_per_s=2.0).volts(2.5, 3.0, k, 0.25, 4.75) == pytest.approx(2.575)
    assert AnalogFault(mode="bias_step", bias=500.0).volts(2.5, 0.0, k, 0.25, 4.75) == 4.75
    assert AnalogFault(mode="saturate", rail="low").volts(2.5, 0.0, k, 0.25, 4.75) == 0.25
    assert AnalogFault(mode="disconnected", disconnected_v=0.0).volts(2.5, 0.0, k, 0.25, 4.75) == 0.0
    assert math.isfinite(AnalogFault(mode="drift", drift_per_s=-1.0).volts(2.5, 1e9, k, 0.25, 4.75))
