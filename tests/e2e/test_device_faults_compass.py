"""Fault target `compass` in the closed loop (issue 11), while the heading controller flies the
fig 5.13 step: the firmware retries a compass that does not answer and flags it (`compass_ok`
= 0) after 3 failed transactions in a row, abandons a transaction that never ends (SCL held)
and boots through one; the station holds the heading controller's output at zero while the
compass is flagged, and resumes after."""
import pytest

from firmware_emu.firmware.compass import COMPASS_FAILS_TO_FLAG
from protocol.link import COMPASS_INVALID
from tests.e2e.device_fault_rig import NO_SCRIPT, fault_flight

TICK_S = 0.02
SLOT_S = 0.2                # a reading every 200 ms (thesis 4.1.1)
# flagged at the latest: the next 200 ms slot, then COMPASS_FAILS_TO_FLAG attempts a tick apart,
# an abandoned (hung) attempt a tick more each, the packet's trip to the station
FLAG_BOUND_S = SLOT_S + 2 * COMPASS_FAILS_TO_FLAG * TICK_S + 0.02
RECOVER_BOUND_S = SLOT_S + 2 * TICK_S + 0.02       # the next slot's 'A' and its read

EVENTS = [
    {"at_s": 4.0, "until_s": 5.0, "target": "compass", "mode": "no_ack"},
    {"at_s": 6.0, "until_s": 7.5, "target": "compass", "mode": "stuck"},
    {"at_s": 8.5, "until_s": 10.0, "target": "compass", "mode": "slow", "measure_ms": 30.0},
    {"at_s": 11.0, "until_s": 12.0, "target": "compass", "mode": "sda_low"},
    {"at_s": 13.0, "until_s": 14.5, "target": "compass", "mode": "scl_low"},
    {"at_s": 13.7, "target": "mcu", "mode": "watchdog"},      # a boot while SCL is held
]


@pytest.fixture(scope="module")
def flight():
    return fault_flight("thesis-heading-step-50", 17.0, EVENTS, NO_SCRIPT)


def flagged_window(f, t0):
    lost = f.status_first("compass_ok", 0, t0)
    back = f.status_first("compass_ok", 1, lost)
    return lost, back


@pytest.mark.parametrize("t0, t1", [(4.0, 5.0), (11.0, 12.0), (13.0, 14.5)],
                         ids=["no_ack", "sda_low", "scl_low"])
def test_a_compass_that_stops_answering_is_flagged_after_its_retries_and_recovers(flight, t0, t1):
    lost, back = flagged_window(flight, t0)
    assert t0 < lost <= t0 + FLAG_BOUND_S, lost
    assert t1 < back <= t1 + RECOVER_BOUND_S, back
    during = flight.imu_between(lost, back)
    assert during and all(f["compass_tenths_deg"] == COMPASS_INVALID for f in during)
    # the station: no compass reading, the heading controller holds its output at zero
    assert flight.fault_share("compass", lost + 0.1, back) == 1.0
    held = [c for t, c in flight.control if lost + 0.5 <= t < back]
    assert held and all(c["u1_nm"] == 0.0 for c in held), held


def test_until_it_is_flagged_the_last_good_heading_holds(flight):
    lost = flight.status_first("compass_ok", 0, 4.0)
    before = [f for f in flight.imu_between(4.0, lost)]
    assert before and all(f["compass_tenths_deg"] != COMPASS_INVALID for f in before)


def test_a_collision_and_a_hung_bus_are_what_the_driver_saw(flight):
    fw = flight.board.firmware
    assert flight.board.mcu.i2c.bus_collisions > 0
    assert fw.compass.aborts >= 1            # abandoned since the watchdog reset
    assert flight.board.devices.compass.stats["nacked"] > 0


def test_a_boot_while_scl_is_held_does_not_hang_main(flight):
    """The watchdog reset at 13.7 s boots the firmware while the compass holds SCL: the
    start-up RAM write gives up after its bounded wait and the IMU packets come on at once."""
    after = [(t, f) for t, f in flight.imu if t > 13.7]
    assert after[0][1]["tick"] == 1 and after[0][0] < 13.7 + 0.05
    assert after[0][1]["reset_cause"] == 4                     # watchdog
    ticks = [f["tick"] for _, f in after[:100]]
    assert ticks == list(range(1, 101))                        # nothing missed: 50 Hz on


def test_a_stuck_compass_is_not_flagged_its_heading_just_stops(flight):
    """Neither the thesis nor the rig detects a stuck reading: a steady heading is plausible."""
    during = [f["compass_tenths_deg"] for f in flight.imu_between(6.0 + 0.3, 7.5)]
    assert len(set(during)) == 1
    assert flight.status_share("compass_ok", 6.0, 7.5) == 1.0
    after = [f["compass_tenths_deg"] for f in flight.imu_between(7.5 + RECOVER_BOUND_S, 8.5)]
    assert len(set(after)) > 1                                 # readings move again (0.3 deg noise)


def test_a_slow_compass_still_answers_with_each_reading_a_period_late(flight):
    assert flight.status_share("compass_ok", 8.5, 10.0) == 1.0
    readings = [f["compass_tenths_deg"] for f in flight.imu_between(8.5, 10.0)]
    assert all(r != COMPASS_INVALID for r in readings)
    assert flight.board.devices.compass.stats["early_reads"] >= 5     # read 20 ms after a 30 ms 'A'
