"""Camera tracker: pinhole geometry that the ground station's calibration inverts, field of view,
below-the-camera and lost target, velocity by differentiation, the packet stream at 50 Hz."""
import math

import numpy as np
import pytest

from groundstation.calibration import Calibration
from protocol import camera as camera_packets

from firmware_emu.devices import CameraParams, CameraTracker
from firmware_emu.mcu import Scheduler, Wire

from .helpers import FCY, constant, scripted

QUIET = CameraParams(pixel_noise_px=0.0)
CAL = Calibration()


def test_the_calibration_inverts_the_projection_at_any_height():
    for h, (n, e) in ((5.0, (1.0, -2.0)), (12.0, (-3.0, 4.5)), (20.0, (6.0, 6.0))):
        cam = CameraTracker(QUIET, 1, constant(position_ned_m=(n, e, -(h + 1.0))))  # LED 1 m below
        p = cam.measure(0.0)
        assert p["valid"] == 1
        x, y = CAL.camera_position_m(p["x_px"], p["y_px"], h)
        # rounding to the pixel: half a pixel = h tan 30 / 1000 = 5.8 mm at 10 m
        half_px = h * math.tan(math.radians(30)) / 1000
        assert (x, y) == pytest.approx((n, e), abs=half_px + 1e-9)


def test_zenith_is_the_image_centre_and_camera_axes_follow_x_heading():
    assert CameraTracker(QUIET, 1, constant()).measure(0.0)[("x_px")] == 500
    # camera x along east (90 deg): a target 2 m east is +x, one 2 m north is -y
    east = CameraTracker(CameraParams(pixel_noise_px=0.0, x_heading_deg=90.0), 1,
                         constant(position_ned_m=(0.0, 2.0, -9.0))).measure(0.0)
    north = CameraTracker(CameraParams(pixel_noise_px=0.0, x_heading_deg=90.0), 1,
                          constant(position_ned_m=(2.0, 0.0, -9.0))).measure(0.0)
    assert east["x_px"] > 500 and east["y_px"] == 500
    assert north["y_px"] < 500 and north["x_px"] == 500


def test_out_of_the_field_of_view_or_below_the_camera_is_invalid_and_holds_the_last_values():
    h = 10.0
    edge_m = h * math.tan(math.radians(30))                # 5.77 m: the edge of a 60 deg view
    truth = scripted(lambda t: {"position_ned_m": (edge_m * (0.5 if t < 0.05 else 1.01), 0.0,
                                                   -(h + 1.0)) if t < 0.1 else (0.0, 0.0, 2.0)})
    cam = CameraTracker(QUIET, 1, truth)
    a, b, c = cam.measure(0.02), cam.measure(0.06), cam.measure(0.12)
    assert a["valid"] == 1 and a["x_px"] == 750
    assert b["valid"] == 0 and (b["x_px"], b["y_px"]) == (750, 500)    # beyond the edge
    assert c["valid"] == 0                                              # below the camera


def test_velocity_is_the_pixel_difference_over_20_ms():
    v_mps, h = 0.5, 10.0
    truth = scripted(lambda t: {"position_ned_m": (v_mps * t, 0.0, -(h + 1.0))})
    cam = CameraTracker(QUIET, 1, truth)
    packets = [cam.measure(0.02 * k) for k in range(200)]
    assert packets[0]["vx_px_s"] == 0                        # no earlier frame
    px_per_m = 1000 / (2 * h * math.tan(math.radians(30)))
    vx = np.array([p["vx_px_s"] for p in packets[1:]])
    # pixels are whole: each difference is 0 or 1 px per frame (0 or 50 px/s), averaging to the truth
    assert set(vx) <= {0, 50}
    assert vx.mean() == pytest.approx(v_mps * px_per_m, rel=0.02)
    vx_mps, _ = CAL.camera_velocity_mps(vx.mean(), 0.0, h)
    assert vx_mps == pytest.approx(v_mps, rel=0.02)


def test_pixel_noise_has_the_stated_rms():
    cam = CameraTracker(CameraParams(pixel_noise_px=2.0), 3, constant(position_ned_m=(1.0, 1.0, -11.0)))
    x = np.array([cam.measure(0.02 * k)["x_px"] for k in range(4000)])
    ideal = 500 + 1.0 * 1000 / (2 * 10 * math.tan(math.radians(30)))
    # rounding adds 1/12 px^2: sqrt(4 + 0.083) = 2.02 px
    assert x.std() == pytest.approx(2.02, rel=0.05) and x.mean() == pytest.approx(ideal, abs=0.1)


def test_the_stream_on_its_wire_is_50_hz_track_packets_at_115200():
    sched = Scheduler(FCY)
    wire = Wire("camera", FCY)
    frames = []
    wire.connect(frames.append)
    cam = CameraTracker(CameraParams(clock_start_ms=4_294_967_000), 1, constant()).attach(sched, wire)
    sched.run_until(round(10.0 * FCY))
    parser = camera_packets.CameraParser()
    packets = parser.feed(bytes(f.byte for f in frames))
    assert parser.stats["checksum_errors"] == 0 and len(packets) in (500, 501)
    assert [p.fields["frame"] for p in packets] == list(range(len(packets)))
    assert all(f.baud == 115200 for f in frames)
    # time_ms from the tracker's own clock, wrapping at 2^32
    times = [p.fields["time_ms"] for p in packets]
    assert times[0] == 4_294_967_000 and times[-1] < 10_000
    assert np.all(np.diff(np.array(times, dtype=np.int64) % 2**32) % 2**32 == 20)
    # the first byte of frame k leaves 10 ms after its exposure at 20 k ms
    firsts = [f.start_cycle for f in frames[::20]][:5]
    assert firsts == [round((0.02 * k + 0.010) * FCY) for k in range(5)]


def test_a_tracker_attached_late_starts_its_frames_then_without_a_backlog():
    sched = Scheduler(FCY)
    sched.run_until(round(1.005 * FCY))
    wire = Wire("camera", FCY)
    frames = []
    wire.connect(frames.append)
    cam = CameraTracker(CameraParams(), 1, constant()).attach(sched, wire)
    sched.run_until(round(1.1 * FCY))
    assert cam.frame == 5                                   # 1.005, 1.025, ..., 1.085 s
    assert frames[0].start_cycle == round(1.005 * FCY) + round(0.010 * FCY)


def test_same_seed_same_packets():
    def run(seed):
        cam = CameraTracker(CameraParams(), seed, constant(position_ned_m=(1.0, 2.0, -9.0)))
        return [cam.measure(0.02 * k) for k in range(300)]
    assert run(4) == run(4) != run(5)


def test_the_tracker_s_unchecked_encoding_is_protocol_s_checked_one_at_the_extremes():
    """encode_track skips protocol.camera.encode's range checks because measure()'s fields pass
    them by construction; on every extreme a frame can reach both must give the same bytes."""
    from firmware_emu.devices.camera_tracker import encode_track

    for time_ms in (0, 1, 0xFFFF_FFFF):
        for frame in (0, 0xFFFF):
            for x, y in ((0, 0), (999, 999), (500, 1)):
                for vx, vy in ((-0x8000, 0x7FFF), (0, 0), (0x7FFF, -0x8000)):
                    for valid in (0, 1):
                        fields = {"time_ms": time_ms, "frame": frame, "x_px": x, "y_px": y,
                                  "vx_px_s": vx, "vy_px_s": vy, "valid": valid}
                        assert encode_track(fields) == camera_packets.encode(fields)
    # and a tracker's own packets, noise on, decode as what measure() said
    cam = CameraTracker(CameraParams(), 3, constant(position_ned_m=(1.0, -2.0, -12.0)))
    for k in range(50):
        p = cam.measure(0.02 * k)
        assert camera_packets.decode(encode_track(p)).fields == p
