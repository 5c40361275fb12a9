"""Attitude as a unit quaternion (body -> NED), and its ZYX Euler angles for reporting.

A quaternion has no singular attitude (Euler angles do at pitch +-90 deg), so any state a scenario
reaches can be integrated. The rotation matrix R maps body vectors to NED; the thesis's A (eq 2.67)
is its transpose.
"""
from __future__ import annotations

import math
from math import asin, atan2


def rotation_matrix(q0: float, q1: float, q2: float, q3: float) -> tuple[float, ...]:
    """R (body -> NED) row-major as 9 floats. Each product of two components is computed once
    (the same value wherever it appears)."""
    q1q1, q2q2, q3q3 = q1 * q1, q2 * q2, q3 * q3
    q1q2, q0q3, q1q3, q0q2, q2q3, q0q1 = q1 * q2, q0 * q3, q1 * q3, q0 * q2, q2 * q3, q0 * q1
    return (
        1.0 - 2.0 * (q2q2 + q3q3), 2.0 * (q1q2 - q0q3), 2.0 * (q1q3 + q0q2),
        2.0 * (q1q2 + q0q3), 1.0 - 2.0 * (q1q1 + q3q3), 2.0 * (q2q3 - q0q1),
        2.0 * (q1q3 - q0q2), 2.0 * (q2q3 + q0q1), 1.0 - 2.0 * (q1q1 + q2q2),
    )


def quaternion_from_euler(roll_rad: float, pitch_rad: float, yaw_rad: float) -> tuple[float, float, float, float]:
    cr, sr = math.cos(roll_rad / 2), math.sin(roll_rad / 2)
    cp, sp = math.cos(pitch_rad / 2), math.sin(pitch_rad / 2)
    cy, sy = math.cos(yaw_rad / 2), math.sin(yaw_rad / 2)
    return (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy)


def euler_from_quaternion(q0: float, q1: float, q2: float, q3: float) -> tuple[float, float, float]:
    """ZYX (roll, pitch, yaw) in radians; yaw in (-pi, pi]."""
    r11, _, _, r21, _, _, r31, r32, r33 = rotation_matrix(q0, q1, q2, q3)
    return euler_from_rotation(r11, r21, r31, r32, r33)


def euler_from_rotation(r11: float, r21: float, r31: float, r32: float, r33: float) -> tuple[float, float, float]:
    """ZYX (roll, pitch, yaw) in radians from the entries of R they need; yaw in (-pi, pi]."""
    return atan2(r32, r33), -asin(max(-1.0, min(1.0, r31))), atan2(r21, r11)


def quaternion_rate(q0, q1, q2, q3, p, q, r):
    """q_dot = 1/2 q (x) (0, omega): the attitude kinematics."""
    return (0.5 * (-q1 * p - q2 * q - q3 * r), 0.5 * (q0 * p + q2 * r - q3 * q),
            0.5 * (q0 * q - q1 * r + q3 * p), 0.5 * (q0 * r + q1 * q - q2 * p))
