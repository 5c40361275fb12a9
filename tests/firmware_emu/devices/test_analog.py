"""Gyro, accelerometer and wind vane: docs/architecture.md's transfer functions, noise, purity,
and agreement with the ground station's calibration (groundstation/calibration.py)."""
import math
import random

import numpy as np
import pytest

from groundstation.calibration import Calibration

from firmware_emu import board
from firmware_emu.devices import (Accelerometer, AccelerometerParams, Gyro, GyroParams, WindVane,
                                  WindVaneParams)
from firmware_emu.mcu import IDLE, MCU

from .helpers import constant, scripted

CAL = Calibration()
LSB_V = 5.0 / 1024


def adc_code(v):
    """docs/architecture.md ADC row (what the MCU's ADC does)."""
    return min(max(math.floor(v * 1024 / 5.0), 0), 1023)


QUIET_GYRO = GyroParams(noise_dps=0.0, temperature_noise_v=0.0)


def test_gyro_rate_transfer_function_and_the_calibration_inverse_agree():
    for r_dps in np.linspace(-140, 140, 57):
        g = Gyro(QUIET_GYRO, 1, constant(rates_body_rps=(0.0, 0.0, math.radians(r_dps))))
        v = g.rate_volts(0.1)
        assert v == pytest.approx(2.50 + 0.0125 * r_dps, abs=1e-12)
        # the calibration reads the code's centre: within half a code = 0.195 deg/s
        assert CAL.gyro_rate_dps(adc_code(v)) == pytest.approx(r_dps, abs=0.5 * LSB_V / 0.0125 + 1e-9)


def test_gyro_clips_at_its_output_swing():
    fast = Gyro(QUIET_GYRO, 1, constant(rates_body_rps=(0, 0, math.radians(400))))
    assert fast.rate_volts(0.0) == 4.75
    fast_ccw = Gyro(QUIET_GYRO, 1, constant(rates_body_rps=(0, 0, math.radians(-400))))
    assert fast_ccw.rate_volts(0.0) == 0.25


def test_gyro_bias_and_temperature_output():
    g = Gyro(GyroParams(noise_dps=0.0, temperature_noise_v=0.0, bias_dps=1.5, temperature_c=40.0),
             1, constant())
    assert g.rate_volts(0.0) == pytest.approx(2.50 + 0.0125 * 1.5, abs=1e-12)
    v = g.temperature_volts(0.0)
    assert v == pytest.approx(2.50 + 0.0084 * 15.0, abs=1e-12)
    assert CAL.gyro_temperature_c(adc_code(v)) == pytest.approx(40.0, abs=0.5 * LSB_V / 0.0084)


def test_gyro_noise_is_the_adxrs150s_over_its_bandwidth_and_correlated_within_12_5_ms():
    g = Gyro(GyroParams(), 21, constant())
    v = np.array([g.rate_volts(k * 0.005) for k in range(40_000)])       # the firmware's 5 ms
    rate_noise = (v - 2.5) / 0.0125
    # 0.40 deg/s rms (module docstring); 40 000 samples in 16 000 cells: std good to < 1 %
    assert rate_noise.std() == pytest.approx(0.40, rel=0.03)
    # consecutive 5 ms samples share a 12.5 ms cell 60 % of the time: correlation 0.6 +- 0.05
    assert np.corrcoef(rate_noise[:-1], rate_noise[1:])[0, 1] == pytest.approx(0.6, abs=0.05)


def test_accelerometer_reads_specific_force_and_the_calibration_inverse_agrees():
    cal_tol = 0.5 * LSB_V / 0.27 * 9.81 + 1e-9             # half a code: 0.089 m/s^2
    quiet = AccelerometerParams(noise_g=0.0)
    for pitch_deg in (-30, -5, 0, 5, 30):
        th = math.radians(pitch_deg)
        f = (9.81 * math.sin(th), 0.0, -9.81 * math.cos(th))    # at rest, nose up by theta
        a = Accelerometer(quiet, 1, constant(specific_force_gondola_mps2=f))
        vx, vy = a.x_volts(0.0), a.y_volts(0.0)
        assert vx == pytest.approx(2.50 + 0.27 * math.sin(th), abs=1e-12)
        assert vy == pytest.approx(2.50, abs=1e-12)
        assert CAL.accel_specific_force_mps2(adc_code(vx), "x") == pytest.approx(f[0], abs=cal_tol)
    # about 55 codes per g (the thesis's 512 -> 567)
    one_g = Accelerometer(quiet, 1, constant(specific_force_gondola_mps2=(9.81, 9.81, 0.0)))
    assert adc_code(one_g.x_volts(0)) - adc_code(2.5) == 55
    assert adc_code(one_g.y_volts(0)) - adc_code(2.5) == 55


def test_accelerometer_noise_is_below_one_code():
    a = Accelerometer(AccelerometerParams(), 4, constant())
    v = np.array([a.x_volts(k * 0.01) for k in range(5000)])
    assert (v - 2.5).std() / 0.27 == pytest.approx(0.002, rel=0.05)    # 2 mg rms
    assert (v - 2.5).std() < LSB_V


@pytest.mark.parametrize("from_deg", [0.0, 45.0, 90.0, 180.0, 270.0, 359.0])
def test_ground_vane_reads_where_the_ground_wind_comes_from(from_deg):
    a = math.radians(from_deg)
    wind = (-3.0 * math.cos(a), -3.0 * math.sin(a), 0.0)        # blows towards from + 180
    vane = WindVane(WindVaneParams(cable_noise_v=0.0), 1,
                    constant(wind_ground_ned_mps=wind, wind_ned_mps=(0.0, 5.0, 0.0)))
    v = vane.volts(0.0)
    assert v == pytest.approx(5.0 * from_deg / 360.0, abs=1e-9)
    got = CAL.wind_vane_deg(adc_code(v))
    assert abs((got - from_deg + 180) % 360 - 180) <= 0.5 * LSB_V * 72 + 1e-9   # half a code: 0.18 deg


def test_gondola_vane_reads_the_air_relative_to_the_nose():
    params = WindVaneParams(mount="gondola", cable_noise_v=0.0)
    ahead = WindVane(params, 1, constant(air_velocity_gondola_body_mps=(-2.0, 0.0, 0.0)))
    port = WindVane(params, 1, constant(air_velocity_gondola_body_mps=(0.0, 2.0, 0.0)))
    assert ahead.direction_deg(0.0) == pytest.approx(0.0)
    assert port.direction_deg(0.0) == pytest.approx(270.0)        # air from the port side


def test_vane_rests_at_its_calm_direction_in_a_dead_calm():
    vane = WindVane(WindVaneParams(cable_noise_v=0.0, calm_from_deg=123.0), 1, constant())
    assert vane.direction_deg(0.0) == pytest.approx(123.0)


def test_vane_cable_noise_and_hum():
    vane = WindVane(WindVaneParams(), 9, constant(wind_ground_ned_mps=(0.0, -3.0, 0.0)))
    v = np.array([vane.volts(k * 0.001 + 0.0005) for k in range(20000)])
    assert (v - 1.25).std() == pytest.approx(0.05, rel=0.03)
    hum = WindVane(WindVaneParams(cable_noise_v=0.0, hum_v=0.1), 9,
                   constant(wind_ground_ned_mps=(0.0, -3.0, 0.0)))
    assert hum.volts(0.005) == pytest.approx(1.25 + 0.1, abs=1e-9)    # a quarter of 50 Hz


def test_analog_outputs_are_pure_in_time_for_any_order_of_evaluation():
    def truth_fn(t):
        return {"rates_body_rps": (0.0, 0.0, 0.2 * math.sin(t)),
                "specific_force_gondola_mps2": (math.cos(t), math.sin(t), -9.81),
                "wind_ground_ned_mps": (3 * math.cos(t / 7), 3 * math.sin(t / 7), 0.0)}
    times = [k * 0.00731 for k in range(6000)]
    shuffled = list(times)
    random.Random(3).shuffle(shuffled)

    def outputs(order):
        g = Gyro(GyroParams(), 5, scripted(truth_fn))
        a = Accelerometer(AccelerometerParams(), 5, scripted(truth_fn))
        w = WindVane(WindVaneParams(), 5, scripted(truth_fn))
        return {t: (g.rate_volts(t), g.temperature_volts(t), a.x_volts(t), a.y_volts(t), w.volts(t))
                for t in order}
    first, second = outputs(times), outputs(shuffled)
    assert all(first[t] == second[t] for t in times)


def test_devices_sit_on_board_channels_of_the_real_adc():
    """A 5-channel scan through the MCU's ADC sees each device on its board.py channel."""
    m = MCU()
    rate_dps, pitch = 40.0, math.radians(20)
    truth_at = constant(rates_body_rps=(0, 0, math.radians(rate_dps)),
                        specific_force_gondola_mps2=(9.81 * math.sin(pitch), 0.0, -9.0),
                        wind_ground_ned_mps=(0.0, -3.0, 0.0))
    Gyro(QUIET_GYRO, 1, truth_at).attach(m)
    Accelerometer(AccelerometerParams(noise_g=0.0), 1, truth_at).attach(m)
    WindVane(WindVaneParams(cable_noise_v=0.0), 1, truth_at).attach(m)
    got = []
    s = m.sfr

    def main():
        s.ADPCFG = 0xFFFF & ~board.ADC_ANALOG_PCFG
        s.ADCSSL = board.ADC_SCAN_MASK
        s.ADCON3 = 0x0F3F
        s.ADCON2 = (1 << 10) | (4 << 2)           # CSCNA, interrupt after 5 conversions
        s.IEC0.ADIE = 1
        s.ADCON1 = 0x80E4                         # ADON, auto-convert, ASAM
        while True:
            yield IDLE

    def adc_isr():
        s.bit.ADIF = 0
        got.append([s.read(f"ADCBUF{i}") for i in range(5)])
        yield 20
    m.load(main, isrs={"ADC": adc_isr})
    m.power_on()
    m.run_for(0.01)
    expect = [adc_code(2.5 + 0.0125 * rate_dps), adc_code(2.5 + 0.27 * math.sin(pitch)),
              adc_code(2.5), adc_code(1.25), adc_code(2.5)]
    assert got and got[0] == expect


def test_devices_read_the_same_through_the_bench_s_per_field_truth_as_through_whole_truths():
    """The bench's truth feed lets the analog devices and the anemometer read one field
    (truth_at.component); a plain `truth_at` function gives them whole Truths. Both must give
    the same volts to the bit (the bench's runs are byte-identical either way)."""
    from firmware_emu.bench.kernel.truth_feed import TruthFeed
    from firmware_emu.devices import Anemometer
    from plant.truth import Truth

    rng = np.random.default_rng(11)
    feed = TruthFeed()

    def v3():
        return tuple(float(x) for x in rng.normal(0.0, 2.0, 3))
    for k in range(6):
        feed.push(Truth(t_s=0.02 * k, position_ned_m=v3(), velocity_ned_mps=v3(), roll_rad=0.1, pitch_rad=0.0,
                        yaw_rad=0.2, velocity_body_mps=v3(), rates_body_rps=v3(),
                        specific_force_gondola_mps2=v3(), air_velocity_gondola_body_mps=v3(),
                        wind_ned_mps=v3(), wind_ground_ned_mps=v3(), tether_tension_n=5.0, on_ground=False,
                        heading_deg=0.0))

    def whole(t_s):                 # a plain function: no component() to use
        return feed.truth_at(t_s)

    def pair(cls, **kw):
        return cls(seed=3, truth_at=feed.truth_at, **kw), cls(seed=3, truth_at=whole, **kw)
    gyro, gyro_w = pair(Gyro)
    acc, acc_w = pair(Accelerometer)
    vane, vane_w = pair(WindVane)
    gvane, gvane_w = pair(WindVane, params=WindVaneParams(mount="gondola"))
    anemo, anemo_w = pair(Anemometer)
    for t_s in rng.uniform(0.04, 0.1, 200):
        t_s = float(t_s)
        assert gyro.rate_volts(t_s) == gyro_w.rate_volts(t_s)
        assert acc.x_volts(t_s) == acc_w.x_volts(t_s) and acc.y_volts(t_s) == acc_w.y_volts(t_s)
        assert vane.volts(t_s) == vane_w.volts(t_s) and gvane.volts(t_s) == gvane_w.volts(t_s)
        assert anemo.speed_mps(t_s) == anemo_w.speed_mps(t_s)
