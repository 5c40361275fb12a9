"""The thesis's aerodynamics divide by u and take atan(v/u): at hover (u = 0) and with no cross
flow (v = w = 0) they are singular. Ours are finite and continuous there."""
import math

import pytest
from hypothesis import given, strategies as st

from plant import AirshipParams, PlantParams
from plant.dynamics.drag import make_drag
from plant.dynamics.equations import make_derivative
from plant.dynamics.fins import make_fins
from plant.dynamics.hull_rotation import make_hull_rotation
from plant.dynamics.hull_viscous import make_hull_viscous
from plant.dynamics.propellers import make_propellers
from plant.parameters import derive

P = PlantParams()
F = make_derivative(P)
D = derive(P.airship)
FINS = make_fins(1.225, 0.32, D.fin_force_per_rad_m2 / 0.32, 1.2, 0.8, 3.75)
HULL_ROTATION = make_hull_rotation(1.225, 0.62, 1.2, *D.hull_rotation_nodes)
PROPELLERS = make_propellers(1.225, D.propeller_disc_m2, 0.1, 12.0, 0.65, 0.6)
HULL = make_hull_viscous(1.225, *D.hull_viscous)
DRAG = make_drag(1.225, D.surface_area_m2, 0.05, 0.23, 1.2, 1.0)


def state(u=0.0, v=0.0, w=0.0, p=0.0, q=0.0, r=0.0):
    return (0.0, 0.0, -20.05, 1.0, 0.0, 0.0, 0.0, u, v, w, p, q, r)


def test_hover_in_still_air_gives_a_finite_derivative_and_no_aerodynamic_force():
    ds = F(state(), 0.0, 0.0, 0.0, 0.0, 0.0)
    assert all(math.isfinite(x) for x in ds)
    assert FINS(0.0, 0.0, 0.0, 0.0, 0.0, 0.0) == (0.0, 0.0, 0.0, 0.0, 0.0)
    assert DRAG(0.0, 0.0, 0.0, 0.0) == (0.0, 0.0, 0.0)
    assert HULL(0.0, 0.0, 0.0, 0.0) == (-0.0, -0.0, -0.0, 0.0)
    assert HULL_ROTATION(0.0, 0.0, 0.0, 0.0) == (0.0, 0.0, 0.0, 0.0)
    assert PROPELLERS(0.0, 0.0, 0.0, 0.0, 0.0) == (0.0, 0.0, 0.0)


def test_pure_axial_flow_has_no_cross_forces():
    # v = w = 0: the direction (v, w)/sqrt(v^2 + w^2) of eq 2.36 is 0/0 in the thesis
    fy, fz, my, mz = HULL(3.0, 0.0, 0.0, 0.0)
    assert (fy, fz, my, mz) == (0.0, 0.0, 0.0, 0.0)
    assert DRAG(3.0, 0.0, 0.0, 3.0)[1:] == (0.0, 0.0)
    assert FINS(3.0, 0.0, 0.0, 0.0, 0.0, 0.0) == (0.0, 0.0, 0.0, 0.0, 0.0)
    assert HULL_ROTATION(0.0, 0.0, 0.0, 0.0) == (0.0, 0.0, 0.0, 0.0)     # it needs a rotation


finite = st.floats(-5.0, 5.0, allow_nan=False)


@given(v=finite, w=finite, p=st.floats(-0.5, 0.5), q=st.floats(-0.5, 0.5), r=st.floats(-0.5, 0.5))
def test_forces_are_continuous_through_u_equal_zero(v, w, p, q, r):
    # Between u = -1e-7 and +1e-7 every force changes by O(1e-7) (the thesis's atan(v/u) would
    # flip sign, a jump of ~q0 S_F 2.86 pi); 1e-5 N bounds the slope (~10 N per m/s) times 2e-7.
    eps = 1e-7
    a = F(state(-eps, v, w, p, q, r), 0.0, 0.0, 0.0, 0.0, 0.0)
    b = F(state(eps, v, w, p, q, r), 0.0, 0.0, 0.0, 0.0, 0.0)
    assert all(abs(x - y) < 1e-5 for x, y in zip(a[7:], b[7:]))


@given(u=finite, w=finite)
def test_forces_are_continuous_through_zero_cross_flow(u, w):
    eps = 1e-7
    a = F(state(u, -eps, w), 0.0, 0.0, 0.0, 0.0, 0.0)
    b = F(state(u, eps, w), 0.0, 0.0, 0.0, 0.0, 0.0)
    assert all(abs(x - y) < 1e-5 for x, y in zip(a[7:], b[7:]))


def test_aerodynamic_forces_oppose_the_motion_through_the_air():
    # Power of each dissipative term is <= 0 in steady translation, forward or backward
    for u, v, w in [(2.0, 0.5, -0.3), (-2.0, 0.5, 0.3), (0.0, 1.0, 0.0), (0.3, -2.0, 1.5), (-1.0, 0.0, 0.0)]:
        speed = math.sqrt(u * u + v * v + w * w)
        fx, fy, fz = DRAG(u, v, w, speed)
        assert fx * u + fy * v + fz * w < 0
        hy, hz, _, _ = HULL(u, v, w, math.hypot(v, w))
        assert hy * v + hz * w <= 0
        ey, ez, *_ = FINS(u, v, w, 0.0, 0.0, 0.0)
        assert ey * v + ez * w <= 0


@pytest.mark.parametrize("rates", [(0.3, 0.0, 0.0), (0.0, 0.3, 0.0), (0.0, 0.0, 0.3), (0.0, -0.2, -0.3)])
def test_fins_hull_and_propellers_damp_rotation_in_still_air(rates):
    # eq 2.49-2.51 with the arms of fins aft of the COV: each moment opposes its rate; so do the
    # hull's cross flow in rotation (a body of revolution: none in roll) and the propellers' drag
    p, q, r = rates
    _, _, mx, my, mz = FINS(0.0, 0.0, 0.0, p, q, r)
    assert mx * p + my * q + mz * r < 0
    _, _, hm, hn = HULL_ROTATION(0.0, 0.0, q, r)
    assert hm * q + hn * r < 0 if (q, r) != (0.0, 0.0) else (hm, hn) == (0.0, 0.0)
    _, pm, pn = PROPELLERS(0.0, 0.0, 0.0, q, r)
    assert pm * q + pn * r < 0 if (q, r) != (0.0, 0.0) else (pm, pn) == (0.0, 0.0)


@given(u=finite, q=st.floats(-0.5, 0.5), r=st.floats(-0.5, 0.5), t1=st.floats(-1.6, 2.1),
       t2=st.floats(-1.6, 2.1))
def test_the_rotation_and_propeller_terms_never_feed_energy_in(u, q, r, t1, t2):
    # in a pure rotation the hull's cross flow takes energy out (its power M . omega <= 0), and
    # each propeller's force opposes its own axial motion through the air, at any thrust
    _, _, hm, hn = HULL_ROTATION(0.0, 0.0, q, r)
    assert hm * q + hn * r <= 0.0
    x, m, n = PROPELLERS(t1, t2, u, q, r)
    u1, u2 = u + 0.65 * q + 0.6 * r, u + 0.65 * q - 0.6 * r
    f1 = (n / 0.6 + x) / 2.0                     # the two forces back from their sum and moment
    f2 = x - f1
    assert f1 * u1 <= 1e-12 and f2 * u2 <= 1e-12


def test_sideslip_turns_the_nose_into_the_relative_wind():
    # air from starboard (airship moving to starboard relative to the air, v > 0): the fins and
    # hull push the tail to port, the nose to starboard, i.e. a positive yaw moment
    _, _, _, _, mz = FINS(2.0, 0.5, 0.0, 0.0, 0.0, 0.0)
    assert mz > 0
    assert HULL(2.0, 0.5, 0.0, 0.5)[3] > 0
