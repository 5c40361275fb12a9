"""The thesis's simulations of section 2.4.2 and table 5.2, as shapes and scalings (REFERENCE 8.7:
its numbers do not follow from one excess lift, so single numbers are not compared)."""
import math

import numpy as np
import pytest

from tests.plant.helpers import damping_ratio, oscillation, run_scenario

T, X, Y, Z, YAW = 0, 1, 2, 3, 6


def _wrap(deg):
    return (np.asarray(deg) + 180.0) % 360.0 - 180.0


def test_simulation_1_lifts_off_and_weather_cocks_into_the_wind():
    rows = run_scenario("thesis-sim1", 600.0)
    assert rows[0, 19] == 1 and rows[-1, 19] == 0                 # on the ground, then not
    assert rows[-1, Z] < -19.0                                     # risen to the tether's length
    err = _wrap(rows[:, YAW] - 90.0)                               # wind from 90 deg
    t = rows[:, T]
    early = np.abs(err[(t > 20) & (t < 120)])
    late = err[t > 500]
    # Nose into the wind on average within 3 deg (measured 0.3), and the yaw swing decays: the
    # largest error in the last 100 s is under 25 % of the largest between 20 and 120 s
    # (measured 3.8 deg against 49 deg, 8 %): the weather-cocking swing decays (fig 2.8;
    # tests/plant/test_yaw_damping.py has its settling and who damps it).
    assert abs(np.mean(late)) < 3.0
    assert np.max(np.abs(late)) < 0.25 * np.max(early)


def _head_wind(speed):
    rows = run_scenario(f"thesis-sim2-{speed}", 300.0)
    mean, periods, peaks = oscillation(rows[:, T], rows[:, X])
    return mean, float(np.mean(periods[:4])), damping_ratio(peaks)


def test_simulation_2_offset_grows_with_wind_period_stays_damping_rises():
    r = {s: _head_wind(s) for s in ("1", "2.5", "4")}
    offsets = [-r[s][0] for s in ("1", "2.5", "4")]
    periods = [r[s][1] for s in ("1", "2.5", "4")]
    zetas = [r[s][2] for s in ("1", "2.5", "4")]
    assert 0 < offsets[0] < offsets[1] < offsets[2]                  # blown downwind, more and more
    # drag ~ V^2: offset ratios 6.25 and 16 within 10 % (the tether's stretch and pitch bend it)
    assert offsets[1] / offsets[0] == pytest.approx(6.25, rel=0.1)
    assert offsets[2] / offsets[0] == pytest.approx(16.0, rel=0.1)
    # "the oscillation period is the same in all cases": within 5 % (measured 24.3-25.1 s)
    assert max(periods) / min(periods) < 1.05
    assert zetas[0] < zetas[1] < zetas[2]
    # table 5.2 / 5.3: zeta 0.03 at 1 m/s, 0.1 at 3 m/s; ours 0.04 at 1, 0.11 at 2.5 m/s
    assert 0.02 < zetas[0] < 0.06


def test_pendulum_frequency_scales_as_table_5_2():
    table = {5: 0.48, 10: 0.35, 15: 0.28, 20: 0.25}                 # wn, rad/s, 1 m/s wind
    wn = {}
    for length in table:
        rows = run_scenario("thesis-sim2-1", 200.0, [f"tether.length_m={length}"])
        _, periods, _ = oscillation(rows[:, T], rows[:, X])
        wn[length] = 2 * math.pi / float(np.mean(periods[:4]))
    for length in (5, 10, 15):
        # the ratios wn(L)/wn(20 m) of table 5.2 within 10 % (sqrt(20/L) is 2, 1.41, 1.15)
        assert wn[length] / wn[20] == pytest.approx(table[length] / table[20], rel=0.1)
        assert wn[length] / wn[20] == pytest.approx(math.sqrt(20 / length), rel=0.05)


@pytest.mark.parametrize("name", ["thesis-sim3-thrust-0", "thesis-sim3-thrust-2"])
def test_simulation_3_forward_thrust_moves_the_airship_upwind_of_the_anchor(name):
    rows = run_scenario(name, 300.0)
    mean, _, peaks = oscillation(rows[:, T], rows[:, X])
    assert mean > 1.0                                # north of the anchor, into the (head) wind
    if name.endswith("-0"):
        # thesis: 3-4 m on a 20 m tether with 2 x 2 N (with the scenarios' 2.25 kg ballast: 3.6 m)
        assert 3.0 < mean < 4.0


def test_wind_increases_the_damping_of_the_thrust_oscillation():
    z = []
    for name in ("thesis-sim3-thrust-0", "thesis-sim3-thrust-2"):
        rows = run_scenario(name, 300.0)
        z.append(damping_ratio(oscillation(rows[:, T], rows[:, X])[2]))
    assert z[1] > 2 * z[0]


def test_simulation_3_yaw_moment_turns_the_nose_clockwise_at_a_steady_rate():
    rows = run_scenario("thesis-sim3-yaw", 120.0)
    yaw = np.unwrap(np.radians(rows[:, YAW]))
    assert yaw[-1] > 2 * math.pi                                  # clockwise, more than a turn
    r = rows[:, 12]
    # the rate levels off at 0.088 rad/s, 5 deg/s (N_r and the quadratic fin and hull terms; over
    # the last 20 s it varies by 0.01 %; 5 % bound)
    assert np.ptp(r[-200:]) < 0.05 * r[-1]
