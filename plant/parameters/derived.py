"""Quantities that follow from the parameters, computed in one place (eq 2.3-2.8, 2.16-2.28,
2.29-2.38, 2.44, 2.57, 3.1-3.6).

Body axes: origin at the centre of volume (COV), x forward, y starboard, z down. The fins sit aft of
the COV, at negative x.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from plant.parameters.airship import AirshipParams
from plant.parameters.lamb import lamb_factors


@dataclass(frozen=True)
class Derived:
    mass_kg: float                    # total m, eq 2.2 (table 2.1 plus ballast)
    gas_mass_kg: float
    com_below_cov_m: float            # z of the centre of mass (moves with ballast)
    inertia_kgm2: tuple[float, float, float]   # Jxx, Jyy, Jzz about the COV (eq 2.3-2.6)
    mass_rigid: np.ndarray            # 6x6, eq 2.2 / 2.8
    inertia_factors: tuple[float, float, float]   # k1, k2, k'
    added_mass_hull: np.ndarray       # 6x6, eq 2.16-2.20
    added_mass_fins: np.ndarray       # 6x6, eq 2.21-2.27
    added_mass: np.ndarray            # 6x6, eq 2.28
    mass_total_inv: np.ndarray        # (M_rigid + M_A)^-1
    buoyancy_n: float                 # rho_air g V_H (eq 2.13, 3.1)
    weight_n: float                   # m g
    net_lift_n: float                 # buoyancy - weight: the static tether tension
    excess_lift_kg: float             # eq 3.4: V_H (rho_air - rho_gas) - W0, W0 = hull + fins
    surface_area_m2: float            # S_H = V_H^(2/3), eq 2.57
    fin_force_per_rad_m2: float       # S_F Delta C_p_alpha (180/pi), eq 2.44 without q0
    hull_viscous: tuple[float, float, float, float]   # c_lift, c_cross (m^2), m_lift, m_cross (m^3)
    hull_volume_from_profile_m3: float   # the profile's own volume and centroid (from the nose):
    hull_centroid_from_nose_m: float     # checks of the profile against V_H and epsilon_m
    hull_rotation_moments: tuple[float, float, float, float]  # int 2R x^2 dx, int 2R |x|^3 dx (m^3, m^4),
                                                              # fore then aft of the COV
    hull_rotation_nodes: tuple[float, float, float, float]    # x_fore, w_fore, x_aft, w_aft (m, m^2)
    propeller_disc_m2: float             # one propeller's disc, pi D^2 / 4


def _hull_viscous(p: AirshipParams, k1: float, k2: float) -> tuple[float, float, float, float]:
    """Coefficients of eq 2.35 and 2.38: F_NV = q0 (c_lift sin 2g + c_cross sin^2 g), M likewise.

    Each is an integral over the aft hull from epsilon_0 (where the flow stops being potential) to the
    tail; the moments take the arm aft of the COV, (epsilon - epsilon_m), positive.
    """
    if p.hull_viscous_source == "printed":
        return 0.89, 1.45, 1.642, 5.085                         # eq 2.35, 2.38 as printed
    dx = p.hull_station_spacing_m
    kk = k2 - k1
    eta_c = p.hull_finite_length_efficiency * p.cross_flow_drag_coefficient
    c_lift = kk * sum(p.hull_station_area_loss_m2)                                  # eq 2.33
    c_cross = eta_c * sum(d * dx for d in p.hull_station_diameter_m)               # eq 2.34
    m_lift = kk * sum(a * (x - p.nose_to_cov_m) for a, x in
                      zip(p.hull_station_area_loss_m2, p.hull_station_from_nose_m))  # eq 2.37
    m_cross = eta_c * sum(d * dx * (x - p.nose_to_cov_m) for d, x in
                          zip(p.hull_station_diameter_m, p.hull_station_from_nose_m))
    return c_lift, c_cross, m_lift, m_cross


def _hull_rotation(p: AirshipParams):
    """The hull's profile integrals for its cross flow in rotation (hull_rotation.py).

    With 2R(x) the profile's diameter at x from the COV (forward positive; piecewise linear between
    the stations), per side of the COV: A2 = int 2R x^2 dx and A3 = int 2R |x|^3 dx. One node per
    side at |x| = A3 / A2 with the weight A2 / x^2 reproduces both, and so the cross-flow moment
    exactly in pure rotation (A3) and when the sideslip dominates (A2, and A3 again): see
    hull_rotation.py. Also the profile's volume and centroid, to check it against V_H and epsilon_m.
    """
    st = np.asarray(p.hull_profile_from_nose_m, dtype=float)
    d = np.asarray(p.hull_profile_diameter_m, dtype=float)
    e = np.linspace(st[0], st[-1], 20001)
    two_r = np.interp(e, st, d)
    x = p.nose_to_cov_m - e                              # body x: forward of the COV positive
    volume = float(np.trapezoid(np.pi * two_r ** 2 / 4.0, e))
    centroid = float(np.trapezoid(np.pi * two_r ** 2 / 4.0 * e, e)) / volume if volume > 0 else 0.0
    moments, nodes = [], []
    for side in (x >= 0.0, x <= 0.0):
        xs, cs = x[side], two_r[side]
        order = np.argsort(xs)
        xs, cs = xs[order], cs[order]
        a2 = float(np.trapezoid(cs * xs ** 2, xs))
        a3 = float(np.trapezoid(cs * np.abs(xs) ** 3, xs))
        moments += [a2, a3]
        if a2 > 0.0:
            xn = a3 / a2 * (1.0 if xs[-1] > 0.0 else -1.0)
            nodes += [xn, a2 / (xn * xn)]
        else:
            nodes += [0.0, 0.0]
    return volume, centroid, tuple(moments), tuple(nodes)


def derive(p: AirshipParams) -> Derived:
    rho = p.air_density_kg_per_m3
    V = p.volume_m3
    L, D = p.length_m, p.diameter_m
    gas_mass = p.gas_density_kg_per_m3 * V
    base_mass = p.hull_mass_kg + p.fins_mass_kg + gas_mass + p.gondola_mass_kg + p.tether_mass_kg
    m = base_mass + p.ballast_kg
    # Ballast hangs at the gondola: it lowers the centre of mass and adds to Jxx, Jyy.
    zg = (base_mass * p.com_below_cov_m + p.ballast_kg * p.gondola_distance_m) / m
    gondola = p.gondola_mass_kg + p.ballast_kg
    jxx = (gas_mass * D ** 2 / 20.0 + gondola * p.gondola_distance_m ** 2
           + p.fins_mass_kg * p.fin_radius_x_m ** 2 + p.hull_mass_kg * p.hull_radius_x_m ** 2)   # eq 2.3
    jyy = (gas_mass * (L ** 2 + D ** 2) / 20.0 + gondola * p.gondola_distance_m ** 2
           + p.fins_mass_kg * p.fin_distance_aft_m ** 2 + p.hull_mass_kg * p.hull_radius_yz_m ** 2)  # eq 2.4
    jzz = (gas_mass * (L ** 2 + D ** 2) / 20.0
           + p.fins_mass_kg * p.fin_distance_aft_m ** 2 + p.hull_mass_kg * p.hull_radius_yz_m ** 2)  # eq 2.5

    # eq 2.2 with r_g = (0, 0, zg): [[m I, -m S(r_g)], [m S(r_g), J]]
    s_rg = np.array([[0.0, -zg, 0.0], [zg, 0.0, 0.0], [0.0, 0.0, 0.0]])   # eq 2.7
    mr = np.zeros((6, 6))
    mr[:3, :3] = m * np.eye(3)
    mr[:3, 3:] = -m * s_rg
    mr[3:, :3] = m * s_rg
    mr[3:, 3:] = np.diag([jxx, jyy, jzz])

    k1, k2, kp = p.inertia_factors if p.inertia_factors is not None else lamb_factors(L / D)
    mah = np.diag([
        k1 * rho * V,                          # eq 2.17
        k2 * rho * V, k2 * rho * V,            # eq 2.18
        kp * rho * V * D ** 2 / 20.0,          # eq 2.19
        kp * rho * V * (L ** 2 + D ** 2) / 20.0,   # eq 2.20
        kp * rho * V * (L ** 2 + D ** 2) / 20.0,
    ])

    b, R = p.fin_semi_span_m, p.fin_body_radius_m
    ms22 = rho * math.pi * (b - R * R / b) ** 2                 # eq 2.25
    ms44 = 2.0 / math.pi * p.fin_k44 * rho * b ** 4              # eq 2.26
    # Fins at body x from -x_fe to -x_fs (aft of the COV).
    xa, xb = -p.fin_end_aft_m, -p.fin_start_aft_m
    eta = p.fin_efficiency
    i0, i1, i2 = xb - xa, (xb ** 2 - xa ** 2) / 2.0, (xb ** 3 - xa ** 3) / 3.0
    mf22 = eta * ms22 * i0                  # eq 2.21
    mf35 = -eta * ms22 * i1                 # eq 2.22 (positive for fins aft)
    mf44 = eta * ms44 * i0                  # eq 2.23
    mf55 = eta * ms22 * i2                  # eq 2.24
    maf = np.zeros((6, 6))                  # eq 2.27
    maf[1, 1] = maf[2, 2] = mf22
    maf[3, 3] = mf44
    maf[4, 4] = maf[5, 5] = mf55
    maf[2, 4] = maf[4, 2] = mf35
    maf[1, 5] = maf[5, 1] = -mf35
    ma = mah + maf                          # eq 2.28

    mtot = mr + ma
    g = p.gravity_mps2
    buoyancy = rho * g * V
    weight = m * g
    c = _hull_viscous(p, k1, k2)
    hull_volume, hull_centroid, rot_moments, rot_nodes = _hull_rotation(p)
    return Derived(
        mass_kg=m, gas_mass_kg=gas_mass, com_below_cov_m=zg, inertia_kgm2=(jxx, jyy, jzz),
        mass_rigid=mr, inertia_factors=(k1, k2, kp), added_mass_hull=mah, added_mass_fins=maf,
        added_mass=ma, mass_total_inv=np.linalg.inv(mtot),
        buoyancy_n=buoyancy, weight_n=weight, net_lift_n=buoyancy - weight,
        excess_lift_kg=V * (rho - p.gas_density_kg_per_m3) - (p.hull_mass_kg + p.fins_mass_kg),  # eq 3.4
        surface_area_m2=V ** (2.0 / 3.0),                                         # eq 2.57
        fin_force_per_rad_m2=p.fin_area_m2 * p.fin_pressure_slope_per_deg * 180.0 / math.pi,  # eq 2.44
        hull_viscous=c,
        hull_volume_from_profile_m3=hull_volume, hull_centroid_from_nose_m=hull_centroid,
        hull_rotation_moments=rot_moments, hull_rotation_nodes=rot_nodes,
        propeller_disc_m2=math.pi * p.propeller_diameter_m ** 2 / 4.0,
    )
