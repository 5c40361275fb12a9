"""The classical fixed-step Runge-Kutta method (RK4), for the plant's 13 states in plain floats.

Inputs (thrust, wind) are evaluated by the caller at the stage times: the wind at t, t + h/2 and
t + h (it is a function of time, so the result does not depend on how often anyone asks).

`make_rk4_step(f, h)` is one step written out on the 13 states as locals, then specialised
(plant/dynamics/specialise.py): the derivative `f` (a plain closure such as
equations.derivative_closure) is inlined at each of the four stages, so a step is one function
with no calls to our code, no lists and no tuples between the stages.
"""
from __future__ import annotations

from plant.dynamics.specialise import specialise


def make_rk4_step(f, h: float, rotational_wind: bool = False):
    """rk4_closure(f, h, rotational_wind) specialised: f inlined at its four stages."""
    return specialise(rk4_closure(f, h, rotational_wind))


def rk4_closure(f, h: float, rotational_wind: bool = False):
    """step(s, t1, t2, w0, wm, w1, k1=None) -> the state after one RK4 step of size h from state
    s, its quaternion normalised; w0, wm, w1 the wind at t, t + h/2, t + h: NED triples, or with
    `rotational_wind` sextuples (the velocity, then the air's angular velocity, NED). `k1`, if
    given, is f at (s, t1, t2, w0) (the truth has computed it). Plain Python: f is called."""
    h2 = 0.5 * h
    h6 = h / 6.0
    rotational = bool(rotational_wind)

    def rk4_step(s, t1, t2, w0, wm, w1, k1=None):
        x, y, z, q0, q1, q2, q3, u, v, w, p, q, r = s
        if rotational:
            w0x, w0y, w0z, g0n, g0e, g0d = w0
            wmx, wmy, wmz, gmn, gme, gmd = wm
            w1x, w1y, w1z, g1n, g1e, g1d = w1
        else:
            w0x, w0y, w0z = w0
            wmx, wmy, wmz = wm
            w1x, w1y, w1z = w1
            g0n, g0e, g0d, gmn, gme, gmd, g1n, g1e, g1d = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        if k1 is None:
            a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, a12 = f(s, t1, t2, w0x, w0y, w0z, g0n, g0e, g0d)
        else:
            a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, a12 = k1
        b0, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11, b12 = f(
            (x + h2 * a0, y + h2 * a1, z + h2 * a2, q0 + h2 * a3, q1 + h2 * a4, q2 + h2 * a5,
             q3 + h2 * a6, u + h2 * a7, v + h2 * a8, w + h2 * a9, p + h2 * a10, q + h2 * a11,
             r + h2 * a12), t1, t2, wmx, wmy, wmz, gmn, gme, gmd)
        c0, c1, c2, c3, c4, c5, c6, c7, c8, c9, c10, c11, c12 = f(
            (x + h2 * b0, y + h2 * b1, z + h2 * b2, q0 + h2 * b3, q1 + h2 * b4, q2 + h2 * b5,
             q3 + h2 * b6, u + h2 * b7, v + h2 * b8, w + h2 * b9, p + h2 * b10, q + h2 * b11,
             r + h2 * b12), t1, t2, wmx, wmy, wmz, gmn, gme, gmd)
        d0, d1, d2, d3, d4, d5, d6, d7, d8, d9, d10, d11, d12 = f(
            (x + h * c0, y + h * c1, z + h * c2, q0 + h * c3, q1 + h * c4, q2 + h * c5,
             q3 + h * c6, u + h * c7, v + h * c8, w + h * c9, p + h * c10, q + h * c11,
             r + h * c12), t1, t2, w1x, w1y, w1z, g1n, g1e, g1d)
        # s + h/6 (k1 + 2 (k2 + k3) + k4)
        q0 = q0 + h6 * (a3 + 2.0 * (b3 + c3) + d3)
        q1 = q1 + h6 * (a4 + 2.0 * (b4 + c4) + d4)
        q2 = q2 + h6 * (a5 + 2.0 * (b5 + c5) + d5)
        q3 = q3 + h6 * (a6 + 2.0 * (b6 + c6) + d6)
        # the attitude back on the unit sphere (RK4 drifts off it by O(h^5) a step)
        n = (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3) ** -0.5
        return (x + h6 * (a0 + 2.0 * (b0 + c0) + d0), y + h6 * (a1 + 2.0 * (b1 + c1) + d1),
                z + h6 * (a2 + 2.0 * (b2 + c2) + d2), q0 * n, q1 * n, q2 * n, q3 * n,
                u + h6 * (a7 + 2.0 * (b7 + c7) + d7), v + h6 * (a8 + 2.0 * (b8 + c8) + d8),
                w + h6 * (a9 + 2.0 * (b9 + c9) + d9), p + h6 * (a10 + 2.0 * (b10 + c10) + d10),
                q + h6 * (a11 + 2.0 * (b11 + c11) + d11), r + h6 * (a12 + 2.0 * (b12 + c12) + d12))

    return rk4_step
