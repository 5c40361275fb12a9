"""The propellers in the air flow (not in the thesis: eq 2.12 takes the thrust as commanded).

Each propeller sits at (0, -+a, h) in body axes (motor 1 port, a = 0.6 m, h = 0.65 m below the
COV, eq 2.12) and meets the air at its own axial speed u_a = u_r + h q - y r (y = -a for motor 1),
p, q, r relative to the air. Two effects, both along the thrust line:
- a spinning propeller's thrust falls with the inflow: for a fixed pitch at a given speed the
  thrust falls about linearly with the advance ratio, to zero at u_0, so T = T_c (1 - u_a / u_0)
  forward and the reverse one's grows alike, dT = -|T_c| u_a / u_0 for either sign (T_c the
  thrust as commanded; u_0 the zero-thrust speed at full thrust, an estimate, used at every
  thrust: the propeller's speed falls with the thrust, so this overstates the effect at low
  thrust);
- a stopped or windmilling propeller is a drag (rho/2) C_D A u_a |u_a| on its disc A (C_D an
  estimate); it is kept whatever the thrust (the spinning propeller's own drag is in its T_c).
The forces, their yaw moment -y F and pitch moment h F, add to eq 2.12's.
"""
from __future__ import annotations


def make_propellers(air_density: float, disc_m2: float, stopped_drag: float, zero_thrust_mps: float,
                    pitch_arm_m: float, yaw_arm_m: float):
    h, a = pitch_arm_m, yaw_arm_m
    c = 0.5 * air_density * stopped_drag * disc_m2
    k = 1.0 / zero_thrust_mps

    def propellers(t1, t2, ur, qr, rr):
        """(X, pitch moment M, yaw moment N) of the two propellers' inflow and drag."""
        b = ur + h * qr
        u1 = b + a * rr                             # motor 1, port (y = -a)
        u2 = b - a * rr                             # motor 2, starboard
        f1 = -(k * (t1 if t1 >= 0.0 else -t1) + c * (u1 if u1 >= 0.0 else -u1)) * u1
        f2 = -(k * (t2 if t2 >= 0.0 else -t2) + c * (u2 if u2 >= 0.0 else -u2)) * u2
        s = f1 + f2
        return s, h * s, a * (f1 - f2)

    return propellers
