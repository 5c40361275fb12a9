"""The gondola's devices and the ground station's calibration agree (docs/architecture.md
"Sensors"): the same default constants on both sides, and end to end, the raw values the
firmware sends down the radio, calibrated by groundstation.calibration, give back the plant's
truth within each sensor's stated noise."""
import math

import pytest

from firmware_emu.bench.kernel.bench import Bench
from firmware_emu.bench.ends.peers.scripted import ScriptedPeer
from firmware_emu.bench.kernel.scenario import scenario_from_dict
from firmware_emu.devices import (AccelerometerParams, AnemometerParams, CameraParams, CompassParams,
                                  GpsParams, GyroParams, WindVaneParams)
from firmware_emu.mcu import MCU
from groundstation.calibration import Calibration, SensorCalibration
from groundstation.core.readings import camera_reading
from plant import AirshipParams


def test_default_constants_agree():
    c = SensorCalibration()
    g, a, v, an = GyroParams(), AccelerometerParams(), WindVaneParams(), AnemometerParams()
    assert (c.gyro_zero_v, c.gyro_sensitivity_v_per_dps) == (g.zero_v, g.sensitivity_v_per_dps)
    assert (c.gyro_temperature_zero_v, c.gyro_temperature_zero_c, c.gyro_temperature_sensitivity_v_per_c) == \
        (g.temperature_zero_v, g.temperature_zero_c, g.temperature_sensitivity_v_per_c)
    assert (c.accel_zero_v, c.accel_sensitivity_v_per_g, c.gravity_mps2) == \
        (a.zero_v, a.sensitivity_v_per_g, a.gravity_mps2)
    assert c.vane_full_scale_v == v.full_scale_v and v.mount == "ground"
    assert tuple(map(tuple, c.anemometer_table)) == tuple(map(tuple, an.table))
    assert c.compass_declination_deg == CompassParams().declination_deg
    cam = CameraParams()
    assert (c.camera_fov_deg, c.camera_image_px, c.camera_x_heading_deg) == (cam.fov_deg, cam.image_px, cam.x_heading_deg)
    # the LED on the gondola, below the centre of volume where the plant's tether pulls (eq 2.71)
    assert c.camera_led_below_tether_m == cam.led_body_m[2] == AirshipParams().gondola_distance_m
    assert cam.led_body_m[:2] == (0.0, 0.0)
    gps = GpsParams()
    assert (c.gps_origin_lat_deg, c.gps_origin_lon_deg, c.gps_origin_hmsl_m) == \
        (gps.origin_lat_deg, gps.origin_lon_deg, gps.origin_hmsl_m)
    mcu = MCU()
    assert c.adc_reference_v == mcu.adc.vref_volts
    assert c.anemometer_tick_hz == mcu.fcy_hz / 256, "Timer3 at 1:256 on the board's clock"


@pytest.fixture(scope="module")
def flight():
    """12 s in a steady 3 m/s wind from 30 deg, the airship weather-cocked at 30 deg on 20 m;
    the receiver gets a fix after 1 s. Every downlink packet is kept with the truth of its tick."""
    s = scenario_from_dict({
        "duration_s": 12.0, "seed": 5, "airship": {"ballast_kg": 2.25}, "tether": {"length_m": 20.0},
        "wind": {"model": "constant", "speed_mps": 3.0, "from_deg": 30.0},
        "initial": {"yaw_deg": 30.0}, "gps": {"time_to_first_fix_s": 1.0}})
    peer = ScriptedPeer([], keep_packets=True)
    b = Bench(s, peer=peer)
    truths = {}
    b.lockstep.recorders.append(lambda t: truths.__setitem__(round(t.t_s / 0.02), t))
    b.run()
    b.close()
    return peer, truths


def _imu(flight, after_s=2.0):
    peer, truths = flight
    out = []
    for _, line, p in peer.received:
        if line == "radio" and p.name == "IMU" and p.fields["tick"] * 0.02 >= after_s:
            out.append((p.fields, truths[p.fields["tick"]]))
    assert len(out) > 400
    return out


def test_compass_gyro_and_accelerometer_give_back_the_truth(flight):
    cal = Calibration()
    rows = _imu(flight)
    heading_err = [((cal.compass_heading_deg(f["compass_tenths_deg"]) - t.heading_deg + 180) % 360 - 180)
                   for f, t in rows if f["compass_tenths_deg"] != 0xFFFF]
    # HMC6352: 0.3 deg noise, 0.1 deg resolution, a reading up to 200 ms old while the airship
    # yaws slowly: the mean within 0.5 deg, every reading within 2 deg
    assert abs(sum(heading_err) / len(heading_err)) < 0.5
    assert max(map(abs, heading_err)) < 2.0
    rate_err = [cal.gyro_rate_dps(f["gyro_raw"]) - math.degrees(t.rates_body_rps[2]) for f, t in rows]
    # 0.4 deg/s noise averaged over 4 scans, 0.39 deg/s per ADC code: mean within 0.3, each within 2
    assert abs(sum(rate_err) / len(rate_err)) < 0.3 and max(map(abs, rate_err)) < 2.0
    fx = [cal.accel_specific_force_mps2(f["accel_x_raw"], "x") - t.specific_force_gondola_mps2[0] for f, t in rows]
    fy = [cal.accel_specific_force_mps2(f["accel_y_raw"], "y") - t.specific_force_gondola_mps2[1] for f, t in rows]
    # 2 mg noise, 0.178 m/s^2 per code (5 V / 1024 / 0.27 V/g): mean within half a code
    for err in (fx, fy):
        assert abs(sum(err) / len(err)) < 0.09 and max(map(abs, err)) < 0.4


def test_wind_vane_and_anemometer_give_back_the_wind(flight):
    cal = Calibration()
    rows = _imu(flight)
    vane = [(cal.wind_vane_deg(f["vane_raw"]) - 30.0 + 180) % 360 - 180 for f, _ in rows]
    # the long cable's 50 mV noise is 3.6 deg per sample, 1.8 deg on a 4-scan mean: the mean within
    # 1 deg (plus half a code, 0.18 deg)
    assert abs(sum(vane) / len(vane)) < 1.0
    speeds = [cal.anemometer_speed_mps(f["anemo_period_ticks"]) for f, _ in rows if f["anemo_period_ticks"]]
    truth = [math.hypot(*t.air_velocity_gondola_body_mps[:2]) for _, t in rows]
    assert speeds, "the anemometer turns in 3 m/s of wind"
    # table 4.1 is interpolated the same way on both sides; the period is measured to 35 us
    assert sum(speeds) / len(speeds) == pytest.approx(sum(truth) / len(truth), abs=0.1)


def test_gps_and_camera_give_back_the_position(flight):
    peer, truths = flight
    cal = Calibration()
    gps = [p.fields for _, line, p in peer.received if line == "radio" and p.name == "GPS"
           and p.fields["fix_type"] >= 3]
    assert len(gps) >= 30, "4 Hz after the 1 s time to first fix"
    # the receiver's epochs are not on T1 ticks: compare with the mean position (the airship sits
    # downwind of the anchor, moving by centimetres); 4 m of correlated noise (60 s time constant)
    mean_truth = [sum(t.position_ned_m[i] for t in truths.values()) / len(truths) for i in range(3)]
    ned = [cal.gps_local_ned_m(g["lat_1e7deg"] * 1e-7, g["lon_1e7deg"] * 1e-7, g["hmsl_mm"] / 1000.0) for g in gps]
    n = sum(p[0] for p in ned) / len(ned)
    e = sum(p[1] for p in ned) / len(ned)
    assert math.hypot(n - mean_truth[0], e - mean_truth[1]) < 12.0, "3 sigma of 4 m"
    tracks = [p.fields for _, line, p in peer.received if line == "camera"]
    assert len(tracks) > 500 and all(t["valid"] == 1 for t in tracks)
    # the tracker sees the LED 1 m below the COV in body axes (CameraParams.led_body_m); its
    # exposures are on the 20 ms grid from t = 0 (time_ms), like the plant's samples
    err = []
    for t in tracks:
        truth = truths[round(t["time_ms"] / 20)]
        led = _led_ned(truth)
        x, y = cal.camera_position_m(t["x_px"], t["y_px"], -led[2])
        err.append((x - led[0], y - led[1]))
    # 0.5 px of noise and whole-pixel rounding at 2.2 cm per pixel (2 h tan 30 deg / 1000 at
    # 19 m): the mean within 1 cm, every frame within 5 cm
    for i in (0, 1):
        assert abs(sum(e[i] for e in err) / len(err)) < 0.01
        assert max(abs(e[i]) for e in err) < 0.05


def test_the_ground_station_s_height_model_gives_back_the_led_position(flight):
    """The core converts pixels to metres at a height it does not measure: the taut tether of the
    configured length with the LED hanging camera_led_below_tether_m below its end. Here (20 m,
    the airship 1.4 m downwind in 3 m/s) that model must agree with the truth; without the LED's
    1 m drop the scale is 20/19 too large and every position 5 % (7 cm) too far out, and on the
    indoor 5 m tether 25 % (the position loop's gain with it)."""
    peer, truths = flight
    cal = Calibration()
    err, dist = [], []
    for _, line, p in peer.received:
        if line != "camera":
            continue
        truth = truths[round(p.fields["time_ms"] / 20)]
        led = _led_ned(truth)
        r = camera_reading(p.fields, 0.0, cal, tether_length_m=20.0)
        err.append(math.hypot(r.x_m, r.y_m) - math.hypot(led[0], led[1]))
        dist.append(math.hypot(led[0], led[1]))
    mean_dist = sum(dist) / len(dist)
    assert 1.0 < mean_dist < 2.0, "blown about 1.4 m downwind (table 5.3: 1.44 m)"
    # tether stretch (22 N at 1000 N/m: 2 cm along it, a few mm across), the pixel rounding and
    # the LED's lean with pitch: measured -0.17 cm on average; 0.5 cm allowed, a twelfth of the
    # 6.3 cm the model without the LED's drop is off here
    assert abs(sum(err) / len(err)) < 0.005


def _led_ned(t, body=(0.0, 0.0, 1.0)):
    """NED position of a point fixed in body axes (ZYX Euler rotation)."""
    cr, sr = math.cos(t.roll_rad), math.sin(t.roll_rad)
    cp, sp = math.cos(t.pitch_rad), math.sin(t.pitch_rad)
    cy, sy = math.cos(t.yaw_rad), math.sin(t.yaw_rad)
    r = ((cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
         (sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
         (-sp, cp * sr, cp * cr))
    return tuple(t.position_ned_m[i] + sum(r[i][j] * body[j] for j in range(3)) for i in range(3))
