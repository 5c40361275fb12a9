"""Viscous cross-flow on the hull, eq 2.29-2.40.

F_NV = q0 (c_lift sin 2gamma + c_cross sin^2 gamma) (eq 2.35), gamma the angle between the hull's
axis and the air-relative velocity (eq 2.31), acting against the cross flow (v_r, w_r) and aft of the
centre of volume, so that it turns the nose into the relative wind (eq 2.36, 2.39; see
docs/plant.md for the printed signs). With sin gamma = n/V and cos gamma = u_r/V
(n = sqrt(v_r^2 + w_r^2)) the force is (rho/2)(2 c_lift |u_r| + c_cross n) times (v_r, w_r): no
division, so u = 0 and v = w = 0 are not singular. |sin 2gamma| replaces sin 2gamma so that in
reversed flow (u_r < 0) the term still opposes the cross flow instead of feeding energy in.
"""
from __future__ import annotations


def make_hull_viscous(air_density: float, c_lift: float, c_cross: float, m_lift: float, m_cross: float):
    h = 0.5 * air_density
    fl, fc, ml, mc = h * 2.0 * c_lift, h * c_cross, h * 2.0 * m_lift, h * m_cross

    def hull_viscous(ur, vr, wr, n):
        """(Fy, Fz, My, Mz) for air-relative body velocity (ur, vr, wr), n = |(vr, wr)|."""
        au = ur if ur >= 0.0 else -ur
        kf = fl * au + fc * n                       # (rho/2)(2 c_lift |u_r| + c_cross n)
        km = ml * au + mc * n
        return -kf * vr, -kf * wr, -km * wr, km * vr

    return hull_viscous
