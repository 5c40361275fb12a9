"""Dryden turbulence against MIL-F-8785C's spectra (plant/wind/dryden.py): the three gust velocities
and the three rotational gust rates, Welch's estimate (scipy.signal) of a long sampled record
against the specification's formulas.

The record: 2^18 samples of 50 ms (3.6 h) at the sample points (no interpolation), one-sided
spectra in units^2/Hz, S(f) = 2 pi Phi(2 pi f) for the specification's Phi(omega) with
sigma^2 = int_0^inf Phi d omega. Welch with 4096-sample Hann segments, half overlapping: 127
segments, so one bin's estimate scatters by about 1/sqrt(127 x 0.95) = 9 %; bins are averaged in
bands of a factor 1.5 in frequency, 8 to 180 bins each, to 1-3 % (one sigma), and each band is
asserted within 10 %. Bands from 0.005 Hz (3 cycles of a segment; the leakage of Hann's window from
below is then under 1 % for these spectra, falling as 1/f^2 or slower) to 1 Hz (a tenth of the
sample rate's Nyquist frequency: what aliases from above it is under 0.5 % there).
"""
import math

import numpy as np
import pytest
from scipy.signal import csd, welch

from plant.wind import DrydenTurbulence
from plant.wind.dryden import dryden_scales

N = 2 ** 18
DT = 0.05


def phi(kind: str, omega, speed: float, altitude_m: float, w20: float, span: float):
    """MIL-F-8785C's one-sided temporal spectra Phi(omega), omega in rad/s."""
    lu, lw, su, sw = dryden_scales(altitude_m, w20)
    lv, sv = lu, su
    o = np.asarray(omega)

    def second(l, s):
        x = (l * o / speed) ** 2
        return s * s * l / (math.pi * speed) * (1 + 3 * x) / (1 + x) ** 2

    if kind == "u":
        return su * su * 2 * lu / (math.pi * speed) / (1 + (lu * o / speed) ** 2)
    if kind == "v":
        return second(lv, sv)
    if kind == "w":
        return second(lw, sw)
    if kind == "p":
        return sw * sw / (speed * lw) * 0.8 * (math.pi * lw / (4 * span)) ** (1 / 3) / (1 + (4 * span * o / (math.pi * speed)) ** 2)
    if kind == "q":
        return (o / speed) ** 2 / (1 + (4 * span * o / (math.pi * speed)) ** 2) * second(lw, sw)
    if kind == "r":
        return (o / speed) ** 2 / (1 + (3 * span * o / (math.pi * speed)) ** 2) * second(lv, sv)
    raise ValueError(kind)


def record(speed, altitude_m, w20, span, seed):
    d = DrydenTurbulence(speed, 0.0, seed, altitude_m=altitude_m, w20_mps=w20, rotational=True, span_m=span)
    a = np.array(d.sample_points(N))
    return dict(zip("uvwpqr", a.T)), d


CASES = [(4.0, 20.0, 4.0, 2.2, 3), (2.0, 20.0, 6.0, 2.2, 16), (4.0, 20.0, 4.0, 8.0, 5)]


@pytest.fixture(scope="module", params=CASES, ids=["4 m/s", "2 m/s W20 6", "span 8 m"])
def case(request):
    speed, altitude, w20, span, seed = request.param
    series, d = record(speed, altitude, w20, span, seed)
    return request.param, series, d


@pytest.mark.parametrize("kind", list("uvwpqr"))
def test_welch_estimate_follows_the_specification_s_spectrum(case, kind):
    (speed, altitude, w20, span, _), series, _ = case
    f, s = welch(series[kind], fs=1.0 / DT, window="hann", nperseg=4096, noverlap=2048)
    analytic = 2 * math.pi * phi(kind, 2 * math.pi * f, speed, altitude, w20, span)
    edges = [0.005]
    while edges[-1] < 1.0:
        edges.append(edges[-1] * 1.5)
    worst = 0.0
    for lo, hi in zip(edges, edges[1:]):
        band = (f >= lo) & (f < min(hi, 1.0))
        if band.sum() < 8:
            continue
        ratio = s[band].mean() / analytic[band].mean()
        worst = max(worst, abs(ratio - 1.0))
        assert ratio == pytest.approx(1.0, abs=0.10), f"{kind}: {lo:.4f}-{hi:.4f} Hz"
    assert worst > 0.0


@pytest.mark.parametrize("kind", list("pqr"))
def test_the_rotational_rates_have_the_specification_s_variance(case, kind):
    # sigma^2 = int_0^inf Phi d omega (p: the closed form dryden.py uses); the sample variance of
    # 3.6 h of a process correlated over seconds within 5 %
    (speed, altitude, w20, span, _), series, d = case
    omega = np.linspace(0.0, 2000.0, 400001)
    var = np.trapezoid(phi(kind, omega, speed, altitude, w20, span), omega)
    if kind == "p":
        assert var == pytest.approx(d.scales["sigma_p_rps"] ** 2, rel=1e-3)
    assert np.var(series[kind]) == pytest.approx(var, rel=0.05)


def test_r_g_is_minus_the_gradient_of_v_along_the_wind_and_q_g_that_of_w():
    # r_g = -(s/V) v / (1 + 3b s/(pi V)): at low frequency the cross spectrum of v and r_g is
    # -i (omega / V) S_v (conj(V) R, scipy's csd), its imaginary part negative; q_g = +(s/V) w: positive
    series, _ = record(4.0, 20.0, 4.0, 2.2, 3)
    for a, b, sign in (("v", "r", -1.0), ("w", "q", 1.0)):
        f, pab = csd(series[a], series[b], fs=1.0 / DT, nperseg=4096, noverlap=2048)
        _, paa = welch(series[a], fs=1.0 / DT, nperseg=4096, noverlap=2048)
        band = (f > 0.01) & (f < 0.05)
        expected = sign * (2 * math.pi * f[band] / 4.0) * paa[band]
        assert np.sum(pab.imag[band]) / np.sum(expected) == pytest.approx(1.0, abs=0.1)
        assert abs(np.sum(pab.real[band])) < 0.2 * abs(np.sum(pab.imag[band]))


def test_the_gust_velocities_are_the_same_with_the_rotational_rates_on_or_off():
    on = DrydenTurbulence(4.0, 30.0, [7, 0], rotational=True)
    off = DrydenTurbulence(4.0, 30.0, [7, 0], rotational=False)
    times = [0.013 * k for k in range(0, 40000, 3)]
    assert all(on.velocity_ned(t, 20.0) == off.velocity_ned(t, 20.0) == on.velocity_rotation_ned(t, 20.0)[:3]
               for t in times)
    assert off.velocity_rotation_ned(5.0, 20.0)[3:] == (0.0, 0.0, 0.0)
    assert any(x != 0.0 for x in on.velocity_rotation_ned(5.0, 20.0)[3:])
