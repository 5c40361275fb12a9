"""Fault target `gps` in the closed loop (issue 11): what the receiver does, what the firmware
makes of it (its fix ages out when the epochs stop; bad bytes are counted, never forwarded) and
what the ground station shows. One flight, the faults one after another, each with time to
recover; the receiver's first fix after 1 s (not 30) so that there is a fix to lose."""
import math

import pytest

from tests.e2e.device_fault_rig import NO_SCRIPT, fault_flight

AGE_S = 1.5                 # [gondola] gps_fix_max_age_ms's default
EPOCH_S = 0.25              # the receiver's 4 Hz
# an epoch's NAV-SOL reaches the station 50 ms (output offset) + ~25 ms of 57600-baud bytes +
# the radio after its epoch; the station samples its snapshot every 0.1 s
ARRIVAL_S = 0.1

EVENTS = [
    {"at_s": 3.0, "until_s": 6.0, "target": "gps", "mode": "outage"},
    {"at_s": 8.0, "until_s": 11.0, "target": "gps", "mode": "no_fix", "sv_loss_per_s": 3.0},
    {"at_s": 13.0, "until_s": 15.0, "target": "gps", "mode": "jump", "jump_ned_m": [50.0, -30.0, 0.0]},
    {"at_s": 17.0, "until_s": 21.0, "target": "gps", "mode": "drift", "drift_ned_mps": [0.0, 1.0, 0.0]},
    {"at_s": 23.0, "until_s": 25.0, "target": "gps", "mode": "corrupt", "bit_error_rate": 2e-3},
    {"at_s": 27.0, "until_s": 29.0, "target": "gps", "mode": "drop", "drop_probability": 0.02},
    {"at_s": 31.0, "target": "gps", "mode": "reset"},
]


@pytest.fixture(scope="module")
def flight():
    return fault_flight("checkout", 34.0, EVENTS, NO_SCRIPT + ("gps.time_to_first_fix_s=1.0",))


def north_east_m(f):
    """(north, east) of a GPS packet in metres from the [gps] origin (flat earth: 100 m scale)."""
    lat0, lon0 = -33.9328, 18.8644
    r = 6_378_137.0
    return (math.radians(f["lat_1e7deg"] * 1e-7 - lat0) * r,
            math.radians(f["lon_1e7deg"] * 1e-7 - lon0) * r * math.cos(math.radians(lat0)))


def mean_position(packets):
    pts = [north_east_m(f) for f in packets]
    return sum(p[0] for p in pts) / len(pts), sum(p[1] for p in pts) / len(pts)


def test_an_outage_ages_the_fix_out_after_its_stated_age_and_the_fix_returns_with_the_epochs(flight):
    assert flight.status_share("gps_fix", 2.0, 3.0) == 1.0
    lost = flight.status_first("gps_fix", 0, 3.0)
    # the last NAV-SOL came with the 2.75 s epoch; the fix ages out 1.5 s (75 ticks) after it
    assert 2.75 + AGE_S <= lost <= 3.0 + AGE_S + ARRIVAL_S, lost
    assert flight.status_share("gps_fix", lost, 6.0) == 0.0
    back = flight.status_first("gps_fix", 1, 6.0)
    assert back <= 6.0 + EPOCH_S + ARRIVAL_S, back
    # the station shows it, from the status bit
    assert lost <= flight.fault_first("gps", True, 3.0) <= lost + 0.1 + ARRIVAL_S
    assert flight.fault_first("gps", False, lost) <= back + 0.1 + ARRIVAL_S
    assert flight.board.firmware.gps.fixes_aged_out >= 1


def test_a_lost_fix_with_bytes_flowing_is_seen_at_the_next_epoch_with_the_satellites_falling(flight):
    lost = flight.status_first("gps_fix", 0, 8.0)
    assert lost <= 8.0 + EPOCH_S + ARRIVAL_S, lost
    during = flight.gps_between(8.0 + 0.4, 11.0)
    assert during and all(f["fix_type"] == 0 for f in during)
    sv = [f["num_sv"] for f in during]
    assert sv == sorted(sv, reverse=True) and sv[0] <= 8 and sv[-1] == 2    # 3 per s from 8, down to 2 by 10 s
    assert flight.status_first("gps_fix", 1, 11.0) <= 11.0 + EPOCH_S + ARRIVAL_S
    assert flight.event_times("gondola_status", bit="gps_fix", state="raised")


def test_a_jump_moves_the_reported_position_and_the_stations_speed_check_rejects_it(flight):
    before = mean_position(flight.gps_between(12.0, 13.0))
    during = mean_position(flight.gps_between(13.3, 15.0))
    # the receiver's own error wanders 4 m over minutes (60 s correlation): < 1 m in 2 s
    assert during[0] - before[0] == pytest.approx(50.0, abs=1.5)
    assert during[1] - before[1] == pytest.approx(-30.0, abs=1.5)
    jumps = flight.event_times("implausible", packet="GPS", check="position jump")
    assert any(13.0 <= t <= 13.0 + ARRIVAL_S + EPOCH_S for t in jumps), jumps     # at the jump
    assert any(15.0 <= t <= 15.0 + ARRIVAL_S + EPOCH_S for t in jumps), jumps     # and back


def test_a_slow_drift_walks_the_position_away_below_what_the_speed_check_can_see(flight):
    start = mean_position(flight.gps_between(16.0, 17.0))
    end = mean_position(flight.gps_between(20.5, 21.0))
    assert end[1] - start[1] == pytest.approx(1.0 * 3.75, abs=1.0)   # 1 m/s east for ~3.75 s
    assert not [t for t in flight.event_times("implausible", packet="GPS") if 16.0 <= t <= 21.5]
    assert flight.status_share("gps_fix", 17.0, 21.0) == 1.0


def _gps_bad_between(flight, t0, t1):
    a, b = flight.imu_between(t0 - 0.1, t0)[-1], flight.imu_between(t1, t1 + 0.1)[0]
    return b["gps_bad"] - a["gps_bad"], b["gps_good"] - a["gps_good"]


def test_corrupt_and_dropped_bytes_are_counted_by_the_firmware_and_never_forwarded(flight):
    bad, good = _gps_bad_between(flight, 23.0, 25.2)
    # 2e-3 per bit, ~140 bytes per epoch: about 2 damaged frames per epoch's three -> dozens
    assert bad >= 10 and good >= 3, (bad, good)
    bad, good = _gps_bad_between(flight, 27.0, 29.2)
    assert bad >= 5, (bad, good)
    assert flight.board.gps.fault_stats["bytes_corrupted"] > 0
    # what the firmware forwarded still passed the station's checks: nothing corrupt acted on
    assert flight.summary["trust"]["radio-down"]["accepted_corrupt"] == 0
    assert not [t for t in flight.event_times("implausible", packet="GPS") if 22.0 <= t <= 30.0]


def test_a_receiver_reset_loses_the_fix_until_its_first_fix_again(flight):
    lost = flight.status_first("gps_fix", 0, 31.0)
    # no output for boot_time_s (0.5 s), then epochs without a fix: seen at the first
    assert 31.5 <= lost <= 31.5 + ARRIVAL_S, lost
    back = flight.status_first("gps_fix", 1, lost)
    assert 32.0 <= back <= 32.0 + EPOCH_S + ARRIVAL_S, back        # time_to_first_fix_s = 1 s
    assert flight.board.gps.fault_stats["restarts"] == 1


def test_a_receiver_reset_to_another_baud_is_a_lasting_loss_the_firmware_cannot_mend():
    """The receiver comes back at 9600 baud; this firmware (like the thesis's) never configures
    the receiver, so UART2 at 57600 sees only framing errors and the fix ages out for good."""
    f = fault_flight("checkout", 6.5, [{"at_s": 2.0, "target": "gps", "mode": "reset", "baud": 9600}],
                     NO_SCRIPT + ("gps.time_to_first_fix_s=1.0",))
    lost = f.status_first("gps_fix", 0, 2.0)
    assert 1.75 + AGE_S <= lost <= 2.0 + AGE_S + ARRIVAL_S, lost
    assert f.status_share("gps_fix", lost, 6.5) == 0.0
    assert f.summary["overruns"]["uart2_ferr"] > 0
    assert f.fault_share("gps", lost + 0.2, 6.5) == 1.0
