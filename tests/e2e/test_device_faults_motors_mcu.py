"""Fault targets `motor1`, `motor2` and `mcu` in the closed loop (issue 11).

Motors: the check-out script (motor 1 at 30 % from 5 s, motor 2 at 0) with faults on each; the
firmware cannot see a motor (it reports the duty it applies), so the checks are on the thrust the
plant got (the truth rows). MCU: a brown-out and a watchdog reset mid-flight: the firmware boots
again and says why (RCON -> `reset_cause`), the station sees the reset, and the summary's link
counters go on across it."""
import pytest

from firmware_emu.devices.mcu_faults import McuFault, McuResetInjector
from protocol.link import RESET_CAUSES
from tests.e2e.device_fault_rig import NO_SCRIPT, fault_flight

THRUST1, THRUST2 = 10, 11           # TruthRecord columns: motor 1 and 2 thrust (N)


@pytest.fixture(scope="module")
def motors():
    return fault_flight("checkout", 14.0, [
        {"at_s": 8.0, "until_s": 9.0, "target": "motor1", "mode": "dead"},
        {"at_s": 10.0, "until_s": 11.0, "target": "motor1", "mode": "thrust_loss", "loss_fraction": 0.5},
        {"at_s": 12.0, "until_s": 14.0, "target": "motor1", "mode": "relay_stuck", "direction": "reverse"},
        {"at_s": 6.0, "until_s": 9.0, "target": "motor2", "mode": "stuck_duty", "duty": 0.5},
    ], (), scripted=True)


def thrust(flight, column, t_s):
    return next(r[column] for r in flight.truth if r[0] >= t_s - 1e-9)


def test_a_dead_motor_gives_no_thrust_and_comes_back_where_its_lag_had_it(motors):
    assert thrust(motors, THRUST1, 7.9) > 0.4                    # 30 % of 2.1 N, 3 s into its lag
    assert all(r[THRUST1] == 0.0 for r in motors.truth if 8.05 <= r[0] < 9.0)
    assert thrust(motors, THRUST1, 9.05) > 0.55


def test_a_thrust_loss_takes_its_fraction(motors):
    # the motor is within 3 % of its steady 0.63 N by 10 s (tau 1.33 s): compare across the end
    ratio = thrust(motors, THRUST1, 10.9) / thrust(motors, THRUST1, 11.1)
    assert ratio == pytest.approx(0.5, abs=0.02)


def test_a_relay_stuck_in_reverse_turns_a_forward_command_into_reverse_thrust(motors):
    assert thrust(motors, THRUST1, 11.9) > 0.55
    # down through 0 and up reverse, through the motor's lag (1.33 s): past zero by ~1.5 s
    assert thrust(motors, THRUST1, 13.9) < -0.05
    assert thrust(motors, THRUST1, 13.9) < thrust(motors, THRUST1, 13.5) < thrust(motors, THRUST1, 12.5)


def test_a_stuck_duty_drives_a_motor_that_was_commanded_to_stop(motors):
    assert thrust(motors, THRUST2, 5.9) == 0.0
    assert thrust(motors, THRUST2, 8.9) > 0.4                    # toward 50 % of 2.1 N
    assert thrust(motors, THRUST2, 13.0) < 0.5 * thrust(motors, THRUST2, 9.0)   # runs down after


@pytest.fixture(scope="module")
def resets():
    return fault_flight("checkout", 9.0, [{"at_s": 4.0, "target": "mcu", "mode": "brown_out"},
                                         {"at_s": 7.0, "until_s": 7.5, "target": "mcu", "mode": "watchdog"}],
                        NO_SCRIPT)


@pytest.mark.parametrize("at_s, cause", [(4.0, "brown_out"), (7.0, "watchdog")])
def test_after_a_reset_the_telemetry_carries_its_cause(resets, at_s, cause):
    after = [(t, f) for t, f in resets.imu if t > at_s][:60]
    t0, first = after[0]
    assert first["tick"] == 1 and t0 < at_s + 0.04               # the first tick 20 ms after boot
    assert all(f["reset_cause"] == RESET_CAUSES.index(cause) for _, f in after)
    assert [bool(f["status"] & 0x08) for _, f in after] == [True] * 50 + [False] * 10   # just_reset
    assert any(abs(t - t0) < 0.01 for t in resets.event_times("gondola_reset", cause=cause))


def test_the_summarys_link_counters_go_on_across_the_resets(resets):
    up = resets.summary["links"]["radio-up"]["firmware"]
    assert up["resets"] == 2
    assert up["good"] > up["since_reset"]["good"] + 50          # 10 Hz MOTORS for 7 s before
    # the station's own tally of the gondola's counters agrees (a MOTORS or two in flight)
    assert abs(up["good"] - resets.snapshot.gondola.cmd_good) <= 2
    gps = resets.summary["links"]["gps"]["firmware"]
    assert gps["good"] > gps["since_reset"]["good"] and gps["resets"] == 2


def test_a_reset_mid_isr_cuts_the_routine_short_and_the_firmware_boots_cleanly():
    """A brown-out while T1 is in service (the instant chosen from the rig's own T1 entries)."""
    from tests.firmware_emu.firmware.rig import Rig
    rig = Rig().power_on()
    rig.run_for(0.1)
    mcu = rig.mcu
    while not (len(mcu.cpu.stack) > 1 and mcu.cpu.stack[-1].source.name == "T1"):
        mcu.run_until(mcu.sched.now + 20)
    injector = McuResetInjector(mcu)
    injector.set_fault(McuFault(mode="brown_out"), mcu.now / mcu.fcy_hz)
    assert injector.resets[0]["routine"] == "T1"
    rig.run_for(0.2)
    assert rig.fw.rcon_at_boot & 0b11 == 0b10                  # RCON.BOR set, POR not (sec 20)
    assert rig.fw.reset_cause == "brown_out" and rig.fw.boot_count == 2
    ticks = [f["tick"] for _, f in rig.imu() if f["reset_cause"] == RESET_CAUSES.index("brown_out")]
    assert ticks[:9] == list(range(1, 10))
