"""Added-mass coupling, eq 2.15 (second term, tau_M), on the velocity relative to the air.

The first term of eq 2.15 (M_A times the acceleration) is moved to the left of eq 2.1. That
acceleration is the air-relative one: for a wind constant in inertial axes, d(v_r)/dt = v_dot +
omega x w_b (w_b the wind in body axes), so -M_A [omega x w_b; 0] appears on the right. Without it a
spinning airship in steady wind would feel a force that it does not feel in still air (Galilean
invariance, tested). The air's own acceleration (gusts) is neglected, as in the thesis.
"""
from __future__ import annotations


def make_added_mass_coupling(a11, a22, a33, a44, a55, a66, a26, a35):
    """(coupling, coupling_in_wind): tau_M of eq 2.15 on a velocity (u, v, w) and the rates; and
    the same on the air-relative velocity with the frame term of a steady wind w_b (body axes)."""
    def added_mass_coupling(ur, vr, wr, p, q, r):
        # a = M11 v_r + M12 w,  b = M21 v_r + M22 w  (eq 2.14, 2.28 block structure)
        ax = a11 * ur
        ay = a22 * vr + a26 * r
        az = a33 * wr + a35 * q
        bx = a44 * p
        by = a55 * q + a35 * wr
        bz = a66 * r + a26 * vr
        # tau_M = -[w x a; v_r x a + w x b]
        return (-(q * az - r * ay), -(r * ax - p * az), -(p * ay - q * ax),
                -(vr * az - wr * ay + q * bz - r * by), -(wr * ax - ur * az + r * bx - p * bz),
                -(ur * ay - vr * ax + p * by - q * bx))

    def added_mass_coupling_in_wind(ur, vr, wr, p, q, r, wbx, wby, wbz):
        fx, fy, fz, mx, my, mz = added_mass_coupling(ur, vr, wr, p, q, r)
        # -M_A [w x w_b; 0]: the frame term of a steady wind
        cx = q * wbz - r * wby
        cy = r * wbx - p * wbz
        cz = p * wby - q * wbx
        return (fx - a11 * cx, fy - a22 * cy, fz - a33 * cz,
                mx, my - a35 * cz, mz - a26 * cy)

    return added_mass_coupling, added_mass_coupling_in_wind
