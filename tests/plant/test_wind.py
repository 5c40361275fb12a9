"""Wind models: direction convention, schedules, the thesis's random wind, Dryden, 1-cos gust,
composition, and determinism whatever the query pattern."""
import math

import numpy as np
import pytest

from plant.wind import (CompositeWind, ConstantWind, DrydenTurbulence, OneMinusCosineGust,
                        ThesisRandomWind, WindSchedule)
from plant.wind.dryden import dryden_scales


def test_wind_from_the_north_blows_south():
    assert ConstantWind(3.0, 0.0).velocity_ned(0.0, 20.0) == pytest.approx((-3.0, 0.0, 0.0))
    assert ConstantWind(3.0, 90.0).velocity_ned(0.0, 20.0) == pytest.approx((0.0, -3.0, 0.0), abs=1e-12)


def test_schedule_steps_and_ramps():
    pts = ((0.0, 1.0, 350.0), (10.0, 3.0, 10.0))
    step, ramp = WindSchedule(pts, "step"), WindSchedule(pts, "ramp")
    assert step.speed_and_direction(9.99) == (1.0, 350.0)
    assert step.speed_and_direction(10.0) == (3.0, 10.0)
    s, d = ramp.speed_and_direction(5.0)
    assert s == pytest.approx(2.0) and d % 360 == pytest.approx(0.0, abs=1e-9)   # the shorter arc
    assert ramp.speed_and_direction(99.0) == (3.0, 10.0)


def test_thesis_random_wind_holds_its_samples_for_2_s_and_30_s_within_the_bounds():
    w = ThesisRandomWind(3.0, 30.0, seed=5)
    t = np.arange(0.0, 600.0, 0.1)
    sd = np.array([w.speed_and_direction(x) for x in t])
    assert np.all(np.abs(sd[:, 0] - 3.0) <= 1.0) and np.all(np.abs(sd[:, 1] - 30.0) <= 10.0)
    speed_changes = t[1:][np.diff(sd[:, 0]) != 0]
    dir_changes = t[1:][np.diff(sd[:, 1]) != 0]
    assert np.allclose(np.mod(speed_changes + 1e-9, 2.0), 0.0, atol=1e-6)
    assert np.allclose(np.mod(dir_changes + 1e-9, 30.0), 0.0, atol=1e-6)
    # uniform of magnitude 1: mean 0 and variance 1/3 over 300 samples (4-sigma bounds)
    samples = np.array([w.speed_and_direction(2.0 * k)[0] for k in range(300)]) - 3.0
    assert abs(samples.mean()) < 4 * math.sqrt(1 / 3 / 300)
    assert samples.var() == pytest.approx(1 / 3, rel=0.25)


def test_random_winds_do_not_depend_on_the_order_or_grid_of_queries():
    times = np.linspace(0.0, 200.0, 777)
    for make in (lambda: ThesisRandomWind(3.0, 0.0, seed=9), lambda: DrydenTurbulence(4.0, 0.0, seed=9)):
        a, b = make(), make()
        forward = [a.velocity_ned(t, 20.0) for t in times]
        b.velocity_ned(190.0, 20.0)                      # jump ahead first, then ask backwards
        backward = [b.velocity_ned(t, 20.0) for t in times[::-1]][::-1]
        assert forward == backward
    assert ThesisRandomWind(3.0, 0.0, seed=1).velocity_ned(5.0, 0) != ThesisRandomWind(3.0, 0.0, seed=2).velocity_ned(5.0, 0)


def test_dryden_low_altitude_scales_follow_mil_f_8785c():
    lu, lw, su, sw = dryden_scales(20.0, 4.0)
    h = 20.0 / 0.3048
    assert lw == pytest.approx(20.0)
    assert lu == pytest.approx(h / (0.177 + 0.000823 * h) ** 1.2 * 0.3048)
    assert sw == pytest.approx(0.4) and su == pytest.approx(0.4 / (0.177 + 0.000823 * h) ** 0.4)


def test_dryden_has_the_stated_variances_and_the_longitudinal_correlation():
    d = DrydenTurbulence(4.0, 0.0, seed=3, sample_s=0.1)
    n = 60000                                              # 6000 s: ~200 correlation times of u
    x = np.array([d._samples[k] for k in range(n)])
    su, sw = d.scales["sigma_u_mps"], d.scales["sigma_w_mps"]
    # sample variance of a correlated process: ~sqrt(2 T_corr / T) relative error, ~7 % for u
    assert x[:, 0].std() == pytest.approx(su, rel=0.15)
    assert x[:, 1].std() == pytest.approx(su, rel=0.15)
    assert x[:, 2].std() == pytest.approx(sw, rel=0.1)
    # u's autocorrelation is exp(-V tau / L_u): at tau = L_u / V it is 1/e
    lag = int(round(d.scales["L_u_m"] / 4.0 / 0.1))
    rho = np.corrcoef(x[:-lag, 0], x[lag:, 0])[0, 1]
    assert rho == pytest.approx(math.exp(-1.0), abs=0.1)


def test_dryden_is_continuous_between_its_samples():
    d = DrydenTurbulence(4.0, 0.0, seed=3, sample_s=0.05)
    a, b = d.velocity_ned(10.0 - 1e-9, 20.0), d.velocity_ned(10.0 + 1e-9, 20.0)
    assert max(abs(x - y) for x, y in zip(a, b)) < 1e-6


def test_one_minus_cosine_gust_shape():
    g = OneMinusCosineGust(start_s=10.0, duration_s=4.0, amplitude_mps=3.0, from_deg=0.0)
    assert g.velocity_ned(9.0, 0) == (0.0, 0.0, 0.0)
    assert g.velocity_ned(12.0, 0)[0] == pytest.approx(-3.0)          # peak at mid-gust
    assert g.velocity_ned(11.0, 0)[0] == pytest.approx(-1.5)
    assert g.velocity_ned(14.5, 0) == (0.0, 0.0, 0.0)


def test_composite_wind_is_the_sum_of_its_components():
    c = CompositeWind([ConstantWind(2.0, 0.0), OneMinusCosineGust(0.0, 2.0, 1.0, 90.0)])
    assert c.velocity_ned(1.0, 0) == pytest.approx((-2.0, -1.0, 0.0))


def test_dryden_lateral_and_vertical_autocorrelations_have_the_mil_f_8785c_form():
    # MIL-F-8785C's v and w spectra, sigma^2 L/(pi V) (1 + 3 (L w/V)^2) / (1 + (L w/V)^2)^2, have
    # the autocorrelation sigma^2 e^-xi (1 - xi/2), xi = V tau / L: it crosses zero at xi = 2 and
    # is 0.184 at xi = 1 (a first-order filter, e.g. sqrt(3) -> 1 in the numerator, gives e^-xi,
    # 0.368 and 0.135; a 10x longer time constant gives 0.9 at xi = 1). L_v = L_u, L_w = h.
    # V = 20 m/s makes L_v/V 5.8 s and L_w/V 1 s; 30,000 s is ~2600 independent stretches of v, so a
    # correlation's standard error is ~0.02 (measured within 0.02 over seeds 3-5): 0.06 is 3 sigma.
    v_mean, dt = 20.0, 0.1
    d = DrydenTurbulence(v_mean, 0.0, seed=4, sample_s=dt)
    x = np.array([d._samples[k] for k in range(300_000)])
    for j, length_m in ((1, d.scales["L_u_m"]), (2, d.scales["L_w_m"])):
        s = x[:, j] - x[:, j].mean()
        for xi in (0.5, 1.0, 2.0, 3.0):
            lag = int(round(xi * length_m / v_mean / dt))
            xi_lag = lag * dt * v_mean / length_m
            rho = np.mean(s[:-lag] * s[lag:]) / s.var()
            assert rho == pytest.approx(math.exp(-xi_lag) * (1.0 - xi_lag / 2.0), abs=0.06), (j, xi)


def test_gust_and_turbulence_blow_the_way_they_say():
    # a gust from the east blows west (NED east < 0); its vertical part is positive down
    g = OneMinusCosineGust(start_s=0.0, duration_s=4.0, amplitude_mps=3.0, from_deg=90.0, down_amplitude_mps=1.0)
    assert g.velocity_ned(2.0, 0) == pytest.approx((0.0, -3.0, 1.0), abs=1e-12)
    g_up = OneMinusCosineGust(start_s=0.0, duration_s=4.0, amplitude_mps=0.0, down_amplitude_mps=-0.5)
    assert g_up.velocity_ned(1.0, 0)[2] == pytest.approx(-0.25)        # an updraft, half-way up the 1-cos
    # Dryden's u is along the mean wind, v to its right, w down: from the east, u blows west,
    # v north (right of a westward wind), w down
    d = DrydenTurbulence(4.0, 90.0, seed=1)
    for t in (3.0, 17.3):
        u, v, w = d.components(t)
        assert d.velocity_ned(t, 20.0) == pytest.approx((v, -u, w), abs=1e-12)
