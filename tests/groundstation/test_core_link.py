"""Link health: no valid telemetry for the timeout -> lost, controllers stop and reset; recovery
resumes them cleanly from the switch-on state."""
import math

from groundstation.control.heading import HEADING_TS_0P5, HeadingController

from tests.groundstation.corerig import Rig
from tests.groundstation.fakes import imu_packet, track_packet


def _imu(rig, t0, t1, compass=3500):
    k = int(round(t0 / 0.02))
    while k * 0.02 <= t1 + 1e-9:
        rig.radio(imu_packet(n=k, compass_tenths_deg=compass), k * 0.02)
        rig.tick(k * 0.02)
        k += 1


def _ticks(rig, t0, t1):
    k = int(round(t0 / 0.01))
    while k * 0.01 <= t1 + 1e-9:
        rig.tick(k * 0.01)
        k += 1


def test_the_link_is_lost_exactly_one_timeout_after_the_last_valid_packet():
    rig = Rig(heading_on=True, heading_reference_deg=0.0)
    _imu(rig, 0.0, 2.0)
    rig.tick(2.999)
    assert rig.gs.snapshot().link.radio == "ok"
    rig.tick(3.0)                                  # last packet at 2.0 s, timeout 1.0 s
    snap = rig.gs.snapshot()
    assert snap.link.radio == "lost" and snap.link.radio_losses == 1
    assert snap.heading.output is None and snap.motors.motor1_pct == 0.0


def test_noise_does_not_keep_a_link_alive():
    rig = Rig()
    _imu(rig, 0.0, 0.5)
    for k in range(60):                             # 1.2 s of bytes that are never a packet
        rig.radio(b"\xa5\x49" + bytes(40), 0.52 + 0.02 * k)
    assert rig.gs.snapshot().link.radio == "lost"


def test_on_loss_zero_thrust_is_sent_at_once_and_then_at_10_hz():
    rig = Rig(heading_on=True, heading_reference_deg=0.0)
    _imu(rig, 0.0, 2.0)                       # 10 deg of error: the controller is commanding
    before = rig.uplink()[-1]
    assert before.name in ("MOTORS", "HEARTBEAT")
    motors = [p for p in rig.uplink() if p.name == "MOTORS"]
    assert motors[-1].fields["motor1_permille"] != 0
    n = len(rig.uplink())
    rig.tick(3.0)
    new = [p for p in rig.uplink()[n:] if p.name == "MOTORS"]
    assert new and all(p.fields["motor1_permille"] == p.fields["motor2_permille"] == 0 for p in new)
    n = len(rig.uplink())
    _ticks(rig, 3.01, 4.0)
    repeats = [p for p in rig.uplink()[n:] if p.name == "MOTORS"]
    assert len(repeats) == 10 and all(p.fields["motor1_permille"] == 0 for p in repeats)


def test_controllers_resume_from_their_reset_state_after_recovery():
    rig = Rig(heading_on=True, heading_reference_deg=0.0)
    _imu(rig, 0.0, 2.0, compass=3500)
    rig.tick(3.5)                                   # lost at 3.0
    _imu(rig, 4.02, 6.0, compass=3400)              # back at 4.02 with a new heading
    records = [r for r in rig.control_records() if r["t_s"] >= 4.5]
    fresh = HeadingController(HEADING_TS_0P5)
    for r in records:
        assert r["u1_nm"] == fresh.step(0.0, 340.0)  # exactly a controller switched on at 4.5 s
    lost = [r for r in rig.control_records() if 3.0 <= r["t_s"] <= 4.0]
    assert lost and all(r["u1_nm"] == 0.0 and not (r["flags"] >> 2) & 1 for r in lost)
    assert rig.gs.snapshot().heading.state == "running"


def test_a_manual_command_falls_to_stop_on_loss_and_stays_stopped():
    rig = Rig()
    _imu(rig, 0.0, 0.5)
    rig.gs.set_manual_motors(40.0, 40.0)
    rig.tick(0.5)
    assert rig.gs.motor_command.motor1_permille == 400
    rig.tick(1.6)
    _imu(rig, 1.62, 2.0)
    assert rig.gs.snapshot().link.radio == "ok"
    assert rig.gs.motor_command.motor1_permille == 0  # the operator must command again


def test_without_a_fresh_camera_fix_the_position_controller_holds_then_stops_its_thrust():
    # the camera goes silent at 1.0 s: its last fix is fresh until 2.0 s (link_timeout_s), then
    # the controller holds (not stepped) its last output for position_hold_s (2 s), then zero
    rig = Rig(position_on=True)
    for k in range(250):
        t = k * 0.02
        rig.radio(imu_packet(n=k, compass_tenths_deg=0), t)
        if t < 1.0:
            rig.camera(track_packet(n=k, x_px=400), t)   # 100 px behind the centre
        rig.tick(t)
    rig.tick(5.0)
    records = rig.control_records()
    running = [r for r in records if 0.0 < r["t_s"] < 2.0]
    held = [r for r in records if 2.0 <= r["t_s"] < 4.0]
    off = [r for r in records if r["t_s"] >= 4.0]
    assert running and all(r["u2_n"] != 0.0 for r in running)
    last_running = running[-1]["u2_n"]
    assert held and all(r["u2_n"] == last_running and not (r["flags"] >> 3) & 1 for r in held)
    assert off and all(r["u2_n"] == 0.0 for r in off)
    snap = rig.gs.snapshot()
    assert snap.link.camera == "lost"
    assert snap.position.state == "holding: camera link lost, thrust off"


def test_a_camera_that_lost_the_airship_gives_no_fix():
    rig = Rig(position_on=True)
    for k in range(60):
        t = k * 0.02
        rig.radio(imu_packet(n=k, compass_tenths_deg=0), t)
        rig.camera(track_packet(n=k, x_px=400, valid=0), t)
        rig.tick(t)
    assert rig.gs.snapshot().position.state == "waiting: no camera fix"
    assert rig.gs.snapshot().link.camera == "ok"     # the tracker talks; it just sees nothing


def test_a_controller_that_is_off_logs_nan_and_one_that_waits_logs_zero():
    # protocol's CONTROL record: NaN = not available (controller off)
    rig = Rig(heading_on=True, heading_reference_deg=0.0)
    rig.tick(1.0)                                  # no telemetry: heading waits, position off
    r = rig.control_records()[-1]
    assert r["u1_nm"] == 0.0 and math.isnan(r["u2_n"])
