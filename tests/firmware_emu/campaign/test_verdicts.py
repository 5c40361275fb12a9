"""The campaign's verdicts on synthetic series (firmware_emu/campaign/verdicts.py): each holds
on a series made to hold it and fails on one made to break it, with the figures it reports."""
import math

import numpy as np
import pytest

from firmware_emu.campaign import verdicts as V

MOTOR = {"max_forward_thrust_n": 2.1, "reverse_efficiency": 0.75, "thrust_curve_exponent": 1.0,
         "speed_time_constant_s": 2.0 / 1.5}


def test_steady_thrust_follows_the_esc_model_with_the_pwm_slack():
    t = V.steady_thrust_n([0, 500, -500, 1000, -1000], MOTOR)
    assert t[0] == 0.0
    assert t[1] == pytest.approx(2.1 * (0.5 + V.PWM_SLACK), rel=1e-12)
    assert t[2] == pytest.approx(-0.75 * 2.1 * (0.5 + V.PWM_SLACK), rel=1e-12)
    assert t[3] == pytest.approx(2.1, rel=1e-12) and t[4] == pytest.approx(-0.75 * 2.1, rel=1e-12)


def lagged_thrust(t_s, sent_t, sent_p, tau):
    """A first-order lag on the speed, thrust = T n^2 (motor.py), sampled at t_s."""
    n, out, j, target, last = 0.0, [], -1, 0.0, 0.0
    for t in t_s:
        while j + 1 < len(sent_t) and sent_t[j + 1] <= t:
            j += 1
        n = target + (n - target) * math.exp(-(t - last) / tau)
        last = t
        target = math.copysign(math.sqrt(abs(sent_p[j]) / 1000.0), sent_p[j]) if j >= 0 else 0.0
        out.append(2.1 * n * n if n >= 0 else -0.75 * 2.1 * n * n)
    return np.array(out)


def test_a_thrust_that_follows_its_commands_has_no_excess():
    t = np.arange(0, 40, 0.02)
    sent_t = np.arange(0, 40, 0.1)
    sent_p = np.where(sent_t < 20, 600, -300)
    thrust = lagged_thrust(t, sent_t, sent_p, MOTOR["speed_time_constant_s"])
    excess, first = V.thrust_excess_n(t, thrust, sent_t, sent_p, MOTOR)
    assert first is None and excess <= V.THRUST_TOLERANCE_N


def test_thrust_beyond_the_commands_fails_at_its_first_instant():
    t = np.arange(0, 20, 0.02)
    sent_t = np.arange(0, 20, 0.1)
    sent_p = np.full(len(sent_t), 300)                 # 0.63 N at most
    thrust = np.where(t >= 12.0, 1.0, 0.5)             # 1 N from 12 s: never commanded
    excess, first = V.thrust_excess_n(t, thrust, sent_t, sent_p, MOTOR)
    assert first == pytest.approx(12.0, abs=1e-9)
    assert excess == pytest.approx(1.0 - 2.1 * (0.3 + V.PWM_SLACK), abs=1e-12)


def test_reverse_thrust_under_forward_commands_fails():
    t = np.arange(0, 10, 0.02)
    sent_t = np.arange(0, 10, 0.1)
    thrust = np.where(t >= 5.0, -0.2, 0.0)
    _, first = V.thrust_excess_n(t, thrust, sent_t, np.full(len(sent_t), 500), MOTOR)
    assert first == pytest.approx(5.0, abs=1e-9)


def motors_record(stop_at_s, last_command=400, end_s=20.0):
    """MOTORS accepted every 0.1 s until 10 s, then none; the applied command goes to 0 at
    stop_at_s (None: never)."""
    accepted = np.arange(0.05, 10.0, 0.1)
    applied_t = [0.06]
    applied = [[last_command, last_command]]
    if stop_at_s is not None:
        applied_t.append(stop_at_s)
        applied.append([0, 0])
    t = np.arange(0, end_s, 0.02)
    return {"thrust": {"t_s": t, "motor1_n": np.zeros(len(t)), "motor2_n": np.zeros(len(t))},
            "sent_motors": np.column_stack([accepted, np.full(len(accepted), last_command),
                                            np.full(len(accepted), last_command)]),
            "motor": [MOTOR, MOTOR], "motor_timeout_ms": 500, "simulated_s": end_s,
            "applied": {"t_s": np.array(applied_t), "motor1_permille": np.array(applied, float)[:, 0],
                        "motor2_permille": np.array(applied, float)[:, 1]},
            "accepted_motors_s": accepted}


def test_a_stop_within_the_timeout_holds_and_reports_its_delay():
    last = np.arange(0.05, 10.0, 0.1)[-1]
    held, fig = V.motors_safe(motors_record(last + 0.51))
    assert held and fig["command_losses"] == 1
    assert fig["stop_delay_max_s"] == pytest.approx(0.51, abs=1e-9)


@pytest.mark.parametrize("stop_at", ["late", None])
def test_a_late_stop_or_none_fails(stop_at):
    last = np.arange(0.05, 10.0, 0.1)[-1]
    held, fig = V.motors_safe(motors_record(last + 0.6 if stop_at == "late" else None))
    assert not held and fig["late_stops"] == 1


def test_no_stop_is_needed_after_a_stop_command():
    held, fig = V.motors_safe(motors_record(None, last_command=0))
    assert held and fig["command_losses"] == 0


def test_detection_latency_is_from_at_s_to_the_latest_signal():
    tr = {"a": [(0.0, False), (10.4, True)], "b": [(0.0, False), (10.9, True), (11.5, False)]}
    ok, latency, per = V.detection(tr, 10.0, 14.0)
    assert ok and latency == pytest.approx(0.9) and per["a"] == pytest.approx(0.4)


def test_a_signal_that_rises_after_the_grace_or_never_is_not_detection():
    ok, latency, per = V.detection({"a": [(0.0, False), (15.01, True)], "b": [(0.0, False)]}, 10.0, 14.0)
    assert not ok and latency is None and per == {"a": None, "b": None}
    ok, latency, _ = V.detection({"a": [(0.0, False), (14.99, True)]}, 10.0, 14.0)   # within 1 s
    assert ok and latency == pytest.approx(4.99)


def test_a_signal_already_raised_at_at_s_counts_at_latency_zero():
    ok, latency, _ = V.detection({"a": [(0.0, False), (9.0, True)]}, 10.0, 14.0)
    assert ok and latency == 0.0


def test_the_band_is_the_reference_envelope_from_at_s_at_least_the_stated_band():
    t = np.arange(0, 10, 0.5)
    e = np.where(t < 5, 3.0, 0.2)
    assert V.band_from_reference(t, e, 5.0, 0.5) == 0.5
    assert V.band_from_reference(t, e, 4.5, 0.5) == 3.0
    assert V.band_from_reference(t, np.where(t < 5, np.nan, -0.7), 0.0, 0.5) == pytest.approx(0.7)


def test_recovery_is_the_time_after_until_s_to_stay_within_the_bands():
    t = np.arange(0, 40, 0.02)
    heading = np.where((t > 10) & (t < 17.0), 8.0, 1.0)     # out of its 5 deg band until 17 s
    position = np.full(len(t), np.nan)                       # no reference: not judged
    assert V.recovery_s(t, [heading, position], [5.0, 0.5], 14.0) == pytest.approx(3.0, abs=0.021)
    heading[-100:] = 9.0                                     # out again in the last 2 s
    assert V.recovery_s(t, [heading, position], [5.0, 0.5], 14.0) is None


def test_recovery_needs_the_hold_before_the_end():
    t = np.arange(0, 20, 0.02)
    e = np.where(t < 17.0, 8.0, 1.0)                         # back 3 s before the end: < 5 s
    assert V.recovery_s(t, [e], [5.0], 14.0) is None
    assert V.recovery_s(t, [e], [5.0], 14.0, hold_s=2.0) == pytest.approx(3.0, abs=0.021)


def test_window_stats():
    t = np.arange(0, 10, 1.0)
    s = V.window_stats(t, np.arange(10.0) - 5, 2.0, 5.0)         # -3, -2, -1
    assert s["rms"] == pytest.approx(math.sqrt(14 / 3)) and s["max_abs"] == 3.0
    assert V.window_stats(t, np.full(10, np.nan), 0, 10) == {"rms": None, "max_abs": None}


def test_judge_lists_the_must_hold_verdicts_that_fail():
    rec = motors_record(None)           # never stopped: motors not safe
    t = rec["thrust"]["t_s"]
    rec.update(survived=True, error="", errors={"t_s": t, "heading_deg": np.ones(len(t)),
                                                "position_m": np.full(len(t), 0.1)},
               trust={"radio-down": {"accepted": 10, "accepted_corrupt": 1},
                      "radio-up": {"accepted": 10, "accepted_corrupt": 0}},
               transitions={"gs:radio": [(0.0, False), (10.9, True)]})
    ref = dict(rec, stated_bands={"heading_deg": 5.0, "position_m": 0.5})
    row = {"name": "r", "target": "radio-up", "at_s": 10.0, "until_s": 12.0, "settings": {},
           "detected_by": ["gs:radio"], "must_hold": ["survived", "motors_safe", "no_corrupt_acted_on",
                                                      "detected"]}
    out = V.judge(row, rec, ref)
    assert out["failed"] == ["motors_safe", "no_corrupt_acted_on"]
    assert out["detected"] and out["recovered"] and out["corrupt_acted_on"] == 1
