"""Where the yaw damping comes from (docs/plant.md): the physical terms from the hull's and fins'
geometry, the residual N_r fitted to table 5.1, and the two figures they are measured against:
table 5.1's three pulses and the settling of thesis-sim1 (fig 2.8)."""
import math

import numpy as np
import pytest

from plant import AirshipParams, derive
from plant.damping_budget import TABLE_5_1, motor_thrusts, pulse_budget, sim1_budget
from plant.dynamics.fins import make_fins
from plant.dynamics.hull_rotation import make_hull_rotation

A = AirshipParams()
D = derive(A)
HULL_ROTATION = make_hull_rotation(1.225, 0.62, 1.2, *D.hull_rotation_nodes)
K = 0.5 * 1.225 * 0.62 * 1.2          # (rho/2) eta C_DC


def strips(v, w, q, r, n=4000):
    """The rotational increment of the cross-flow drag on n strips of the profile (the integral
    hull_rotation.py approximates with a node per side): (Fy, Fz, My, Mz)."""
    e = np.linspace(0.0, A.length_m, n + 1)
    e = 0.5 * (e[1:] + e[:-1])
    de = A.length_m / n
    c = np.interp(e, A.hull_profile_from_nose_m, A.hull_profile_diameter_m) * de
    x = A.nose_to_cov_m - e
    s, t = v + x * r, w - x * q
    dy = -K * c * (s * np.abs(s) - v * abs(v))
    dz = -K * c * (t * np.abs(t) - w * abs(w))
    return dy.sum(), dz.sum(), -(x * dz).sum(), (x * dy).sum()


def test_the_hull_profile_holds_the_thesis_s_volume_centroid_and_stations():
    # the profile (an estimate: airship.py) against V_H = 14.11 m^3, epsilon_m = 3.5 m (eq 2.37)
    # and eq 2.34's stations: measured 14.106 m^3 and 3.518 m
    assert D.hull_volume_from_profile_m3 == pytest.approx(A.volume_m3, rel=0.005)
    assert D.hull_centroid_from_nose_m == pytest.approx(A.nose_to_cov_m, abs=0.05)
    for x, d in zip(A.hull_station_from_nose_m, A.hull_station_diameter_m):
        assert np.interp(x, A.hull_profile_from_nose_m, A.hull_profile_diameter_m) == d
    assert max(A.hull_profile_diameter_m) == A.diameter_m


def test_the_hull_in_pure_rotation_is_damped_by_its_cross_flow_integral():
    # N = -(rho/2) eta C_DC r|r| int 2R |x|^3 dx, exact at the nodes: int 2R|x|^3 = 102.1 m^4,
    # so 47 N m s^2; and the same against 4000 strips within 0.1 %
    a3 = D.hull_rotation_moments[1] + D.hull_rotation_moments[3]
    assert a3 == pytest.approx(102.1, abs=0.1)
    for r in (0.05, -0.3):
        _, _, _, mz = HULL_ROTATION(0.0, 0.0, 0.0, r)
        assert mz == pytest.approx(-K * a3 * r * abs(r), rel=1e-9)
        assert mz == pytest.approx(strips(0.0, 0.0, 0.0, r)[3], rel=1e-3)
    # pitch alike (a body of revolution), its moment against the rate
    _, _, my, mz = HULL_ROTATION(0.0, 0.0, 0.2, 0.0)
    assert my == pytest.approx(-K * a3 * 0.04, rel=1e-9) and mz == 0.0


@pytest.mark.parametrize("v, r, rel", [(1.0, 0.02, 1e-4), (0.6, 0.1, 1e-4), (0.0, 0.2, 1e-4),
                                       (0.3, 0.1, 0.05), (0.2, 0.2, 0.05), (0.5, 0.3, 0.05),
                                       (-0.5, 0.3, 0.05)])
def test_the_hull_s_two_nodes_follow_the_strip_integral(v, r, rel):
    # exact in pure rotation and when the sideslip dominates (|v| > |x r| all along the hull: the
    # first two cases); where a station's cross flow changes sign along the hull the node per side
    # misses the kink: measured 1.0, 2.3, 4.0 and 2.1 % low in the last four
    _, _, _, mz = HULL_ROTATION(v, 0.0, 0.0, r)
    assert mz == pytest.approx(strips(v, 0.0, 0.0, r)[3], rel=rel)
    assert HULL_ROTATION(v, 0.0, 0.0, 0.0) == (0.0, 0.0, -0.0, 0.0)     # no rotation, no term


def test_the_fins_follow_eq_2_44_at_small_angles_and_a_flat_plate_broadside():
    fins = make_fins(1.225, 0.32, 2.865, 1.2, 0.8, 3.75)
    # 2 deg of sideslip at 3 m/s: two fins, q0 S_F C_N_alpha alpha each (eq 2.42, 2.44), and the
    # cross-flow term's C_N_90 alpha / C_N_alpha = 1.5 % more (measured 1.4 %)
    u, v = 3.0, 3.0 * math.tan(math.radians(2.0))
    fy = fins(u, v, 0.0, 0.0, 0.0, 0.0)[0]
    eq_2_44 = -2 * 0.5 * 1.225 * (u * u + v * v) * 0.32 * 2.865 * math.radians(2.0)
    assert fy / eq_2_44 - 1.0 == pytest.approx(1.2 * math.radians(2.0) / 2.865, abs=0.002)
    # broadside (u = 0): a flat plate's C_N = 1.2, not eq 2.44's 2.865 pi/2 = 4.5
    fy = fins(0.0, 1.0, 0.0, 0.0, 0.0, 0.0)[0]
    assert fy == pytest.approx(-2 * 0.5 * 1.225 * 0.32 * 1.2, rel=1e-12)


def test_the_motor_lag_gives_the_pulse_s_impulse_as_the_rig_s_motors_do():
    # thrust (1 - e^(-t/tau))^2 of 2.1 N x 0.7 forward and 0.75 x 2.1 N reverse: 1.827 Nm at full
    # speed; over a 6 s pulse the moment's impulse is 8.6 N m s, not 6 x 1.8 = 10.8 (the 2 s lag)
    t1, t2 = motor_thrusts(1e3, 2e3)
    assert 0.6 * (t1 - t2) == pytest.approx(0.6 * (0.7 * 2.1 + 0.75 * 2.1), rel=1e-12)
    impulse = sum(0.6 * (a - b) * 0.01 for a, b in (motor_thrusts(0.01 * k + 0.005, 6.0) for k in range(12000)))
    assert impulse == pytest.approx(8.56, abs=0.02)


@pytest.fixture(scope="module")
def pulses():
    return {length: pulse_budget(length) for length, _ in TABLE_5_1}


@pytest.mark.parametrize("length, turned_deg", TABLE_5_1)
def test_table_5_1_pulses_turn_the_airship_as_the_real_one_within_35_percent(pulses, length, turned_deg):
    # issue 14's target, with the plant's defaults: measured 29.7, 56.3 and 102.2 deg (table 5.1:
    # 34, 50, 100); and it has stopped turning by 120 s (under 0.05 deg/s)
    b = pulses[length]
    assert b["turned_deg"] == pytest.approx(turned_deg, rel=0.35)
    assert abs(b["final_rate_deg_s"]) < 0.05


def test_the_yaw_moments_account_for_the_whole_impulse_and_the_residual_for_most_of_it(pulses):
    # from rest to rest the terms' angular impulses cancel the motors' (within 1 %: the rectangle
    # rule and the rigid body's own terms); shares measured (6, 11, 20 s): fins 6.1/8.5/10.0 %,
    # the hull's rotation 9.4/13.8/16.7 %, the residual N_r 84.8/77.9/73.2 %; the translation's
    # cross flow, the coupling and the tether next to nothing in still air
    for b in pulses.values():
        share = b["share"]
        assert sum(share.values()) == pytest.approx(1.0, abs=0.01)
        assert 0.65 < share["residual N_r"] < 0.9
        assert 0.04 < share["fins (eq 2.41-2.52)"] < 0.15
        assert 0.07 < share["hull cross flow in rotation"] < 0.22
        for quiet in ("hull cross flow at the COV (eq 2.29-2.40)", "added-mass coupling (eq 2.15)", "tether"):
            assert abs(share[quiet]) < 0.01
    # the faster the spin, the more the quadratic terms take
    s = [pulses[length]["share"]["hull cross flow in rotation"] for length, _ in TABLE_5_1]
    assert s[0] < s[1] < s[2]


def test_the_physical_terms_alone_leave_the_airship_coasting():
    # without the residual the 6 s pulse turns it 161 deg by 120 s and still turning at 0.49 deg/s
    # (table 5.1: 34): quadratic damping cannot stop a slow spin
    b = pulse_budget(6.0, ["airship.yaw_damping_nm_s_per_rad=0"])
    assert b["turned_deg"] > 150.0 and b["final_rate_deg_s"] > 0.3


def test_the_propellers_take_under_one_percent_of_the_pulse():
    # off by default (airship.py); on, their drag and the thrust's fall with inflow take 0.2 % of
    # the 6 s pulse's impulse (measured)
    b = pulse_budget(6.0, ["airship.aero.propellers=true"])
    assert 0.0 < b["share"]["propellers"] < 0.01


def test_thesis_sim1_settles_into_the_wind_as_fig_2_8_does():
    # fig 2.8, "the damped yawing movement": the yaw error's largest excursion in each fifth of
    # the 600 s, measured 90, 36.6, 28.8, 17.4, 4.3 deg; the last fifth within a few degrees (< 5) of
    # the wind, on average within 0.5 deg. The terms' work on the yaw motion from 20 s: the fins,
    # the hull's rotation and N_r take energy out, the aft hull's cross flow (eq 2.38) and the
    # added-mass coupling feed the swing (it is driven by the crosswind swing on the tether)
    b = sim1_budget()
    assert b["last_fifth_max_deg"] < 5.0
    assert abs(b["last_fifth_mean_deg"]) < 0.5
    f = b["fifths_max_deg"]
    assert f[1] > f[2] > f[3] > f[4]
    work = b["work_j"]
    for damping in ("fins (eq 2.41-2.52)", "hull cross flow in rotation", "residual N_r"):
        assert work[damping] < 0.0
