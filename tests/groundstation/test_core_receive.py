"""Receiving: packets in any chunking, calibrated readings, and the counters per port and fault."""
import math

from hypothesis import given
from hypothesis import strategies as st

from groundstation.calibration import Calibration

from tests.groundstation.corerig import Rig
from tests.groundstation.fakes import gps_packet, imu_packet, track_packet

CAL = Calibration()


def test_an_imu_packet_is_shown_calibrated():
    rig = Rig()
    rig.radio(imu_packet(accel_x_raw=567, gyro_raw=600, compass_tenths_deg=1234, vane_raw=256,
                         anemo_period_ticks=24480, motor1_permille=-250, status=0b11), 0.02)
    imu = rig.gs.snapshot().imu
    # exactly the calibration's functions (docs/groundstation.md gives their own tolerances)
    assert imu.accel_x_mps2 == CAL.accel_specific_force_mps2(567)
    assert imu.yaw_rate_dps == CAL.gyro_rate_dps(600)
    assert imu.compass_deg == 123.4
    assert imu.wind_from_deg == CAL.wind_vane_deg(256)
    assert imu.wind_speed_mps == CAL.anemometer_speed_mps(24480)   # 0.85 s -> 1 m/s
    assert math.isclose(imu.wind_speed_mps, 1.0, abs_tol=1e-9)
    assert imu.motor1_applied_pct == -25.0
    assert imu.status == ("gps_fix", "compass_ok") and imu.gps_fix


def test_an_invalid_compass_reading_is_none_not_a_heading():
    rig = Rig()
    rig.radio(imu_packet(compass_tenths_deg=0xFFFF), 0.02)
    assert rig.gs.snapshot().imu.compass_deg is None


def test_gps_and_camera_packets_are_calibrated():
    rig = Rig(tether_length_m=10.0)
    rig.radio(gps_packet(lat_1e7deg=-339327000, hmsl_mm=110000, vel_n_cms=-150), 0.1)
    rig.camera(track_packet(x_px=600, y_px=500, vx_px_s=10), 0.1)
    snap = rig.gs.snapshot()
    north, east, down = CAL.gps_local_ned_m(-33.9327, 18.8644, 110.0)
    assert math.isclose(snap.gps.north_m, north, rel_tol=1e-12)   # 1e-7 deg scaling rounding
    assert snap.gps.vel_north_mps == -1.5 and snap.gps.down_m == -10.0
    cam = snap.camera
    # taut tether: 100 px off centre is tan(angle) = 100 * 2 tan(30 deg) / 1000; the LED hangs
    # 1 m below the tether's end (camera_led_below_tether_m), so that end, (x, h + 1), is on the
    # 10 m circle about the camera (float rounding: 1e-12)
    k = 100 * 2 * math.tan(math.radians(30)) / 1000
    assert math.isclose(cam.x_m, cam.height_m * k, rel_tol=1e-12) and cam.y_m == 0.0
    assert math.isclose(math.hypot(cam.x_m, cam.height_m + 1.0), 10.0, rel_tol=1e-12)


def test_a_fixed_camera_height_overrides_the_tether_model():
    rig = Rig(tether_length_m=10.0, camera_height_m=4.0)
    rig.camera(track_packet(x_px=700), 0.1)
    assert rig.gs.snapshot().camera.height_m == 4.0


@given(st.lists(st.integers(1, 60), min_size=1, max_size=40))
def test_any_chunking_gives_the_same_readings(cuts):
    stream = b"".join(imu_packet(n=k, compass_tenths_deg=10 * k) for k in range(8))
    stream += gps_packet()
    rig = Rig()
    pos, t, seen = 0, 0.0, []
    sizes = iter(cuts * (len(stream) // len(cuts) + 1))
    while pos < len(stream):
        n = next(sizes)
        t += 0.001
        rig.radio(stream[pos:pos + n], t)
        pos += n
        imu = rig.gs.snapshot().imu
        if imu is not None and (not seen or seen[-1] != imu.seq):
            seen.append(imu.seq)
    counters = rig.gs.snapshot().radio_counters
    assert counters.good == 9 and counters.faulty == 0 and counters.per_message == {"IMU": 8, "GPS": 1}
    assert seen == sorted(set(seen)) and seen[-1] == 7


def test_each_kind_of_fault_has_its_counter():
    good = imu_packet()
    bad_checksum = bytearray(good)
    bad_checksum[-3] ^= 0x01
    bad_stop = bytearray(good)
    bad_stop[-1] = 0x0B
    from protocol import link
    # a real, checksummed packet whose field is out of range (reset_cause 9 > 7)
    from protocol.sigframe import frame
    payload = bytearray(link.IMU.layout.encode({**dict(link.IMU.layout.decode(good[2:-3]))}))
    payload[-2] = 9
    bad_field = frame(0x49, bytes(payload))
    unknown_signature = b"\xa5\x99" + bytes(10)
    rig = Rig()
    for i, data in enumerate((bytes(bad_checksum), bytes(bad_stop), bad_field, unknown_signature,
                              good)):
        rig.radio(data, 0.01 * (i + 1))
    c = rig.gs.snapshot().radio_counters
    assert (c.checksum_errors, c.stop_errors, c.field_errors, c.length_errors, c.good) == (1, 1, 1, 1, 1)
    assert c.faulty == 4


def test_sequence_gaps_count_packets_lost_on_the_way():
    rig = Rig()
    for i, n in enumerate((250, 251, 252, 255, 256, 259)):  # 253, 254 and 1, 2 lost; wraps at 255
        rig.radio(imu_packet(n=n), 0.02 * (n - 249))
    c = rig.gs.snapshot().radio_counters
    assert c.sequence_gaps == 2 and c.missed_packets == 4 and c.faulty == 0


def test_counters_are_per_port():
    rig = Rig()
    rig.camera(b"\xa5\x54" + bytes(18), 0.01)     # a TRACK-sized candidate with a bad stop byte
    rig.camera(track_packet(), 0.02)
    snap = rig.gs.snapshot()
    assert snap.camera_counters.stop_errors == 1 and snap.camera_counters.good == 1
    assert snap.radio_counters.good == 0 and snap.radio_counters.faulty == 0


def test_a_gps_packet_without_a_fix_has_no_position():
    # before its first fix the receiver sends lat = lon = 0 (fix_type 0): calibrated, that would
    # put the airship thousands of km from the anchor in every plot; it must be "not available"
    rig = Rig()
    rig.radio(gps_packet(itow_ms=100, lat_1e7deg=0, lon_1e7deg=0, hmsl_mm=0, fix_type=0), 0.1)
    gps = rig.gs.snapshot().gps
    assert gps.fix_type == 0
    assert all(math.isnan(v) for v in (gps.north_m, gps.east_m, gps.down_m, gps.lat_deg,
                                       gps.vel_north_mps, gps.vel_east_mps, gps.vel_down_mps))
    for fix_type in (2, 3, 4):                      # 2D, 3D, GPS + dead reckoning
        rig.radio(gps_packet(itow_ms=200 * fix_type, lat_1e7deg=-339327000, fix_type=fix_type),
                  0.2 * fix_type)
        assert math.isfinite(rig.gs.snapshot().gps.north_m)
