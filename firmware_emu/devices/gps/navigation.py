"""The receiver's navigation solution from the plant's truth, and the NAV messages that carry it.

Position: the antenna (`antenna_body_m`, on the gondola) from the truth, plus an error that is a
first-order Gauss-Markov process per axis (noise.GaussMarkov): horizontal rms
`horizontal_noise_m` (2-D, so each of north and east has rms / sqrt 2), vertical rms
`vertical_noise_m`, correlation time `noise_time_constant_s` (60 s: stand-alone GPS errors come
from slowly changing satellite geometry, ionosphere and multipath, so a receiver at rest wanders
"inside a circle with a 4 m radius", 3.2.7, over minutes rather than jumping at every epoch).
Velocity: the antenna's inertial velocity (the centre of volume's plus w x r) with white noise of
`velocity_noise_mps` rms per axis per epoch (Doppler velocity is nearly independent of the
position error).

Before the first fix (`time_to_first_fix_s` after power-up) the receiver reports what an
ANTARIS 4 without a fix does in these messages: gpsFix = 0, the flags' gpsfixOK, wknSet and
towSet clear, no position (lat, lon, heights, ECEF = 0), accuracy estimates at their maximum
(0xFFFFFFFF) and numSV counting up; iTOW still advances (from the receiver's own clock).
After the fix: gpsFix = 3 (3-D), flags gpsfixOK | wknSet | towSet.
"""
from __future__ import annotations

import math
from typing import NamedTuple

from protocol import ubx

from firmware_emu.devices.frames import body_to_ned
from firmware_emu.devices.gps.geodesy import LocalFrame, geodetic_to_ecef, ned_to_ecef_velocity
from firmware_emu.devices.gps.params import GpsParams
from firmware_emu.devices.noise import GaussMarkov, sequential_generator

__all__ = ["Solution", "Navigator", "WEEK_MS", "OUTPUT_ORDER"]

WEEK_MS = 604_800_000
U4_MAX = 0xFFFF_FFFF
# the order the receiver sends an epoch's messages in: by class and id, as u-blox receivers do
OUTPUT_ORDER = ("NAV-POSLLH", "NAV-SOL", "NAV-VELNED", "NAV-TIMEGPS")


class Solution(NamedTuple):
    t_s: float
    itow_ms: int
    week: int
    fix: bool
    lat_deg: float
    lon_deg: float
    hmsl_m: float
    vel_ned_mps: tuple[float, float, float]
    num_sv: int
    no_fix_type: int = 0          # NAV-SOL gpsFix without a fix: 0, or 1 (dead reckoning only)


def _clamp_i4(v: float) -> int:
    v = round(v)
    return -0x8000_0000 if v < -0x8000_0000 else 0x7FFF_FFFF if v > 0x7FFF_FFFF else v


def _clamp_u4(v: float) -> int:
    v = round(v)
    return 0 if v < 0 else U4_MAX if v > U4_MAX else v


class Navigator:
    def __init__(self, params: GpsParams, seed: int) -> None:
        self.params = p = params
        self.frame = LocalFrame(p.origin_lat_deg, p.origin_lon_deg, p.origin_hmsl_m)
        tau = p.noise_time_constant_s
        sigma_h = p.horizontal_noise_m / math.sqrt(2.0)
        self._err = (GaussMarkov(sequential_generator(seed, "gps.error.north"), sigma_h, tau),
                     GaussMarkov(sequential_generator(seed, "gps.error.east"), sigma_h, tau),
                     GaussMarkov(sequential_generator(seed, "gps.error.down"), p.vertical_noise_m, tau))
        self._vel_rng = sequential_generator(seed, "gps.error.velocity")

    def gps_time(self, t_s: float) -> tuple[int, int]:
        """(iTOW ms, week) at receiver time t_s."""
        total = self.params.start_tow_ms + round(t_s * 1000.0)
        return total % WEEK_MS, self.params.gps_week + total // WEEK_MS

    def solve(self, t_s: float, truth, offset_ned_m=None, velocity_offset_ned_mps=None) -> Solution:
        """The solution at receiver time t_s; the offsets are a glitch's (gps/faults.py)."""
        p = self.params
        itow, week = self.gps_time(t_s)
        fix = t_s >= p.time_to_first_fix_s
        err = [e.at(t_s) for e in self._err]
        vnoise = self._vel_rng.standard_normal(3) * p.velocity_noise_mps
        off = body_to_ned(p.antenna_body_m, truth.roll_rad, truth.pitch_rad, truth.yaw_rad)
        pos = [truth.position_ned_m[i] + off[i] + err[i] for i in range(3)]
        if offset_ned_m is not None:
            pos = [pos[i] + offset_ned_m[i] for i in range(3)]
        pr, qr, rr = truth.rates_body_rps
        ax, ay, az = p.antenna_body_m
        w_x_r = (qr * az - rr * ay, rr * ax - pr * az, pr * ay - qr * ax)
        dv = body_to_ned(w_x_r, truth.roll_rad, truth.pitch_rad, truth.yaw_rad)
        vel = tuple(truth.velocity_ned_mps[i] + dv[i] + float(vnoise[i]) for i in range(3))
        if velocity_offset_ned_mps is not None:
            vel = tuple(vel[i] + velocity_offset_ned_mps[i] for i in range(3))
        lat, lon, hmsl = self.frame.to_geodetic(*pos)
        if fix:
            num_sv = p.num_sv
        else:
            ttff = p.time_to_first_fix_s
            num_sv = min(3, p.num_sv, int(4 * t_s / ttff)) if ttff > 0 else 0
        return Solution(t_s, itow, week, fix, lat, lon, hmsl, vel, num_sv)

    # -- messages -------------------------------------------------------------------------------
    def fields(self, name: str, s: Solution) -> dict:
        p = self.params
        if name == "NAV-POSLLH":
            if not s.fix:
                return dict(iTOW=s.itow_ms, lon=0, lat=0, height=0, hMSL=0, hAcc=U4_MAX, vAcc=U4_MAX)
            return dict(iTOW=s.itow_ms, lon=_clamp_i4(s.lon_deg * 1e7), lat=_clamp_i4(s.lat_deg * 1e7),
                        height=_clamp_i4((s.hmsl_m + p.geoid_separation_m) * 1000.0),
                        hMSL=_clamp_i4(s.hmsl_m * 1000.0),
                        hAcc=_clamp_u4(p.horizontal_noise_m * 1000.0),
                        vAcc=_clamp_u4(p.vertical_noise_m * 1000.0))
        if name == "NAV-VELNED":
            if not s.fix:
                return dict(iTOW=s.itow_ms, velN=0, velE=0, velD=0, speed=0, gSpeed=0, heading=0,
                            sAcc=U4_MAX, cAcc=U4_MAX)
            vn, ve, vd = s.vel_ned_mps
            g = math.hypot(vn, ve)
            s_acc = p.velocity_noise_mps
            heading = math.degrees(math.atan2(ve, vn)) % 360.0
            c_acc = 180.0 if g <= s_acc else math.degrees(math.asin(min(1.0, s_acc / g)))
            return dict(iTOW=s.itow_ms, velN=_clamp_i4(vn * 100), velE=_clamp_i4(ve * 100),
                        velD=_clamp_i4(vd * 100), speed=_clamp_u4(math.sqrt(g * g + vd * vd) * 100),
                        gSpeed=_clamp_u4(g * 100), heading=_clamp_i4(heading * 1e5) % 36_000_000,
                        sAcc=_clamp_u4(s_acc * 100), cAcc=_clamp_u4(c_acc * 1e5))
        if name == "NAV-SOL":
            if not s.fix:
                return dict(iTOW=s.itow_ms, fTOW=0, week=s.week, gpsFix=0, flags=0, ecefX=0, ecefY=0,
                            ecefZ=0, pAcc=U4_MAX, ecefVX=0, ecefVY=0, ecefVZ=0, sAcc=U4_MAX,
                            pDOP=9999, numSV=s.num_sv) | {"gpsFix": s.no_fix_type}
            x, y, z = geodetic_to_ecef(s.lat_deg, s.lon_deg, s.hmsl_m + p.geoid_separation_m)
            vx, vy, vz = ned_to_ecef_velocity(s.vel_ned_mps, s.lat_deg, s.lon_deg)
            return dict(iTOW=s.itow_ms, fTOW=0, week=s.week, gpsFix=3, flags=0x0D,
                        ecefX=_clamp_i4(x * 100), ecefY=_clamp_i4(y * 100), ecefZ=_clamp_i4(z * 100),
                        pAcc=_clamp_u4(math.hypot(p.horizontal_noise_m, p.vertical_noise_m) * 100),
                        ecefVX=_clamp_i4(vx * 100), ecefVY=_clamp_i4(vy * 100),
                        ecefVZ=_clamp_i4(vz * 100), sAcc=_clamp_u4(p.velocity_noise_mps * 100),
                        pDOP=min(0xFFFF, round(p.pdop * 100)), numSV=s.num_sv)
        if name == "NAV-TIMEGPS":
            return dict(iTOW=s.itow_ms, fTOW=0, week=s.week, leapS=p.leap_seconds,
                        valid=0x07 if s.fix else 0, tAcc=50 if s.fix else U4_MAX)
        raise ValueError(f"the receiver does not produce {name}")

    def encode(self, name: str, s: Solution) -> bytes:
        return ubx.encode(name, self.fields(name, s))
