"""The core's reactions to faults (docs/faults.md): holds, bumpless resumes, what is shown.

Definitions under test (groundstation/core/control_loop.py):
- hold: a controller that was running and lost its source is not stepped (its equation's
  state does not move: no wind-up); the heading's output is zero, the position's is held for
  position_hold_s and then zero;
- bumpless resume: at the first sample with the source back, the equation's history is set
  as if the present error and the output it was giving had stood, so the first output is
  sum(a) u_held + gain sum(b) e, not gain e (a reset start) and not a kick from the errors of
  before the hold.
"""
import json
import math

import pytest

from groundstation.control.heading import HEADING_TS_0P5, HEADING_TS_1P0
from groundstation.control.position import nearest_position_design
from groundstation.core.status import STATUS_BITS
from groundstation.ui.app import faults_text

from protocol.link import STATUS

from tests.groundstation.corerig import Rig
from tests.groundstation.fakes import imu_packet, track_packet

COMPASS_OK = 0b10


def _fly(rig, t0, t1, compass=900, status=COMPASS_OK, vane=None, camera=None, **imu):
    """IMU packets (and TRACK ones if camera=dict) every 20 ms from t0 to t1, ticking."""
    k = int(round(t0 / 0.02))
    while k * 0.02 <= t1 + 1e-9:
        t = k * 0.02
        fields = dict(compass_tenths_deg=compass, status=status, **imu)
        fields["vane_raw"] = (300 + k % 7) if vane is None else vane
        rig.radio(imu_packet(n=k, **fields), t)
        if camera is not None:
            rig.camera(track_packet(n=k, **camera), t)
        rig.tick(t)
        k += 1


def _heading_samples(rig):
    return [(r["t_s"], r["u1_nm"], r["heading_error_deg"]) for r in rig.control_records()]


@pytest.mark.parametrize("design", [HEADING_TS_0P5, HEADING_TS_1P0])
def test_a_flagged_compass_holds_the_heading_at_zero_and_it_resumes_without_a_bump(design):
    ts = design.sample_period_s
    rig = Rig(heading_on=True, heading_reference_deg=100.0, heading_ts_s=ts)
    _fly(rig, 0.0, 6.0, compass=900)                      # 10 deg error: running
    loop = rig.gs.loop
    held_state = (list(loop.heading._filter._u_past), list(loop.heading._filter._e_past))
    _fly(rig, 6.02, 12.0, compass=400, status=0)          # the gondola flags its compass
    snap = rig.gs.snapshot()
    assert snap.heading.state == "holding: compass flagged by the gondola (compass_ok = 0)"
    assert snap.faults["compass"] == "flagged by the gondola (compass_ok = 0)"
    assert snap.motors.motor1_pct == 0.0 and snap.motors.motor2_pct == 0.0
    # not stepped while holding: the equation's state is as it was (no wind-up)
    assert (list(loop.heading._filter._u_past), list(loop.heading._filter._e_past)) == held_state
    _fly(rig, 12.02, 14.0, compass=700)                   # back, now 30 deg off
    samples = [s for s in _heading_samples(rig) if s[0] > 6.0]
    holding = [s for s in samples if s[0] <= 12.0]
    assert holding and all(u == 0.0 for _, u, _ in holding)
    first = next(s for s in samples if s[0] > 12.02)
    eq = design.equation
    error = 100.0 - 70.0
    expected = sum(eq.output_coeffs) * 0.0 + eq.gain * sum(eq.error_coeffs) * error
    assert first[1] == pytest.approx(expected, abs=1e-12)
    reset_start = min(eq.gain * error, 1.8)               # what a switch-on would give
    assert abs(first[1]) < abs(reset_start)
    assert rig.gs.snapshot().heading.state == "running" and "compass" not in rig.gs.snapshot().faults


def test_a_camera_loss_holds_the_position_output_then_zero_and_resumes_from_it():
    rig = Rig(position_on=True, tether_length_m=5.0, position_hold_s=2.0)
    _fly(rig, 0.0, 5.0, compass=0, camera=dict(x_px=400))   # 100 px behind the centre
    u_before = rig.gs.loop.u2_n
    state_before = list(rig.gs.loop.position._filter._u_past)
    assert u_before is not None and u_before != 0.0
    _fly(rig, 5.02, 10.0, compass=0, camera=dict(x_px=400, valid=0))   # the tracker loses it
    records = [r for r in rig.control_records() if r["flags"] >> 1 & 1]
    lost = [r for r in records if 5.0 < r["t_s"] <= 10.0]
    # the 6.0 s sample is the first without a fix: the output is held at 6.0 and 7.0 s, and
    # zero from 8.0 s (position_hold_s after the hold began)
    held = [r["u2_n"] for r in lost if r["t_s"] < 8.0]
    off = [r["u2_n"] for r in lost if r["t_s"] >= 8.0]
    assert len(held) == 2 and all(u == u_before for u in held)
    assert off and all(u == 0.0 for u in off)           # then zero thrust
    assert list(rig.gs.loop.position._filter._u_past) == state_before      # no wind-up
    snap = rig.gs.snapshot()
    assert snap.position.state == "holding: tracker lost the airship (valid = 0), thrust off"
    assert snap.faults["camera"] == "tracker lost the airship (valid = 0)"
    assert snap.faults["position_control"] == snap.position.state
    _fly(rig, 10.02, 12.0, compass=0, camera=dict(x_px=420))
    first = next(r for r in rig.control_records() if r["t_s"] > 10.02 and r["flags"] >> 1 & 1)
    eq = nearest_position_design(5.0).equation
    error = first["pos_error_m"]
    expected = sum(eq.output_coeffs) * 0.0 + eq.gain * sum(eq.error_coeffs) * error
    assert first["u2_n"] == pytest.approx(expected, abs=1e-12)
    assert abs(first["u2_n"]) < abs(eq.gain * error)      # gentler than a reset start


def test_a_short_camera_loss_resumes_from_the_held_output():
    rig = Rig(position_on=True, tether_length_m=5.0, position_hold_s=2.0)
    _fly(rig, 0.0, 5.0, compass=0, camera=dict(x_px=400))
    u_held = rig.gs.loop.u2_n
    _fly(rig, 5.02, 6.0, compass=0, camera=dict(x_px=400, valid=0))   # 1 s: within the hold
    _fly(rig, 6.02, 7.5, compass=0, camera=dict(x_px=400))
    first = next(r for r in rig.control_records() if r["t_s"] > 6.02 and r["flags"] >> 1 & 1)
    eq = nearest_position_design(5.0).equation
    expected = sum(eq.output_coeffs) * u_held + eq.gain * sum(eq.error_coeffs) * first["pos_error_m"]
    assert first["u2_n"] == pytest.approx(expected, abs=1e-12)
    # eq 5.24 has an integrator (sum(a) = 1): it carries on from the thrust it was holding
    assert abs(first["u2_n"] - u_held) < 0.3 * abs(eq.gain * first["pos_error_m"]) + 1e-12


def test_a_stuck_vane_holds_the_vane_referenced_heading_and_refuses_set_reference_point():
    rig = Rig(heading_on=True, heading_source="vane", vane_stuck_s=2.0)
    _fly(rig, 0.0, 5.0, compass=900)                      # a vane with its cable's noise
    assert rig.gs.snapshot().heading.state == "running"
    _fly(rig, 5.02, 9.0, compass=900, vane=333)           # the vane stops dead
    snap = rig.gs.snapshot()
    assert snap.heading.state == "holding: wind vane stuck"
    assert snap.faults["wind_vane"].startswith("stuck: code 333 unchanged since 5.02 s")
    with pytest.raises(ValueError, match="the wind vane is stuck"):
        rig.gs.set_reference_point()
    stuck_at = [r["t_s"] for r in rig.control_records() if r["t_s"] > 5.0 and r["u1_nm"] == 0.0]
    assert stuck_at and min(stuck_at) >= 7.0              # held from the sample 2 s after it stopped
    _fly(rig, 9.02, 10.0, compass=900)                    # it moves again
    assert rig.gs.snapshot().heading.state == "running" and "wind_vane" not in rig.gs.snapshot().faults


def test_the_station_tally_survives_a_pic_reset():
    rig = Rig()
    _fly(rig, 0.0, 2.0, cmd_good=500, gps_good=1000, reset_cause=1)
    before = rig.gs.snapshot()
    # RESET_PIC: the firmware starts again (tick 1, seq 0, counters 0, just_reset, cause
    # software) and counts afresh
    for k in range(0, 50):
        t = 2.5 + k * 0.02
        rig.radio(imu_packet(n=k, status=COMPASS_OK | 0b1000, cmd_good=k // 10, gps_good=k,
                             reset_cause=5), t)
    after = rig.gs.snapshot()
    assert after.gondola.resets == 1 and after.gondola.reset_cause == "software"
    assert after.gondola.cmd_good == 500 + 4 and after.gondola.gps_good == 1000 + 49
    # the station's own counters go on counting (the firmware's restarted)
    assert after.radio_counters.good == before.radio_counters.good + 50
    assert after.radio_counters.implausible == 0
    assert any("gondola_reset cause=software" in e for e in after.events)


def test_every_protocol_status_bit_has_one_line_in_the_table():
    named = [name for name in STATUS if name]
    assert sorted(b.name for b in STATUS_BITS) == sorted(named)
    assert len({b.fault for b in STATUS_BITS}) == len(STATUS_BITS)


@pytest.mark.parametrize("bit", STATUS_BITS, ids=lambda b: b.name)
def test_each_status_fault_shows_in_the_snapshot_the_json_status_and_the_ui(bit):
    mask = 1 << STATUS.index(bit.name)
    status = COMPASS_OK | 0b1 if bit.fault_when == 0 else COMPASS_OK | 0b1 | mask
    if bit.fault_when == 0:
        status &= ~mask
    rig = Rig()
    fields = {"motor1_permille": 0}
    if bit.name == "uart_overrun":
        fields["uart_overruns"] = 1
    rig.radio(imu_packet(n=0, status=status, **fields), 0.02)
    snap = rig.gs.snapshot()
    assert snap.faults[bit.fault] == bit.text
    assert json.loads(json.dumps(snap.to_dict()))["faults"][bit.fault] == bit.text
    assert f"{bit.fault}: {bit.text}" in faults_text(snap).splitlines()


def test_a_status_fault_raised_mid_flight_is_an_event_and_is_logged():
    rig = Rig()
    _fly(rig, 0.0, 1.0, status=COMPASS_OK | 0b1)
    _fly(rig, 1.02, 1.5, status=COMPASS_OK)               # the GPS fix is lost
    notes = [json.loads(r.data) for r in rig.records()[0] if r.stream_id == 5]
    lost = [n for n in notes if n.get("event") == "gondola_status"]
    assert lost == [{"event": "gondola_status", "fault": "gps", "bit": "gps_fix",
                     "state": "raised"}]


def test_an_implausible_packet_is_an_event_and_never_used():
    rig = Rig(heading_on=True, heading_reference_deg=90.0)
    _fly(rig, 0.0, 1.0, compass=900)
    rig.radio(imu_packet(n=51, compass_tenths_deg=2700, tick=5), 1.02)   # tick goes back
    snap = rig.gs.snapshot()
    assert snap.radio_counters.implausible_checks == {"tick backwards": 1}
    assert snap.imu.compass_deg == 90.0                    # the reading is the last plausible one
    assert any("implausible port=radio packet=IMU check=tick backwards" in e for e in snap.events)
    assert math.isfinite(snap.heading.reference)
