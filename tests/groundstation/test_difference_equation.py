"""The six controllers' difference equations: exact against scipy.signal.lfilter, limited
output, anti-windup from feeding back the limited value, reset."""
import re

import numpy as np
import pytest
from hypothesis import given, strategies as st
from scipy import signal

from groundstation.control.difference_equation import DifferenceEquation, LimitedDifferenceEquation
from groundstation.control.heading import HEADING_DESIGNS, HeadingController
from groundstation.control.position import POSITION_DESIGNS, PositionController

EQUATIONS = {d.name: (d.equation, -1.8, 1.8) for d in HEADING_DESIGNS}
EQUATIONS.update({d.name: (d.equation, -1.47, 2.1) for d in POSITION_DESIGNS})


@pytest.mark.parametrize("name", sorted(EQUATIONS))
def test_difference_equation_matches_lfilter_on_random_inputs_inside_the_limits(name):
    equation, lower, upper = EQUATIONS[name]
    rng = np.random.default_rng(20090601)
    errors = rng.standard_normal(400)
    b, a = equation.lfilter_ba()
    # scale the input so that the unlimited output peaks at 90 % of the tighter limit
    peak = np.max(np.abs(signal.lfilter(b, a, errors)))
    errors *= 0.9 * min(-lower, upper) / peak
    expected = signal.lfilter(b, a, errors)
    runner = LimitedDifferenceEquation(equation, lower, upper)
    got = np.array([runner.step(e) for e in errors])
    # both are exact double arithmetic of the same recursion in a different order: 1e-12 is
    # a few hundred ulps at |u| ~ 1, far below any printed coefficient's digit
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)
    assert not runner.saturated


# REFERENCE.md section 6, copied verbatim (one line per controller); the designs must be these
PRINTED = {
    "eq 5.11": "u1(k) = 0.796 u1(k-1) + 0.025 (e(k) - 0.704 e(k-1))",
    "eq 5.13": "u1(k) = u1(k-1) + 0.27679 (e(k) - 1.97 e(k-1) + 1.25 e(k-2) - 0.261 e(k-3))",
    "eq 5.24": "u2(k) = 1.29 u2(k-1) - 0.29 u2(k-2) + 1.1623 (e(k) - 1.75 e(k-1) + 0.972 e(k-2))",
    "eq 5.25": "u2(k) = 1.287 u2(k-1) - 0.287 u2(k-2) + 2.10 (e(k) - 1.86 e(k-1) + 0.979 e(k-2))",
    "eq 5.26": "u2(k) = 1.285 u2(k-1) - 0.285 u2(k-2) + 3.412 (e(k) - 1.91 e(k-1) + 0.983 e(k-2))",
    "eq 5.27": "u2(k) = 1.30 u2(k-1) - 0.30 u2(k-2) + 3.712 (e(k) - 1.91 e(k-1) + 0.979 e(k-2))",
}
DESIGNS = {d.name.split(" (")[0]: d for d in HEADING_DESIGNS + POSITION_DESIGNS}


def _printed_coefficients(text):
    """(a1, a2, ...), (b0, b1, ...), gain from 'u(k) = a1 u(k-1) ... + g (e(k) + b1 e(k-1) ...)'."""
    lhs, rhs = text.split(" = ")
    u = lhs.split("(")[0]
    outputs, errors = rhs.split(" (e(k)")
    outputs, gain = outputs.rsplit(" + ", 1)
    output_coeffs = {}
    for coeff, lag in re.findall(r"([-+]?\s*[\d.]*)\s*" + re.escape(u) + r"\(k-(\d)\)",
                                 outputs):
        coeff = coeff.replace(" ", "")
        output_coeffs[int(lag)] = float(coeff + "1" if coeff in ("", "+", "-") else coeff)
    error_coeffs = {0: 1.0}
    for sign, coeff, lag in re.findall(r"([-+])\s*([\d.]+)\s*e\(k-(\d)\)", errors):
        error_coeffs[int(lag)] = float(sign + coeff)
    return (tuple(output_coeffs[k] for k in sorted(output_coeffs)),
            tuple(error_coeffs[k] for k in sorted(error_coeffs)), float(gain))


def test_the_printed_equation_parser_reads_what_it_is_given():
    # the parser below is what checks the designs, so check it on a made-up line first
    assert _printed_coefficients("u(k) = u(k-1) - 0.5 u(k-2) + 2 (e(k) + 0.1 e(k-1) - 3 e(k-2))") \
        == ((1.0, -0.5), (1.0, 0.1, -3.0), 2.0)


def test_there_are_the_six_designs_of_reference_section_6():
    assert sorted(DESIGNS) == sorted(PRINTED)


@pytest.mark.parametrize("eq", sorted(PRINTED))
def test_each_design_has_reference_section_6s_printed_coefficients(eq):
    # exact: the same decimal literals give the same doubles
    output_coeffs, error_coeffs, gain = _printed_coefficients(PRINTED[eq])
    equation = DESIGNS[eq].equation
    assert equation.output_coeffs == output_coeffs
    assert equation.error_coeffs == error_coeffs
    assert equation.gain == gain


@pytest.mark.parametrize("eq", sorted(PRINTED))
def test_lfilter_ba_states_the_printed_equation(eq):
    # lfilter's b = gain x (b0, b1, ...), a = (1, -a1, -a2, ...): the same recursion as printed
    output_coeffs, error_coeffs, gain = _printed_coefficients(PRINTED[eq])
    b, a = DESIGNS[eq].equation.lfilter_ba()
    assert b == pytest.approx([gain * c for c in error_coeffs], rel=0, abs=1e-15)
    assert a == pytest.approx([1.0] + [-c for c in output_coeffs], rel=0, abs=1e-15)


@pytest.mark.parametrize("name", sorted(EQUATIONS))
@given(errors=st.lists(st.floats(-500, 500), min_size=1, max_size=60))
def test_output_never_leaves_the_limits(name, errors):
    equation, lower, upper = EQUATIONS[name]
    runner = LimitedDifferenceEquation(equation, lower, upper)
    for e in errors:
        u = runner.step(e)
        assert lower <= u <= upper


@pytest.mark.parametrize("design", [d for d in HEADING_DESIGNS if d.equation.output_coeffs == (1.0,)]
                         + list(POSITION_DESIGNS), ids=lambda d: d.name)
def test_feeding_back_the_limited_output_prevents_windup(design):
    # 60 samples of a large error drive an integrating controller into its limit; then the error
    # reverses. Feeding back the limited u (the thesis's anti-windup) leaves the limit at once;
    # clipping an unlimited filter's output (windup) stays stuck at the limit for many samples.
    lower, upper = (-1.8, 1.8) if design in HEADING_DESIGNS else (-1.47, 2.1)
    errors = np.concatenate([np.full(60, 50.0), np.full(60, -5.0)])
    runner = LimitedDifferenceEquation(design.equation, lower, upper)
    limited = np.array([runner.step(e) for e in errors])
    b, a = design.equation.lfilter_ba()
    wound_up = np.clip(signal.lfilter(b, a, errors), lower, upper)
    assert np.all(limited[40:60] == upper) and np.all(wound_up[40:60] == upper)
    assert samples_at_limit(limited[60:], upper) <= 2
    assert samples_at_limit(wound_up[60:], upper) >= 10


def samples_at_limit(u, upper):
    """How many samples u stays at the upper limit from its start (len(u) if it never leaves)."""
    below = np.nonzero(u < upper)[0]
    return int(below[0]) if len(below) else len(u)


def test_reset_returns_to_the_switch_on_state():
    rng = np.random.default_rng(7)
    errors = rng.standard_normal(30) * 5
    fresh = HeadingController(HEADING_DESIGNS[1])
    first = [fresh.step(e, 0.0) for e in errors]
    fresh.reset()
    assert fresh.last_error_deg is None and fresh.last_output_nm == 0.0
    again = [fresh.step(e, 0.0) for e in errors]
    assert again == first
    position = PositionController(5.0)
    first = [position.step(e) for e in errors / 10]
    position.reset()
    assert [position.step(e) for e in errors / 10] == first


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), "3"])
def test_non_finite_error_is_refused_naming_the_input(bad):
    runner = LimitedDifferenceEquation(POSITION_DESIGNS[0].equation, -1.0, 1.0)
    with pytest.raises(ValueError, match="error"):
        runner.step(bad)


def test_limits_must_bracket_zero():
    with pytest.raises(ValueError, match="limits"):
        LimitedDifferenceEquation(POSITION_DESIGNS[0].equation, 0.5, 1.0)


def test_coefficients_must_be_numbers():
    with pytest.raises(TypeError, match="output_coeffs"):
        DifferenceEquation(output_coeffs=(1.0, "x"), error_coeffs=(1.0,), gain=1.0)
