"""plant/dynamics/specialise.py: a closure specialised gives the plain closure's floats to the bit,
without the calls; what it cannot keep exact it refuses."""
import math
import struct

import numpy as np
import pytest

from plant import AeroSwitches, AirshipParams, PlantParams, TetherParams
from plant.dynamics.equations import derivative_closure
from plant.dynamics.specialise import SpecialiseError, specialise, specialised_source
from plant.integrator import make_rk4_step, rk4_closure


def bits(values):
    return b"".join(struct.pack("<d", v) for v in values)


def random_states(n, seed=3):
    rng = np.random.default_rng(seed)
    for i in range(n):
        s = rng.normal(0.0, 1.0, 13) * [12, 12, 12, 1, 1, 1, 1, 3, 3, 3, 1, 1, 1]
        s[2] -= 20.0
        if i % 5 == 0:
            s[7:13] = 0.0                       # at rest: the signed zeros of the terms matter
        yield s.tolist(), rng.normal(0.0, 2.0, 5).tolist()


VARIANTS = [
    PlantParams(),
    PlantParams(AirshipParams(added_mass_velocity="air", yaw_damping_nm_s_per_rad=15.0),
                TetherParams(model="thesis")),
    PlantParams(AirshipParams(ground_contact=False, aero=AeroSwitches(fins=False, side_force=False)),
                TetherParams(model="none")),
]


@pytest.mark.parametrize("params", VARIANTS)
def test_specialised_derivative_gives_the_closures_floats_to_the_bit(params):
    # the plain closure (every term a call) is the reference; -0.0 and 0.0 must agree too
    plain = derivative_closure(params)
    fast = specialise(plain)
    for s, (t1, t2, wx, wy, wz) in random_states(300):
        a, b = {}, {}
        assert bits(fast(s, t1, t2, wx, wy, wz, aux=a)) == bits(plain(s, t1, t2, wx, wy, wz, aux=b))
        assert bits([a["tether_tension_n"], a["ground_normal_n"], *a["accel_body"]]) == \
            bits([b["tether_tension_n"], b["ground_normal_n"], *b["accel_body"]])


def test_specialised_rk4_step_gives_the_plain_steps_floats_to_the_bit():
    # make_rk4_step's function run as plain Python (the derivative a call at each stage) and
    # specialised (inlined four times) over 500 steps of a tumbling airship in wind
    plain_f = derivative_closure(PlantParams())
    fast = make_rk4_step(plain_f, 0.02)
    plain = rk4_closure(plain_f, 0.02)
    s = (1.0, 2.0, -19.0, 0.9, 0.1, -0.2, 0.3, 2.0, -1.0, 0.5, 0.3, -0.2, 0.4)
    q = s
    w0, wm, w1 = (-3.0, 1.0, 0.2), (-3.1, 1.1, 0.1), (-3.2, 1.0, 0.0)
    for k in range(500):
        k1 = plain_f(s, 1.0, -0.5, *w0) if k % 3 == 0 else None
        s = plain(s, 1.0, -0.5, w0, wm, w1, k1)
        q = fast(q, 1.0, -0.5, w0, wm, w1, k1)
        assert bits(s) == bits(q)


def test_specialised_code_calls_no_term_function_and_has_no_switched_off_term():
    src = specialised_source(derivative_closure(VARIANTS[2]))
    for name in ("rigid_body(", "fins(", "added_mass_coupling(", "tether(", "ground(", "rotation_matrix("):
        assert name not in src
    assert "fins_" not in src and "atan2" not in src          # fins off: no fin term at all
    assert "tether_eta" not in src and "ground_depth" not in src
    assert "sqrt(" in src                                       # builtins stay calls


def test_equal_closures_share_one_compiled_function_and_signed_zero_constants_do_not():
    a = specialise(derivative_closure(PlantParams()))
    b = specialise(derivative_closure(PlantParams()))
    assert a is b

    def make(c):
        def f(x):
            return x + c
        return f

    plus_zero, minus_zero = specialise(make(0.0)), specialise(make(-0.0))
    assert plus_zero is not minus_zero
    assert math.copysign(1.0, plus_zero(-0.0)) == 1.0 and math.copysign(1.0, minus_zero(-0.0)) == -1.0


def inner(x, y):
    if x > 1.0:
        return x * y, 1.0
    d = y - x
    if d < 0.0:
        return -d, 2.0
    return d * d, 3.0


def test_early_returns_are_inlined_as_if_else():
    def outer(x, y):
        a, b = inner(x, y + 1.0)
        c, e = inner(y, x)
        return a + c, b + e

    fast = specialise(outer)
    for x in (-2.0, 0.5, 1.5, 3.0):
        for y in (-1.0, 0.0, 0.7, 2.5):
            assert fast(x, y) == outer(x, y)
    assert "inner(" not in specialised_source(outer)


def test_unsupported_code_is_refused():
    import numpy
    k = numpy.float64(2.0)          # numpy scalars differ from floats (e.g. in division by zero)

    def numpy_constant(x):
        return k * x

    def loop(x):
        for _ in range(3):
            x = x * 2.0
        return x

    def call_in_expression(x):
        return inner(x, x)[0] + 1.0

    for f in (numpy_constant, loop, call_in_expression):
        with pytest.raises(SpecialiseError):
            specialise(f)


def test_a_temporary_that_may_raise_stays_where_it_is_evaluated_always():
    # folding 1/x into the arm of the conditional would skip the ZeroDivisionError at x = 0
    def g(x):
        a = 1.0 / x
        return a if x > 0.0 else 0.0

    fast = specialise(g)
    assert fast(4.0) == 0.25 and fast(-2.0) == 0.0
    with pytest.raises(ZeroDivisionError):
        fast(0.0)
    assert "a = 1.0 / x" in specialised_source(g)
