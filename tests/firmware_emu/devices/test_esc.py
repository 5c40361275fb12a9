"""ESCs, relays and motors driven by the real MCU PWM and GPIO: arming, dead band, the 2 s lag,
thrust curve, reverse efficiency, relay reversal through zero, failsafe disarming."""
import math
from dataclasses import replace

import numpy as np
import pytest

from firmware_emu import board
from firmware_emu.devices import ESC, MotorParams
from firmware_emu.mcu import IDLE, MCU, RESET, Until

from .helpers import FCY

TAU = 2.0 / 1.5
T_MAX = 2.1


def pdc(pulse_s):
    """PDCx for a pulse at PTCKPS 1:64: the width is (PDC >> 1) x 64 cycles (DS70135 sec 15)."""
    return 2 * round(pulse_s * FCY / 64)


def pulse_of(pdc_value):
    return (pdc_value >> 1) * 64 / FCY


STOP, FULL, HALF = pdc(0.001), pdc(0.002), pdc(0.0015)


def run(schedule, seconds, params=MotorParams(), pwm_on=True, esc=ESC, samples=None):
    """A test firmware: 50 Hz PWM (1:64, PTPER 2303), both ESCs at stop from start-up, then
    `schedule` = [(t_s, action, value)], action "pdc1"/"pdc2"/"relay1"/"relay2"/"pten"/"reset",
    or "sfr" with value (register, value). `samples`: a list to append both ESCs' (thrust,
    armed, command, direction) to every 5 ms of the run, from an event that runs before the ESCs'
    own at the same cycle (as the bench's lockstep may: it asks for thrust on the same grid)."""
    m = MCU()
    if samples is not None:
        period = 147456                            # the PWM's and the ESCs' 20 ms

        def sampler(offset):
            def sample():
                t = m.sched.now / FCY
                samples.append((offset, tuple((e.thrust_n(t), e.armed, e.command, e.direction)
                                              for e in (e1, e2))))
                m.sched.at(m.sched.now + period, sample)
            return sample
        # scheduled before the ESCs attach: on the period boundaries (offset 0) the sampler runs
        # before their checks at the same cycle, every time
        for k in range(4):
            m.sched.at(k * period // 4, sampler(k))
    e1 = esc(params, 0, None, motor=1).attach(m)
    e2 = esc(params, 0, None, motor=2).attach(m)
    s = m.sfr
    started = []

    def main():
        s.TRISF = 0xFFFF & ~0x3                    # RF0, RF1 drive the relays
        s.LATF = 0
        s.PDC1 = STOP
        s.PDC2 = STOP
        s.PTPER = 2303
        if pwm_on:
            s.PTCON = 0x8000 | (3 << 2)            # PTEN, 1:64: 50 Hz
        if started:                                # after a software reset: just idle
            while True:
                yield IDLE
        started.append(m.now)
        for t_s, action, value in schedule:
            yield Until(round(t_s * FCY))
            if action in ("pdc1", "pdc2"):
                s.write(action.upper(), value)
            elif action == "relay1":
                s.LATF.LATF0 = value
            elif action == "relay2":
                s.LATF.LATF1 = value
            elif action == "pten":
                s.PTCON.PTEN = value
            elif action == "reset":
                yield RESET
            elif action == "sfr":
                s.write(*value)
        while True:
            yield IDLE
    m.load(main)
    m.power_on()
    m.run_for(seconds)
    return m, e1, e2


def boundary_after(t_s):
    """The first PWM period boundary after t_s (the PWM started at cycle 0, period 147456)."""
    per = 147456
    return (math.floor(t_s * FCY / per) + 1) * per / FCY


def test_an_esc_arms_only_after_half_a_second_of_stop_pulses():
    m, e1, _ = run([(0.3, "pdc1", HALF)], 5.0)
    assert not e1.armed and e1.thrust_n(5.0) == 0.0                   # never saw 0.5 s of stop
    m, e1, _ = run([(0.6, "pdc1", HALF)], 5.0)
    assert e1.armed and e1.thrust_n(5.0) > 0.5


def test_thrust_lags_the_command_first_order_in_speed_with_a_2_s_mean_delay():
    t0 = 1.0
    m, e1, _ = run([(t0, "pdc1", FULL)], 1.2)
    te = boundary_after(t0)                    # the new duty applies at the next period boundary
    c = (pulse_of(FULL) - 0.001) / 0.001
    steady = T_MAX * c
    for dt in (0.1, 0.5, TAU, 3.0, 8.0):
        expect = steady * (1 - math.exp(-dt / TAU)) ** 2
        assert e1.thrust_n(te + dt) == pytest.approx(expect, rel=1e-9)
    assert e1.thrust_n(te - 1e-6) == 0.0
    # the mean delay of the thrust's rise: integral of (1 - T / T_ss) dt = 1.5 tau = 2.0 s
    dt = 1e-3
    ts = te + np.arange(0, 40, dt)
    mean_delay = sum(1 - e1.thrust_n(t) / steady for t in ts) * dt
    assert mean_delay == pytest.approx(2.0, rel=0.002)


@pytest.mark.parametrize("percent,expect_n", [(4.0, 0.0), (5.0, 0.05 * T_MAX), (50.0, 0.5 * T_MAX),
                                              (100.0, T_MAX)])
def test_dead_band_and_steady_thrust_linear_in_the_command(percent, expect_n):
    value = pdc(0.001 + percent / 100 * 0.001)
    m, e1, _ = run([(0.6, "pdc1", value)], 0.7)
    c = (pulse_of(value) - 0.001) / 0.001
    steady = e1.thrust_n(0.7 + 30 * TAU)       # e^-30: settled
    if percent < 5:
        assert steady == 0.0
    else:
        # the PDC's 64-cycle resolution moves the pulse by < 4.4 us: compare with its command
        assert steady == pytest.approx(T_MAX * c, rel=1e-9)
        assert steady == pytest.approx(expect_n, abs=T_MAX * 0.0045)


def test_thrust_curve_exponent_two_is_a_plain_speed_controller():
    params = MotorParams(thrust_curve_exponent=2.0)
    m, e1, _ = run([(0.6, "pdc1", HALF)], 0.7, params)
    c = (pulse_of(HALF) - 0.001) / 0.001
    assert e1.thrust_n(40.0) == pytest.approx(T_MAX * c * c, rel=1e-9)


def test_reverse_gives_75_percent_and_relay_switching_runs_down_through_zero():
    # motor 2 full forward, then the relay flips at 20 s (contacts move 10 ms later)
    m, _, e2 = run([(0.6, "pdc2", FULL), (20.0, "relay2", 1)], 20.1)
    c = (pulse_of(FULL) - 0.001) / 0.001
    assert e2.thrust_n(20.0) == pytest.approx(T_MAX * c, rel=1e-6)
    flip = 20.0 + 0.010
    assert e2.thrust_n(flip - 1e-6) == pytest.approx(T_MAX * c, rel=1e-6)
    ts = np.linspace(flip, flip + 20.0, 2001)
    thrust = np.array([e2.thrust_n(t) for t in ts])
    signs = np.sign(thrust[np.abs(thrust) > 1e-9])
    assert (np.diff(signs) != 0).sum() == 1                       # one sign change: through zero
    # speed: n = -s + 2 s e^(-t/tau) crosses zero at tau ln 2 (n had reached s to within
    # e^(-19.4 s / tau) = 5e-7 before the flip, which moves the crossing by < 1e-6 s)
    assert e2.speed(flip + TAU * math.log(2)) == pytest.approx(0.0, abs=1e-6)
    assert thrust[-1] == pytest.approx(-0.75 * T_MAX * c, rel=1e-5)
    assert e2.stats["reversals_while_spinning"] == 1


def test_a_pulse_out_of_range_is_held_then_the_esc_disarms_and_must_rearm():
    bad = pdc(0.0025)
    m, e1, _ = run([(0.6, "pdc1", HALF), (10.0, "pdc1", bad), (12.0, "pdc1", HALF)], 15.0)
    tb = boundary_after(10.0)
    assert e1.thrust_n(tb + 0.2) == pytest.approx(e1.thrust_n(tb), rel=1e-3)   # held
    assert not e1.armed and e1.stats["disarms"] == 1
    assert e1.motor.target == 0.0
    # disarmed within one 20 ms check of the 0.25 s timeout; then runs down along the lag
    assert e1.thrust_n(tb + 0.25 + 0.021 + 5 * TAU) < 1e-3
    # 50 % again at 12 s: nothing, the ESC wants stop pulses first
    assert e1.thrust_n(15.0) < 1e-3 and e1.stats["rejected_pulses"] == 1


def test_pwm_off_or_an_mcu_reset_is_a_lost_signal():
    m, e1, _ = run([(0.6, "pdc1", HALF), (5.0, "pten", 0)], 6.0)
    assert not e1.armed and e1.stats["disarms"] == 1
    m, e1, _ = run([(0.6, "pdc1", HALF), (5.0, "reset", None)], 6.0)
    # this firmware restarts the PWM at stop at once after the reset: the gap is far shorter
    # than the 0.25 s timeout, so the ESC stays armed, now at stop
    assert e1.armed and e1.command == pytest.approx(0.0, abs=0.002)


def test_a_reset_that_leaves_the_pwm_off_disarms():
    m = MCU()
    e1 = ESC(MotorParams(), 0, None, motor=1).attach(m)
    s = m.sfr
    phase = []

    def main():
        if phase:
            while True:                      # after the reset: the PWM is never restarted
                yield IDLE
        phase.append(1)
        s.PDC1 = HALF
        s.PTPER = 2303
        s.PDC1 = STOP
        s.PTCON = 0x8000 | (3 << 2)
        yield Until(round(0.6 * FCY))
        s.PDC1 = HALF
        yield Until(round(3.0 * FCY))
        yield RESET
    m.load(main)
    m.power_on()
    m.run_for(4.0)
    assert not e1.armed and e1.stats["disarms"] == 1
    assert m.sfr.RCON.SWR == 1


def test_width_changes_take_effect_at_the_pwm_boundary_not_at_the_write():
    m, e1, _ = run([(1.0, "pdc1", FULL)], 1.1)
    te = boundary_after(1.0)
    assert e1.motor.last_change_s == pytest.approx(te, abs=1 / FCY)


def test_both_escs_sit_on_their_board_channels():
    m, e1, e2 = run([(0.6, "pdc2", FULL)], 0.7)
    assert (e1.channel, e1.relay_pin) == (board.PWM_CHANNEL_MOTOR1, board.RELAY_MOTOR1)
    assert (e2.channel, e2.relay_pin) == (board.PWM_CHANNEL_MOTOR2, board.RELAY_MOTOR2)
    assert e1.thrust_n(20.0) == 0.0 and e2.thrust_n(20.0) > 2.0


def test_params_are_checked_naming_the_field():
    from firmware_emu.devices.params import ScenarioError
    with pytest.raises(ScenarioError, match=r"motors\.reverse_efficiency: must be in \(0, 1\]"):
        MotorParams.from_table({"reverse_efficiency": 1.5}, "motors")
    with pytest.raises(ScenarioError, match=r"motors\.dead_band: expected a number"):
        MotorParams.from_table({"dead_band": "5%"}, "motors")


class _AlwaysFullCheck(ESC):
    """The ESC without its input check's shortcut: every check reads the PWM."""

    @property
    def _steady(self):
        return False

    @_steady.setter
    def _steady(self, value):
        pass


def test_the_input_check_s_shortcut_changes_nothing_whatever_the_pwm_does():
    """_check skips reading the PWM when nothing announced or re-configured can have changed
    the pulse; against an ESC that always reads it, thrust, arming and command are equal (==)
    every 5 ms through width changes, relays, PTEN off and on, the override, a pin that stops
    being a PWM output, dead time, a prescale change and a reset."""
    schedule = [(0.6, "pdc1", HALF), (0.9, "pdc2", FULL), (2.0, "relay1", 1),
                (3.0, "sfr", ("OVDCON", 0x3F00 & ~(1 << 9))),      # POVD1H = 0: PWM1H overridden
                (3.2, "sfr", ("OVDCON", 0x3F00)),
                (4.0, "sfr", ("DTCON1", 0x3F)),                    # 63 cycles of dead time
                (4.5, "sfr", ("PWMCON1", 0x0077 & ~(1 << 5))),     # PEN2H = 0
                (4.6, "sfr", ("PWMCON1", 0x0077)),
                (5.0, "pten", 0), (5.1, "pten", 1), (5.2, "pdc1", STOP), (5.9, "pdc1", FULL),
                (7.0, "sfr", ("PTCON", 0x8000 | (2 << 2))),         # 1:16 while on: 0.5 ms
                (7.5, "sfr", ("PTCON", 0x8000 | (3 << 2))),         # (disarmed at 7.25)
                (7.6, "pdc1", STOP), (8.3, "pdc1", HALF),           # armed again
                (9.0, "pdc1", pdc(0.0025)), (9.6, "pdc1", HALF), (9.8, "pten", 0),
                (10.5, "pten", 1), (11.5, "reset", None)]
    fast, full = [], []
    m1, a1, a2 = run(schedule, 13.0, samples=fast)
    m2, b1, b2 = run(schedule, 13.0, esc=_AlwaysFullCheck, samples=full)
    assert fast == full
    assert (a1.stats, a2.stats) == (b1.stats, b2.stats)
    # the schedule did reach the paths it names: disarms (a pulse too short at the new
    # prescale, one out of range for 0.6 s), rejected pulses, re-arming
    assert a1.stats["disarms"] >= 2 and a1.stats["rejected_pulses"] >= 2 and a1.stats["arms"] >= 3
