"""Contact with the ground plane z = 0 (NED, z down), for scenarios that start on the ground.

Not in the thesis, whose simulation 1 lifts off the ground. The contact point is the gondola's
underside, r_gc below the COV. Below the plane the ground pushes up with a spring-damper
(never pulling) and resists sliding with Coulomb friction regularised below a small speed, so the
force is continuous and a fixed-step integrator can take it.
"""
from __future__ import annotations

import math


def make_ground(enabled: bool, contact_below_cov_m: float, stiffness: float, damping: float,
                friction: float, friction_speed_mps: float):
    sqrt = math.sqrt
    d = contact_below_cov_m
    vs2 = friction_speed_mps * friction_speed_mps

    def ground(z, xd, yd, zd, p, q, r11, r12, r21, r22, r31, r32, r33):
        """NED force at the contact point and the normal force, for the COV at depth z moving at
        (xd, yd, zd) NED with body rates p, q, and R (body -> NED)."""
        depth = z + r33 * d
        if not enabled or depth <= 0.0:
            return 0.0, 0.0, 0.0, 0.0
        # the contact point's NED velocity: V + R (omega x r_gc), r_gc = (0, 0, d) in body axes
        vx = xd + r11 * q * d - r12 * p * d
        vy = yd + r21 * q * d - r22 * p * d
        vz = zd + r31 * q * d - r32 * p * d
        n = stiffness * depth + damping * vz
        if n <= 0.0:
            return 0.0, 0.0, 0.0, 0.0
        s = -friction * n / sqrt(vx * vx + vy * vy + vs2)
        return s * vx, s * vy, -n, n

    return ground
