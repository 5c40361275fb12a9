"""The hull's cross flow from its own rotation, along its length (not in the thesis).

Eq 2.29-2.40 take the hull's cross flow at the centre of volume: in a pure rotation they see none,
although every station of the hull moves sideways through the air at x r (x its distance ahead of
the COV). Each station's cross flow is a drag (rho/2) eta C_DC 2R(x) n|n| per unit length (the
viscous cross flow of eq 2.29, Allen and Perkins's, with the thesis's eta and C_DC), n its own cross
velocity: v_r + x r sideways, w_r - x q vertically, each plane on its own. This term is what the
rotation adds to it,

    F_y = -(rho/2) eta C_DC int 2R(x) [(v_r + x r)|v_r + x r| - v_r|v_r|] dx,   N = int x dF_y,

(and F_z, M likewise with w_r - x q, M = -int x dF_z), so that without rotation it is zero and the
thesis's terms (eq 2.29-2.40, 2.58-2.64) carry the translation as before. r, q are the rates
relative to the air (r - r_g: Dryden's rotational gusts).

The integral over the profile (AirshipParams.hull_profile_*) is taken at one node per side of the
COV (derived.py: |x| = A3/A2, weight A2/x^2, A_k = int 2R |x|^k): the moment is then exact in a
pure rotation, -(rho/2) eta C_DC r|r| int 2R |x|^3 dx, and when the sideslip dominates,
-(rho/2) eta C_DC (2|v| r int 2R x^2 dx + ...), and close between (tests/plant/test_yaw_damping.py
against the integral on 4000 strips).
"""
from __future__ import annotations


def make_hull_rotation(air_density: float, efficiency: float, cross_flow_drag: float,
                       x_fore: float, w_fore: float, x_aft: float, w_aft: float):
    k = 0.5 * air_density * efficiency * cross_flow_drag
    kf, ka = k * w_fore, k * w_aft                  # (rho/2) eta C_DC times each node's weight
    kfx, kax = kf * x_fore, ka * x_aft

    def hull_rotation(vr, wr, qr, rr):
        """(Fy, Fz, My, Mz) of the rotation's cross flow; vr, wr air-relative at the COV, qr, rr
        the pitch and yaw rates relative to the air."""
        # each node's n|n| less the translation's v|v|: sideways (v_r + x r), vertically (w_r - x q)
        d0 = vr * (vr if vr >= 0.0 else -vr)
        sf = vr + x_fore * rr
        sa = vr + x_aft * rr
        df = d0 - sf * (sf if sf >= 0.0 else -sf)
        da = d0 - sa * (sa if sa >= 0.0 else -sa)
        e0 = wr * (wr if wr >= 0.0 else -wr)
        tf = wr - x_fore * qr
        ta = wr - x_aft * qr
        ef = e0 - tf * (tf if tf >= 0.0 else -tf)
        ea = e0 - ta * (ta if ta >= 0.0 else -ta)
        return kf * df + ka * da, kf * ef + ka * ea, -(kfx * ef + kax * ea), kfx * df + kax * da

    return hull_rotation
