"""Operator commands produce the right packets and state changes (thesis 4.2.3-4.2.8)."""
import io
import json
import math

import pytest

from protocol import link
from protocol.log import LogWriter, read_log

from groundstation.control.mixing import mix
from groundstation.control.frames import camera_to_body_m

from tests.groundstation.corerig import Rig
from tests.groundstation.fakes import imu_packet, track_packet


def _live(rig, t0=0.0, t1=0.2, compass=900, vane=0):
    k = int(round(t0 / 0.02))
    while k * 0.02 <= t1 + 1e-9:
        rig.radio(imu_packet(n=k, compass_tenths_deg=compass, vane_raw=vane), k * 0.02)
        k += 1


def test_reset_pic_and_reset_compass_send_one_packet_each_with_their_magic():
    rig = Rig()
    rig.tick(0.0)
    rig.gs.reset_pic()
    rig.gs.reset_compass()
    out = rig.tick(0.0)
    names = [p.name for p in rig.uplink(out)]
    assert names == ["RESET_PIC", "RESET_COMPASS"]
    assert out.startswith(link.encode("RESET_PIC", magic=0xB007) +
                          link.encode("RESET_COMPASS", magic=0xC35A))


def test_manual_motors_are_sent_at_once_as_typed_and_switch_the_controllers_off():
    rig = Rig(heading_on=True, heading_reference_deg=0.0)
    rig.tick(0.0)
    rig.gs.set_manual_motors(30.0, -12.5)
    motors = [p for p in rig.uplink(rig.tick(0.001)) if p.name == "MOTORS"]
    assert [(p.fields["motor1_permille"], p.fields["motor2_permille"]) for p in motors] == [(300, -125)]
    snap = rig.gs.snapshot()
    assert not snap.heading.on and snap.motors.mode == "manual"
    rig.gs.stop_motors()
    motors = [p for p in rig.uplink(rig.tick(0.002)) if p.name == "MOTORS"]
    assert motors[-1].fields["motor1_permille"] == 0 == motors[-1].fields["motor2_permille"]


def test_manual_motors_out_of_range_are_refused_not_clipped():
    rig = Rig()
    with pytest.raises(ValueError, match="motor1_pct"):
        rig.gs.set_manual_motors(120.0, 0.0)


def test_motors_carry_the_mixed_controller_outputs():
    # heading error 10 deg: u1 from eq 5.11, no position: the MOTORS packet is mix(u1, 0)
    rig = Rig(heading_on=True, heading_reference_deg=0.0)
    _live(rig, 0.0, 0.52, compass=3500)
    out = rig.tick(0.52)
    record = rig.control_records()[-1]
    expected = mix(record["u1_nm"], 0.0)
    motors = [p for p in rig.uplink() if p.name == "MOTORS"][-1]
    assert (motors.fields["motor1_permille"], motors.fields["motor2_permille"]) == \
        (expected.motor1_permille, expected.motor2_permille)
    assert expected.motor1_permille > 0 > expected.motor2_permille   # turn clockwise to 0 deg
    assert out is not None


def test_switching_a_controller_on_starts_it_at_the_next_grid_instant():
    rig = Rig(heading_reference_deg=0.0)
    _live(rig, 0.0, 0.7, compass=3500)
    rig.gs.set_heading_control(True)                 # at 0.7 s: first sample at 1.0 s
    _live(rig, 0.72, 1.6, compass=3500)
    rig.tick(1.6)
    assert [r["t_us"] for r in rig.control_records()] == [1_000_000, 1_500_000]
    rig.gs.set_heading_control(False)
    assert rig.gs.snapshot().heading.state == "off"


def test_set_reference_point_takes_the_current_heading_and_camera_position():
    rig = Rig(tether_length_m=5.0)
    _live(rig, compass=1234)
    rig.camera(track_packet(x_px=450, y_px=560), 0.2)
    rig.gs.set_reference_point()
    snap = rig.gs.snapshot()
    assert snap.heading_reference_deg == 123.4
    assert snap.position_reference_m == (snap.camera.x_m, snap.camera.y_m)


def test_set_reference_point_without_a_compass_reading_changes_nothing():
    rig = Rig(heading_reference_deg=45.0)
    _live(rig, compass=0xFFFF)
    with pytest.raises(ValueError, match="compass"):
        rig.gs.set_reference_point()
    assert rig.gs.snapshot().heading_reference_deg == 45.0


def test_the_wind_vane_source_follows_the_filtered_vane():
    rig = Rig(heading_source="vane")
    _live(rig, 0.0, 10.0, vane=256)                  # 256 codes = 90.18 deg
    snap = rig.gs.snapshot()
    assert snap.heading_source == "wind_vane"
    assert math.isclose(snap.heading_reference_deg, snap.wind_from_filtered_deg, abs_tol=1e-12)
    assert math.isclose(snap.heading_reference_deg, (256.5 * 5 / 1024) * 72, abs_tol=1e-9)


SPIN_CODE_STEP = 102        # 102 of 1024 codes = 35.9 deg a sample: a full turn every 0.2 s


def _spin(rig, t0, t1, seen):
    """A gust spinning the vane (thesis 6.1) from t0 to t1; the snapshot after each packet."""
    k = int(round(t0 / 0.02))
    while k * 0.02 <= t1 + 1e-9:
        rig.radio(imu_packet(n=k, compass_tenths_deg=900,
                             vane_raw=(k * SPIN_CODE_STEP) % 1024), k * 0.02)
        seen.append(rig.gs.snapshot())
        k += 1


def _vane_events(rig):
    """The log's "wind_vane" notes (stream 5), in order."""
    notes = [json.loads(r.data) for r in rig.records()[0] if r.stream_id == 5]
    return [n for n in notes if n.get("event") == "wind_vane"]


def test_a_spinning_vane_holds_the_heading_reference_until_it_steadies():
    # thesis 6.1: a gust spins the vane through 360 deg; the filtered direction then means
    # nothing, so the heading controller keeps the last steady one instead of chasing it
    rig = Rig(heading_source="vane", heading_on=True, heading_ts_s=0.5)
    _live(rig, 0.0, 10.0, vane=256)                  # steady at 90.18 deg
    seen = [rig.gs.snapshot()]
    _spin(rig, 10.02, 16.0, seen)
    steady = [s for s in seen if s.wind_vane_steady]
    unsteady = [s for s in seen if not s.wind_vane_steady]
    assert unsteady, "the spin never made the vane unsteady"
    held = steady[-1].wind_from_filtered_deg        # the last steady filtered direction
    # the vane's direction goes on wandering, the reference does not
    assert {s.heading_reference_deg for s in unsteady} == {held}
    spread = max(abs((s.wind_from_filtered_deg - held + 180) % 360 - 180) for s in unsteady)
    assert spread > 10.0, spread                     # so the hold is doing something
    # the heading controller's samples in the gust use the held reference
    t_unsteady_s = unsteady[0].t_s
    in_gust = [r for r in rig.control_records()
               if t_unsteady_s * 1e6 < r["t_us"] <= 16.0e6 and r["flags"] & 1]   # heading_on
    assert in_gust and {r["heading_ref_deg"] for r in in_gust} == {held}
    # the wind settles at 180 deg: the reference follows again; after 10 s = 5 tau the old
    # vector's weight is exp(-5) = 0.0067, so the direction is within asin(0.0067) = 0.39 deg
    _live(rig, 16.02, 26.0, vane=512)                # (512.5 x 5 / 1024) x 72 = 180.18 deg
    snap = rig.gs.snapshot()
    assert snap.wind_vane_steady
    assert abs(snap.heading_reference_deg - 180.18) < 0.5
    assert snap.heading_reference_deg == snap.wind_from_filtered_deg
    events = _vane_events(rig)
    assert [e["state"] for e in events] == ["unsteady", "steady"]
    assert events[0]["holding_deg"] == round(held, 2) and events[0]["resultant_length"] < 0.5


def test_set_reference_point_on_an_unsteady_vane_is_refused_and_changes_nothing():
    rig = Rig(heading_source="vane")
    _live(rig, 0.0, 10.0, vane=256)
    _spin(rig, 10.02, 16.0, [])
    assert not rig.gs.snapshot().wind_vane_steady
    before = rig.gs.snapshot()
    with pytest.raises(ValueError, match="wind vane is unsteady"):
        rig.gs.set_reference_point()
    after = rig.gs.snapshot()
    assert after.heading_reference_deg == before.heading_reference_deg
    assert after.position_reference_m == before.position_reference_m


def test_selecting_the_vane_while_it_spins_takes_the_held_direction():
    rig = Rig(heading_source="compass", heading_reference_deg=0.0)
    _live(rig, 0.0, 10.0, vane=256)
    seen = []
    _spin(rig, 10.02, 16.0, seen)
    held = [s for s in seen if s.wind_vane_steady][-1].wind_from_filtered_deg
    rig.gs.select_heading_source("wind_vane")
    assert rig.gs.snapshot().heading_reference_deg == held


def test_vane_min_resultant_0_follows_the_vane_whatever_it_does():
    # the thesis's own behaviour (it follows its filtered vane, 5.1.5): no hold
    rig = Rig(heading_source="vane", vane_min_resultant=0.0)
    _live(rig, 0.0, 10.0, vane=256)
    seen = []
    _spin(rig, 10.02, 16.0, seen)
    assert all(s.wind_vane_steady for s in seen)
    assert all(s.heading_reference_deg == s.wind_from_filtered_deg for s in seen)
    assert _vane_events(rig) == []


def test_the_controllers_view_shows_a_typed_heading_reference_at_once():
    # the reference in force now, not the one of the last sample (up to one Ts old); the
    # measurement and the error stay those the controller last acted on
    rig = Rig(heading_on=True, heading_reference_deg=0.0)
    _live(rig, 0.0, 0.6, compass=3500)
    rig.tick(0.6)                                    # samples at 0.0 and 0.5 s
    rig.gs.set_heading_reference(30.0)
    view = rig.gs.snapshot().heading
    assert view.reference == 30.0
    assert view.last_sample_t_s == 0.5 and view.error == pytest.approx(10.0, abs=1e-9)
    _live(rig, 0.62, 1.02, compass=3500)
    rig.tick(1.02)                                   # the 1.0 s sample uses it
    view = rig.gs.snapshot().heading
    assert view.reference == 30.0 and view.error == pytest.approx(40.0, abs=1e-9)


def test_the_controllers_view_shows_the_reference_before_any_sample_and_none_without_one():
    rig = Rig(heading_reference_deg=12.5)
    assert rig.gs.snapshot().heading.reference == 12.5
    assert Rig().gs.snapshot().heading.reference is None


def test_align_with_camera_x_axis_stores_the_compass_and_rotates_the_position_error():
    # nose along the camera x axis at 90 deg: a point 1 m along camera x is dead ahead
    rig = Rig(position_on=True, position_reference_m=[0.0, 0.0], tether_length_m=5.0)
    _live(rig, 0.0, 0.2, compass=900)
    rig.gs.align_with_camera_x_axis()
    assert rig.gs.snapshot().camera_x_heading_deg == 90.0
    for k in range(11, 70):
        t = k * 0.02
        rig.radio(imu_packet(n=k, compass_tenths_deg=900), t)
        rig.camera(track_packet(n=k, x_px=400, y_px=500), t)   # behind the centre along x
        rig.tick(t)
    r = rig.control_records()[-1]
    x_cam = rig.gs.snapshot().camera.x_m
    assert r["pos_x_m"] == camera_to_body_m(x_cam, 0.0, 0.0)[0] == x_cam < 0
    assert r["pos_error_m"] == -x_cam          # the reference point is ahead: error > 0


def test_align_without_a_compass_reading_is_refused():
    rig = Rig()
    with pytest.raises(ValueError, match="compass"):
        rig.gs.align_with_camera_x_axis()


def test_tether_length_picks_the_nearest_design_and_sets_the_camera_height():
    rig = Rig(tether_length_m=5.0)
    rig.tick(0.0)
    rig.gs.set_tether_length(9.0)
    snap = rig.gs.snapshot()
    assert snap.position.design == "eq 5.25 (tether 10 m)" and snap.tether_length_m == 9.0
    rig.camera(track_packet(), 0.1)
    # at the zenith the LED is the tether's length less its 1 m drop below the tether's end
    assert rig.gs.snapshot().camera.height_m == 8.0
    with pytest.raises(ValueError, match="tether_length_m"):
        rig.gs.set_tether_length(-1.0)


def test_heading_ts_selects_the_design_and_refuses_others():
    rig = Rig()
    rig.tick(0.0)
    rig.gs.set_heading_ts(1.0)
    assert rig.gs.snapshot().heading.design.startswith("eq 5.13")
    with pytest.raises(ValueError, match="sample_period_s"):
        rig.gs.set_heading_ts(0.7)


def test_commands_and_link_events_are_logged_as_json_notes():
    rig = Rig()
    _live(rig)
    rig.gs.set_heading_reference(12.0)
    rig.gs.reset_pic()
    rig.tick(0.3)
    notes = [json.loads(r.data) for r in rig.records()[0] if r.stream_id == 5]
    events = [n["event"] for n in notes]
    assert events[:2] == ["log_start", "link"] and "heading_reference" in events
    assert "reset_pic" in events
    assert notes[0]["config"]["tether_length_m"] == 5.0


def test_logging_can_start_and_stop_while_running():
    rig = Rig(log=False)
    _live(rig, 0.0, 0.1)
    buffer = io.BytesIO()
    rig.gs.start_logging(LogWriter(buffer))
    _live(rig, 0.12, 0.2)
    rig.tick(0.2)
    sink = rig.gs.stop_logging()
    assert sink is not None and not rig.gs.logging
    _live(rig, 0.22, 0.3)
    records, report = read_log(buffer.getvalue())
    down = [r for r in records if r.stream == "radio-down"]
    assert [r.t_us for r in down] == [120000, 140000, 160000, 180000, 200000]
    assert report["tail_bytes"] == 0
