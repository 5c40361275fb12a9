"""The core's timing on a manual clock: controller samples exactly every Ts, the zero-order hold,
MOTORS at 10 Hz and HEARTBEAT at 1 Hz whatever the Ts, no bursts after a late tick."""
import math

from hypothesis import given, settings
from hypothesis import strategies as st

from groundstation.control.heading import HEADING_TS_0P5, HEADING_TS_1P0, HeadingController

from tests.groundstation.corerig import Rig
from tests.groundstation.fakes import imu_packet


def _fly(rig: Rig, seconds: float, tick_times, compass_of=lambda k: 3500, imu_offset_s=0.0):
    """IMU every 20 ms (at k * 0.02 + offset), ticks at the given times, all in time order."""
    events = [(k * 0.02 + imu_offset_s, 0, k) for k in range(int(seconds / 0.02))]
    events += [(t, 1, None) for t in tick_times]
    for t, kind, k in sorted(events):
        if kind == 0:
            rig.radio(imu_packet(n=k, compass_tenths_deg=compass_of(k)), t)
        else:
            rig.tick(t)


@settings(max_examples=25)
@given(st.lists(st.floats(0.0, 6.0), min_size=1, max_size=40), st.sampled_from([0.5, 1.0]))
def test_heading_samples_fall_exactly_on_the_ts_grid_however_ticks_are_called(ticks, ts):
    # the grid is the origin (first call, t = 0) plus k * Ts, whatever times tick() is called at
    rig = Rig(heading_on=True, heading_ts_s=ts, heading_reference_deg=0.0)
    _fly(rig, 6.0, ticks + [6.0], imu_offset_s=0.003)
    times_us = [r["t_us"] for r in rig.control_records()]
    period_us = int(ts * 1e6)
    assert times_us == list(range(0, 6_000_001, period_us))   # exact integer microseconds


def test_a_sample_uses_the_latest_reading_received_strictly_before_it():
    # packet k carries compass k tenths and arrives at exactly k * 20 ms: at t = 0.5 s packet 25
    # arrives at the sample instant itself, so the sample must hold packet 24 (ZOH of the past)
    rig = Rig(heading_on=True, heading_reference_deg=0.0)
    _fly(rig, 3.0, [3.0], compass_of=lambda k: k)
    records = rig.control_records()
    for r in records[1:]:          # the t = 0 sample has no reading yet
        k_before = math.ceil(round(r["t_s"] / 0.02, 6)) - 1
        assert r["heading_deg"] == k_before / 10.0, r["t_s"]


def test_the_first_sample_has_no_reading_and_does_not_step():
    rig = Rig(heading_on=True, heading_reference_deg=0.0)
    _fly(rig, 0.6, [0.6], compass_of=lambda k: 100)
    first, second = rig.control_records()[:2]
    assert math.isnan(first["heading_deg"]) and first["u1_nm"] == 0.0
    assert second["heading_deg"] == 10.0


def test_core_output_equals_the_controller_stepped_by_hand():
    # the same errors through HeadingController directly: identical u1 (bit for bit)
    for design in (HEADING_TS_0P5, HEADING_TS_1P0):
        rig = Rig(heading_on=True, heading_ts_s=design.sample_period_s, heading_reference_deg=0.0)
        _fly(rig, 8.0, [8.0], compass_of=lambda k: (3300 + 7 * k) % 3600)
        reference = HeadingController(design)
        for r in rig.control_records()[1:]:
            assert r["u1_nm"] == reference.step(0.0, r["heading_deg"])


def test_motors_repeat_at_10_hz_and_heartbeat_at_1_hz_whatever_the_ts():
    for ts in (0.5, 1.0):
        rig = Rig(heading_on=True, heading_ts_s=ts, heading_reference_deg=0.0)
        _fly(rig, 5.0, [k * 0.01 for k in range(501)])
        times = {}
        parser_packets = rig.uplink()
        for p in parser_packets:
            times.setdefault(p.name, 0)
            times[p.name] += 1
        # 0.0, 0.1, ..., 5.0 s -> 51 MOTORS; HEARTBEAT at 0..5 s -> 6
        assert times["MOTORS"] == 51 and times["HEARTBEAT"] == 6


def test_a_late_tick_sends_one_motors_not_a_burst_but_every_sample_still_steps():
    rig = Rig(heading_on=True, heading_reference_deg=0.0)
    rig.radio(imu_packet(n=0, compass_tenths_deg=3500), 0.0)
    rig.tick(0.0)
    first = len(rig.uplink())
    # keep the link up with packets, but tick only once after 0.9 s
    for k in range(1, 45):
        rig.radio(imu_packet(n=k, compass_tenths_deg=3500), k * 0.02)
    rig.tick(0.9)
    new = rig.uplink()[first:]
    assert [p.name for p in new].count("MOTORS") == 1
    assert [r["t_us"] for r in rig.control_records()] == [0, 500_000]


def test_next_deadline_is_the_next_thing_to_do():
    rig = Rig(log=False, heading_on=True, heading_reference_deg=0.0)
    assert rig.gs.next_deadline_s() is None           # no time seen yet
    rig.tick(0.0)
    assert rig.gs.next_deadline_s() == 0.1            # the next MOTORS repeat
    rig.tick(0.05)
    assert rig.gs.next_deadline_s() == 0.1


def test_time_running_backwards_is_refused_naming_t_s():
    rig = Rig()
    rig.tick(1.0)
    try:
        rig.gs.tick(0.5)
    except ValueError as exc:
        assert "t_s" in str(exc) and "backwards" in str(exc)
    else:
        raise AssertionError("a tick earlier than the last one was accepted")
