"""Axial drag, side force and opposing lift on the hull, eq 2.53-2.64.

Each is q0 S_H C along a body axis (S_H = V_H^(2/3), eq 2.57). The thesis's angles are taken in
forms that are continuous everywhere and equal to it where it is defined:
- C_D(alpha) of eq 2.53-2.54 with alpha = atan(|w_r| / |u_r|) (eq 2.55), and the drag q0 C_D S_H
  along -u_r/V (= -1 in forward flight): it opposes the axial motion in both directions and goes
  to zero with u_r instead of jumping;
- C_Y = 1.2 sin(beta) with sin(beta) = v_r / V (eq 2.58, 2.60; equal to sin(atan(v/u)) when w = 0);
- C_L = sin(alpha_l) with sin(alpha_l) = w_r / V (eq 2.61-2.63: the printed alpha_l = atan(v / w)
  would make a vertical force out of sideways motion and is singular at w = 0; the text says the
  force opposes vertical motion).
"""
from __future__ import annotations

import math

_COS30_SQUARED = 0.75


def make_drag(air_density: float, surface_m2: float, cd0: float, cd_high: float,
              side_slope: float, lift_slope: float):
    h = 0.5 * air_density * surface_m2
    hs, hl = -h * side_slope, -h * lift_slope
    sqrt = math.sqrt

    def drag(ur, vr, wr, speed):
        """(Fx, Fy, Fz) for the air-relative velocity; `speed` = |v_r|."""
        if speed == 0.0:
            return 0.0, 0.0, 0.0
        uu = ur * ur
        uw2 = uu + wr * wr
        cos2 = uu / uw2 if uw2 > 0.0 else 1.0        # cos^2 alpha
        if cos2 >= _COS30_SQUARED:                    # alpha <= 30 deg
            c2 = 2.0 * cos2 - 1.0                     # cos 2 alpha
            cd = cd0 / (c2 * c2)                      # eq 2.53
        else:
            cd = cd_high * sqrt(cos2)                 # eq 2.54
        # q0 S_H C along each axis, q0 S_H / V = (rho/2) S_H V: eq 2.56, 2.59, 2.61
        return -h * speed * cd * ur, hs * speed * vr, hl * speed * wr

    return drag
