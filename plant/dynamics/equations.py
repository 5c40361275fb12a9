"""Eq 2.1 assembled: (M_rigid + M_A) V_dot = sum of the terms, and the kinematics.

State (13 floats): NED position of the COV (x, y, z), attitude quaternion body -> NED (q0..q3),
body velocity (u, v, w) (inertial, in body axes), body rates (p, q, r).
Inputs held over a step: motor thrusts t1, t2 (N), the wind at the airship in NED (m/s) and, for a
wind with rotational gusts (`rotational_wind`), the air's angular velocity in NED (rad/s; Dryden's
p_g, q_g, r_g, plant/wind/dryden.py): the fins, the hull's rotation term, the propellers and the
residual N_r then see the body's rates relative to the air's.

Everything is plain float arithmetic: numpy on 3-vectors costs microseconds a call, and this
function runs four times a step. (M_rigid + M_A)^-1 is computed once; it splits into the
longitudinal (u, w, q) and lateral (v, p, r) blocks, used as such.

`derivative_closure` is the readable form: the sum of the terms, each a call to its module's
function (rigid_body.py, fins.py, ...). `make_derivative` is the same function specialised for the
parameter set (plant/dynamics/specialise.py): the term functions inlined, the parameters
constants, the switched-off terms gone; the same floats to the bit, about twice as fast.
"""
from __future__ import annotations

import math

from plant.dynamics.added_mass import make_added_mass_coupling
from plant.dynamics.aerostatics import make_aerostatics
from plant.dynamics.control import make_control
from plant.dynamics.drag import make_drag
from plant.dynamics.fins import make_fins
from plant.dynamics.ground import make_ground
from plant.dynamics.hull_rotation import make_hull_rotation
from plant.dynamics.hull_viscous import make_hull_viscous
from plant.dynamics.kinematics import quaternion_rate, rotation_matrix
from plant.dynamics.propellers import make_propellers
from plant.dynamics.rigid_body import make_rigid_body
from plant.dynamics.specialise import specialise
from plant.dynamics.tether import make_attachment, make_tether
from plant.parameters import PlantParams, derive

N_STATE = 13
_LONG = (0, 2, 4)
_LAT = (1, 3, 5)


def make_derivative(params: PlantParams, rotational_wind: bool = False):
    """f(state, t1, t2, wx, wy, wz, gn=0, ge=0, gd=0, aux=None) -> state derivative (tuple of 13).

    (gn, ge, gd): the air's angular velocity in NED, read only if `rotational_wind`. If `aux` is a
    dict it receives the tether tension, the ground's normal force and the body accelerations (for
    the truth's specific force). derivative_closure(params, rotational_wind), specialised.
    """
    return specialise(derivative_closure(params, rotational_wind=rotational_wind))


def derivative_closure(params: PlantParams, full=None, rotational_wind: bool = False):
    """make_derivative's function before specialisation: the terms as calls (the reference).
    `full`: the derivative_with_extras(params, rotational_wind) it is built on, if already made."""
    full = full or derivative_with_extras(params, rotational_wind)

    def derivative(s, t1, t2, wx, wy, wz, gn=0.0, ge=0.0, gd=0.0, aux=None):
        xd, yd, zd, q0d, q1d, q2d, q3d, ud, vd, wd, pd, qd, rd, tension, normal, \
            r11, r12, r13, r21, r22, r23, r31, r32, r33 = full(s, t1, t2, wx, wy, wz, gn, ge, gd)
        if aux is not None:
            aux["tether_tension_n"] = tension
            aux["ground_normal_n"] = normal
            aux["accel_body"] = (ud, vd, wd, pd, qd, rd)
        return xd, yd, zd, q0d, q1d, q2d, q3d, ud, vd, wd, pd, qd, rd

    return derivative


def derivative_with_extras(params: PlantParams, rotational_wind: bool = False):
    """f(state, t1, t2, wx, wy, wz, gn, ge, gd) -> the 13 of the state derivative, then the tether
    tension, the ground's normal force and R (body -> NED) row-major: what the truth reads besides.
    (gn, ge, gd), the air's angular velocity in NED, is read only if `rotational_wind`."""
    a, te = params.airship, params.tether
    d = derive(a)
    mi = d.mass_total_inv
    for i in _LONG:
        for j in _LAT:
            if mi[i, j] != 0.0 or mi[j, i] != 0.0:
                raise AssertionError("mass matrix is not block diagonal in (u,w,q) x (v,p,r)")
    # longitudinal block rows (u, w, q) x cols (X, Z, M); lateral (v, p, r) x (Y, K, N)
    # plain floats: numpy scalars would make every product below several times slower
    l00, l01, l02 = (float(mi[0, j]) for j in _LONG)
    l10, l11, l12 = (float(mi[2, j]) for j in _LONG)
    l20, l21, l22 = (float(mi[4, j]) for j in _LONG)
    s00, s01, s02 = (float(mi[1, j]) for j in _LAT)
    s10, s11, s12 = (float(mi[3, j]) for j in _LAT)
    s20, s21, s22 = (float(mi[5, j]) for j in _LAT)

    jxx, jyy, jzz = d.inertia_kgm2
    rigid = make_rigid_body(d.mass_kg, d.com_below_cov_m, jxx, jyy, jzz, a.gravity_mps2)
    buoy = make_aerostatics(a.air_density_kg_per_m3, a.gravity_mps2, a.volume_m3)
    control = make_control(a.motor_pitch_arm_m, a.motor_yaw_arm_m)
    ma = d.added_mass
    coupling, coupling_in_wind = make_added_mass_coupling(*(float(ma[i, j]) for i, j in
                                          ((0, 0), (1, 1), (2, 2), (3, 3), (4, 4), (5, 5), (1, 5), (2, 4))))
    hull = make_hull_viscous(a.air_density_kg_per_m3, *d.hull_viscous)
    fins = make_fins(a.air_density_kg_per_m3, a.fin_area_m2, d.fin_force_per_rad_m2 / a.fin_area_m2,
                     a.fin_normal_force_coefficient_90deg, a.fin_radius_x_m, a.fin_distance_aft_m)
    hull_rot = make_hull_rotation(a.air_density_kg_per_m3, a.hull_finite_length_efficiency,
                                  a.cross_flow_drag_coefficient, *d.hull_rotation_nodes)
    props = make_propellers(a.air_density_kg_per_m3, d.propeller_disc_m2, a.propeller_stopped_drag_coefficient,
                            a.propeller_zero_thrust_speed_mps, a.motor_pitch_arm_m, a.motor_yaw_arm_m)
    drag = make_drag(a.air_density_kg_per_m3, d.surface_area_m2, a.axial_drag_coefficient,
                     a.axial_drag_coefficient_high_alpha, a.side_force_slope, a.opposing_lift_slope)
    tether = make_tether(te.model, te.length_m, te.stiffness_n_per_m, te.damping_ns_per_m)
    attachment, attachment_moment = make_attachment(*(float(c) for c in te.attachment_body_m))
    attached_off_cov = tuple(te.attachment_body_m) != (0.0, 0.0, 0.0)
    rc = a.gondola_distance_m
    ground = make_ground(a.ground_contact, rc, a.ground_stiffness_n_per_m, a.ground_damping_ns_per_m,
                         a.ground_friction_coefficient, a.ground_friction_speed_mps)
    sw = a.aero
    use_coupling, use_hull, use_fins = sw.added_mass_coupling, sw.hull_viscous, sw.fins
    use_hull_rotation, use_propellers = sw.hull_rotation, sw.propellers
    rotational = bool(rotational_wind)
    if a.added_mass_velocity not in ("ground", "air"):
        raise ValueError(f"airship.added_mass_velocity: expected 'ground' or 'air', got {a.added_mass_velocity!r}")
    coupling_on_air = a.added_mass_velocity == "air"
    use_drag = sw.axial_drag or sw.side_force or sw.opposing_lift
    if use_drag and not (sw.axial_drag and sw.side_force and sw.opposing_lift):
        drag = make_drag(a.air_density_kg_per_m3, d.surface_area_m2,
                         a.axial_drag_coefficient if sw.axial_drag else 0.0,
                         a.axial_drag_coefficient_high_alpha if sw.axial_drag else 0.0,
                         a.side_force_slope if sw.side_force else 0.0,
                         a.opposing_lift_slope if sw.opposing_lift else 0.0)
    thesis_tether = te.model == "thesis"
    yaw_damping = float(a.yaw_damping_nm_s_per_rad)
    sqrt = math.sqrt

    def derivative_with_extras(s, t1, t2, wx, wy, wz, gn, ge, gd):
        x, y, z, q0, q1, q2, q3, u, v, w, p, q, r = s
        r11, r12, r13, r21, r22, r23, r31, r32, r33 = rotation_matrix(q0, q1, q2, q3)   # R, body -> NED
        xd = r11 * u + r12 * v + r13 * w
        yd = r21 * u + r22 * v + r23 * w
        zd = r31 * u + r32 * v + r33 * w
        # wind in body axes and the air-relative velocity
        wbx = r11 * wx + r21 * wy + r31 * wz
        wby = r12 * wx + r22 * wy + r32 * wz
        wbz = r13 * wx + r23 * wy + r33 * wz
        ur, vr, wr = u - wbx, v - wby, w - wbz
        if rotational:                                                     # the air's rotation, body axes
            pr = p - (r11 * gn + r21 * ge + r31 * gd)
            qr = q - (r12 * gn + r22 * ge + r32 * gd)
            rr = r - (r13 * gn + r23 * ge + r33 * gd)
        else:
            pr, qr, rr = p, q, r

        fx, fy, fz, mx, my, mz = rigid(u, v, w, p, q, r, r31, r32, r33)     # eq 2.9-2.11
        bx, by, bz = buoy(r31, r32, r33)                                   # eq 2.13
        fx += bx
        fy += by
        fz += bz
        cx, cm, cn = control(t1, t2)                                       # eq 2.12
        fx += cx
        my += cm
        mz += cn - yaw_damping * rr                                        # N_r (airship.py)
        if use_propellers:                                                 # propellers.py
            ex, em, en = props(t1, t2, ur, qr, rr)
            fx += ex
            my += em
            mz += en
        if use_coupling:                                                   # eq 2.15
            if coupling_on_air:
                ax, ay, az, ak, am, an = coupling_in_wind(ur, vr, wr, p, q, r, wbx, wby, wbz)
            else:
                ax, ay, az, ak, am, an = coupling(u, v, w, p, q, r)
            fx += ax
            fy += ay
            fz += az
            mx += ak
            my += am
            mz += an
        n2 = vr * vr + wr * wr
        if use_hull:                                                       # eq 2.29-2.40
            hy, hz, hm, hn = hull(ur, vr, wr, sqrt(n2))
            fy += hy
            fz += hz
            my += hm
            mz += hn
        if use_hull_rotation:                                              # hull_rotation.py
            hy, hz, hm, hn = hull_rot(vr, wr, qr, rr)
            fy += hy
            fz += hz
            my += hm
            mz += hn
        if use_fins:                                                       # eq 2.41-2.52
            ey, ez, ek, em, en = fins(ur, vr, wr, pr, qr, rr)
            fy += ey
            fz += ez
            mx += ek
            my += em
            mz += en
        if use_drag:                                                       # eq 2.53-2.64
            dx, dy, dz = drag(ur, vr, wr, sqrt(ur * ur + n2))
            fx += dx
            fy += dy
            fz += dz
        # ground contact at the gondola, (0, 0, rc) in body axes
        gnx, gny, gnz, normal = ground(z, xd, yd, zd, p, q, r11, r12, r21, r22, r31, r32, r33)
        if normal != 0.0:
            gbx = r11 * gnx + r21 * gny + r31 * gnz
            gby = r12 * gnx + r22 * gny + r32 * gnz
            gbz = r13 * gnx + r23 * gny + r33 * gnz
            fx += gbx
            fy += gby
            fz += gbz
            mx -= rc * gby
            my += rc * gbx
        # tether (eq 2.65-2.71), in NED, back to body (eq 2.70)
        if thesis_tether:                                                  # eq 2.66: F_total in NED
            nfx = r11 * fx + r12 * fy + r13 * fz
            nfy = r21 * fx + r22 * fy + r23 * fz
            nfz = r31 * fx + r32 * fy + r33 * fz
            tnx, tny, tnz, tension = tether(x, y, z, xd, yd, zd, nfx, nfy, nfz)
        elif attached_off_cov:                                             # at r_a, with its moment
            ax_, ay_, az_, axd, ayd, azd = attachment(x, y, z, xd, yd, zd, p, q, r,
                                                      r11, r12, r13, r21, r22, r23, r31, r32, r33)
            tnx, tny, tnz, tension = tether(ax_, ay_, az_, axd, ayd, azd, 0.0, 0.0, 0.0)
        else:
            tnx, tny, tnz, tension = tether(x, y, z, xd, yd, zd, 0.0, 0.0, 0.0)
        if tension != 0.0:
            tbx = r11 * tnx + r21 * tny + r31 * tnz
            tby = r12 * tnx + r22 * tny + r32 * tnz
            tbz = r13 * tnx + r23 * tny + r33 * tnz
            fx += tbx
            fy += tby
            fz += tbz
            if attached_off_cov:
                tk, tm, tn = attachment_moment(tbx, tby, tbz)
                mx += tk
                my += tm
                mz += tn

        # eq 2.1: V_dot = (M_rigid + M_A)^-1 tau
        ud = l00 * fx + l01 * fz + l02 * my
        wd = l10 * fx + l11 * fz + l12 * my
        qd = l20 * fx + l21 * fz + l22 * my
        vd = s00 * fy + s01 * mx + s02 * mz
        pd = s10 * fy + s11 * mx + s12 * mz
        rd = s20 * fy + s21 * mx + s22 * mz
        q0d, q1d, q2d, q3d = quaternion_rate(q0, q1, q2, q3, p, q, r)
        return (xd, yd, zd, q0d, q1d, q2d, q3d, ud, vd, wd, pd, qd, rd, tension, normal,
                r11, r12, r13, r21, r22, r23, r31, r32, r33)

    return derivative_with_extras
