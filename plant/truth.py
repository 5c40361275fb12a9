"""What sensor models may see of the plant (docs/architecture.md, "The plant's truth")."""
from __future__ import annotations

from dataclasses import dataclass

from plant.dynamics.kinematics import euler_from_rotation


@dataclass(frozen=True)
class Truth:
    t_s: float
    position_ned_m: tuple[float, float, float]          # of the centre of volume
    velocity_ned_mps: tuple[float, float, float]
    roll_rad: float                                      # ZYX Euler angles
    pitch_rad: float
    yaw_rad: float
    velocity_body_mps: tuple[float, float, float]        # (u, v, w)
    rates_body_rps: tuple[float, float, float]           # (p, q, r)
    specific_force_gondola_mps2: tuple[float, float, float]   # body axes; (0, 0, -9.81) at rest level
    air_velocity_gondola_body_mps: tuple[float, float, float]  # the air relative to the gondola
    wind_ned_mps: tuple[float, float, float]             # at the airship
    wind_ground_ned_mps: tuple[float, float, float]      # at the ground station's vane
    tether_tension_n: float                              # 0 when slack
    on_ground: bool
    # extras (not in the contract's table, added for convenience)
    heading_deg: float = 0.0                             # yaw in degrees, [0, 360)
    thrust_n: tuple[float, float] = (0.0, 0.0)           # motor 1 (port), motor 2 (starboard)
    quaternion: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)   # body -> NED


def build_truth(values: dict) -> Truth:
    """A Truth from every field's value, in the fields' order, without the frozen dataclass's
    per-field __init__ (8x faster; the same object: equal, hashable, immutable through its
    attributes). For the hot paths: the plant's truth() and the bench's interpolation."""
    t = _new(Truth)
    t.__dict__.update(values)
    return t


_new = object.__new__


def make_measures(derivative_with_extras, gondola_distance_m: float, gravity_mps2: float,
                  rotational_wind: bool = False):
    """measures(s, t1, t2, wind) -> the numbers of the truth at state s (flat, for specialise):
    the 13 of the state derivative, the tether tension, the specific force and the air velocity
    at the gondola (body axes), roll, pitch, yaw, and the gondola's depth below the ground plane.
    `wind`: at the airship, NED; with `rotational_wind` followed by the air's angular velocity
    (which the derivative reads; the air at the gondola is the wind at the COV: the gust gradients
    are along the hull and across it, not down to the gondola)."""
    rc, g = gondola_distance_m, gravity_mps2
    rotational = bool(rotational_wind)

    def measures(s, t1, t2, wind):
        if rotational:
            wn, we, wd, gn, ge, gd = wind
        else:
            wn, we, wd = wind
            gn, ge, gd = 0.0, 0.0, 0.0
        xd, yd, zd, q0d, q1d, q2d, q3d, ud, vd, wd_, pd, qd, rd, tension, normal, \
            r11, r12, r13, r21, r22, r23, gx, gy, gz = derivative_with_extras(s, t1, t2, wn, we, wd, gn, ge, gd)
        x, y, z, q0, q1, q2, q3, u, v, w, p, q, r = s
        # (gx, gy, gz) = R^T e_z, the down direction in body axes. The acceleration of the gondola
        # point (0, 0, rc): v_dot + w x v + w_dot x r + w x (w x r); w_dot x r and w x r have z = 0
        wxr_x = q * rc
        wxr_y = -p * rc
        fx = ud + (q * w - r * v) + qd * rc + (q * 0.0 - r * wxr_y) - g * gx
        fy = vd + (r * u - p * w) + -pd * rc + (r * wxr_x - p * 0.0) - g * gy
        fz = wd_ + (p * v - q * u) + 0.0 + (p * wxr_y - q * wxr_x) - g * gz
        # the air at the gondola: the wind in body axes, R^T w, less the point's velocity
        ax = r11 * wn + r21 * we + gx * wd - (u + wxr_x)
        ay = r12 * wn + r22 * we + gy * wd - (v + wxr_y)
        az = r13 * wn + r23 * we + gz * wd - (w + 0.0)
        roll, pitch, yaw = euler_from_rotation(r11, r21, gx, gy, gz)
        return (xd, yd, zd, q0d, q1d, q2d, q3d, ud, vd, wd_, pd, qd, rd, tension,
                fx, fy, fz, ax, ay, az, roll, pitch, yaw, z + gz * rc)

    return measures
