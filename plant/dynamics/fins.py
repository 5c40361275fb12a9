"""The four fins, eq 2.41-2.52.

Each fin's normal force comes from its angle of attack alpha, from the fin's own normal air velocity
v_n of eq 2.45-2.48 (the fins at r_fc from the axis and r_fv aft, so the body's rotation moves them
through the air: v_n has r_fc p and r_fv r or r_fv q in it) and the axial flow u_r. Eq 2.44 is
linear in alpha, F = q0 S_F C_N_alpha alpha with C_N_alpha = Delta C_p_alpha 180/pi = 2.86 /rad,
which it keeps up to 90 deg. Here (docs/plant.md deviation 5) a fin's normal force is that of a
low-aspect-ratio wing, a potential term and a cross-flow term:

    C_N = C_N_alpha sin(alpha) cos(alpha) + C_N_90 sin^2(alpha)

on the fin's own dynamic pressure q_f = rho/2 (u_r^2 + v_n^2), with sin(alpha) = v_n / V_f,
cos(alpha) = |u_r| / V_f:

    F = (rho/2) S_F (C_N_alpha |u_r| v_n + C_N_90 |v_n| v_n).

For small alpha it is eq 2.44 (q0 S_F C_N_alpha alpha to first order); broadside (a spin in still
air, u_r = 0) it is a flat plate's drag, C_N_90 = 1.2, not eq 2.44's 2.86 pi/2 = 4.5. It is defined
for every u_r (no division, no atan), the force opposes the fin's motion in reversed flow too, and it
goes to zero with v_n. p, q, r are the body's rates relative to the air (Dryden's rotational gusts).
The moments (eq 2.49-2.51) take the arms of fins aft of the COV: M_y = r_fv F_z, M_z = -r_fv F_y
(eq 2.50-2.51 print F_y and F_z the other way round).
"""
from __future__ import annotations


def make_fins(air_density: float, fin_area_m2: float, lift_slope_per_rad: float, normal_90: float,
              r_fc: float, r_fv: float):
    ka = 0.5 * air_density * fin_area_m2 * lift_slope_per_rad
    kb = 0.5 * air_density * fin_area_m2 * normal_90

    def fins(ur, vr, wr, p, q, r):
        """(Fy, Fz, Mx, My, Mz) of the four fins."""
        au = ka * (ur if ur >= 0.0 else -ur)
        a = r_fc * p
        vzp = -vr + a + r_fv * r                    # eq 2.45: lower vertical fin
        vzn = -vr - a + r_fv * r                    # eq 2.46: upper vertical fin
        vyp = -wr - a - r_fv * q                    # eq 2.47: starboard horizontal fin
        vyn = -wr + a - r_fv * q                    # eq 2.48: port horizontal fin
        fzp = (au + kb * (vzp if vzp >= 0.0 else -vzp)) * vzp
        fzn = (au + kb * (vzn if vzn >= 0.0 else -vzn)) * vzn
        fyp = (au + kb * (vyp if vyp >= 0.0 else -vyp)) * vyp
        fyn = (au + kb * (vyn if vyn >= 0.0 else -vyn)) * vyn
        fy = fzp + fzn                              # eq 2.42
        fz = fyp + fyn                              # eq 2.43
        mx = r_fc * (fyp - fzp - fyn + fzn)         # eq 2.49
        return fy, fz, mx, r_fv * fz, -r_fv * fy    # eq 2.50-2.51 (arms aft)

    return fins
