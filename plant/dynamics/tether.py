"""The tether from the anchor at the NED origin to the airship, eq 2.65-2.71.

Two models (TetherParams.model):
- "elastic": a unilateral spring-damper. Tension k (eta1 - L) + c d(eta1)/dt when eta1 > L and that
  is positive, else slack (0). Smooth enough for a fixed-step integrator, and conservative when c = 0.
- "thesis": eq 2.68-2.69. When eta1 >= L the tether pulls towards the anchor with
  |F_total| + k (eta1 - L), F_total the sum of every other force (eq 2.66); slack below L. The
  tension jumps from 0 to |F_total| at eta1 = L, so the airship chatters about the sphere eta1 = L
  by centimetres (bounded and deterministic, but not smooth).
Both act at the COV with no moment (eq 2.71). The elastic one may pull at another body point
(TetherParams.attachment_body_m: a single line to the gondola, a bridle's confluence): then its
length is measured to that point, and its force has the moment r_a x F about the COV
(make_attachment; docs/plant.md).
"""
from __future__ import annotations

import math


def make_tether(model: str, length_m: float, stiffness: float, damping: float):
    sqrt = math.sqrt
    L, k, c = length_m, stiffness, damping

    if model == "none":
        def tether(x, y, z, xd, yd, zd, fx, fy, fz):
            return 0.0, 0.0, 0.0, 0.0
    elif model == "elastic":
        def tether(x, y, z, xd, yd, zd, fx, fy, fz):
            """NED force (and tension) on the airship at (x, y, z) moving at (xd, yd, zd)."""
            eta = sqrt(x * x + y * y + z * z)                    # eq 2.65
            if eta <= L:
                return 0.0, 0.0, 0.0, 0.0
            rate = (x * xd + y * yd + z * zd) / eta
            t = k * (eta - L) + c * rate
            if t <= 0.0:
                return 0.0, 0.0, 0.0, 0.0
            s = -t / eta
            return s * x, s * y, s * z, t
    elif model == "thesis":
        def tether(x, y, z, xd, yd, zd, fx, fy, fz):
            """(fx, fy, fz): F_total of eq 2.66 in NED."""
            eta = sqrt(x * x + y * y + z * z)
            if eta < L:
                return 0.0, 0.0, 0.0, 0.0
            t = sqrt(fx * fx + fy * fy + fz * fz) + k * (eta - L)   # eq 2.68-2.69
            s = -t / eta
            return s * x, s * y, s * z, t
    else:
        raise ValueError(f"tether.model: expected one of elastic, thesis, none, got {model!r}")
    return tether


def make_attachment(ax: float, ay: float, az: float):
    """(point, moment) for a tether pulling at r_a = (ax, ay, az) in body axes.

    point(x, y, z, xd, yd, zd, p, q, r, R) -> the NED position and velocity of r_a: the COV's plus
    R r_a and R (omega x r_a); moment(fx, fy, fz) -> r_a x F for F in body axes."""
    def point(x, y, z, xd, yd, zd, p, q, r, r11, r12, r13, r21, r22, r23, r31, r32, r33):
        cx = q * az - r * ay                         # omega x r_a, body axes
        cy = r * ax - p * az
        cz = p * ay - q * ax
        return (x + r11 * ax + r12 * ay + r13 * az, y + r21 * ax + r22 * ay + r23 * az,
                z + r31 * ax + r32 * ay + r33 * az, xd + r11 * cx + r12 * cy + r13 * cz,
                yd + r21 * cx + r22 * cy + r23 * cz, zd + r31 * cx + r32 * cy + r33 * cz)

    def moment(fx, fy, fz):
        return ay * fz - az * fy, az * fx - ax * fz, ax * fy - ay * fx

    return point, moment
