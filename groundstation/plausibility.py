"""Plausibility checks on the packets the parsers accepted: what Fletcher-8 lets through.

An 8-bit Fletcher checksum misses some damaged packets: both its sums are kept when bit 7 of two
bytes an even distance apart flips (the sums change by 128 + 128 = 256 = 0 mod 256), and when
other pairs and bursts happen to cancel (docs/protocol.md section 10; benchmarks/
bench_checksum_strength.py). At a bit error rate of 1e-3 the rig's radio-down link gave a few such
packets a minute (issue 11: three corrupt IMU packets in 30 s, one with its tick going
backwards). A damaged packet that passed the checksum is still, nearly always, a packet that no
gondola could have sent: its counters do not follow on from the previous packet's, or a sensor
jumped further in 20 ms than the airship can move. These checks compare each accepted packet
with the last plausible one of its kind and reject what cannot follow it. A rejected packet is
counted (per check, apart from the parser's checksum errors) and never used: no reading, no
link health, no controller input.

A genuine discontinuity (a gondola reset whose first packets were lost, a sensor that really
stepped, a GPS receiver that jumped) would otherwise shut the gate for good, so a packet is also
accepted when it follows on from the *previous packet received*, accepted or not: two packets
in a row that agree with each other and not with the old reference are the new truth (a resync,
counted). A damaged packet almost never comes twice in a row in a way that agrees with itself.

IMU (50 Hz, one per Timer1 tick of 20 ms, thesis 4.1.1):
- `tick`: moves forward (the difference taken modulo its 16-bit width, so the wrap is allowed)
  and by about the arrival time's difference: not more than `tick_ahead_s` ahead of it (+1 % of
  the gap), not more than `tick_behind_s` behind (+50 % of the gap: a ground station that stalled
  reads late);
- `seq`: `tick - seq` (mod 256) stays the same from packet to packet (both count the gondola's
  packets, one per tick; a packet lost on the way moves both);
- a reset, signalled by `just_reset`, is allowed to break all of this when it is plausible: its
  `tick` counts no more time than has passed since the last packet and `seq <= tick` (both
  restarted at the reset). Then the firmware's counters and the reset cause may start again;
- `reset_cause`: the same between resets;
- `cmd_good`, `cmd_bad`, `gps_good`, `gps_bad`: never go down between resets (modulo their 16
  bits) and go up by no more than possible: the uplink's by what this station sent (packets,
  bytes), the GPS line's by what 57600 baud carries in the ticks between the packets; `uart_overruns`
  (saturating) never goes down, goes up when the `uart_overrun` bit is set (unless saturated)
  and, between two packets with no packet lost between them, only then;
- fields in range beyond protocol's own ranges: no thrust applied while `motor_timeout` says the
  gondola stopped the motors; an anemometer period of at most 1 s (`ANEMOMETER_MAX_TICKS`);
- the gyro, accelerometer and temperature codes move by at most `ANALOG_STEP_CODES` between
  two packets no more than 1 s apart, and the compass by at most `compass_step_deg` plus
  `max_yaw_rate_dps` over the time between the two packets (at least the compass's 200 ms
  between readings).
GPS (one packet per receiver epoch): `itow_ms` moves forward (modulo the week) and by about the
arrival time's difference, as the tick does; the height is within `HMSL_RANGE_MM`; between two position fixes the position moves at
most `max_ground_speed_mps` times the time between them plus three times the larger reported
accuracy (capped at 100 m, so that a damaged hAcc cannot open the gate), horizontally and
vertically; no velocity component beyond `max_ground_speed_mps`.
TRACK (the camera's port, the same design): `frame` and `time_ms` move forward, `time_ms` by no
more than the arrival time allows.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping

from protocol.link import STATUS_JUST_RESET, STATUS_MOTOR_TIMEOUT, STATUS_UART_OVERRUN

# POSITION_FIX_TYPES of groundstation.core.readings: NAV-SOL gpsFix 2D, 3D, GPS + dead reckoning
_POSITION_FIXES = frozenset((2, 3, 4))
WEEK_MS = 604_800_000
_M_PER_1E7_DEG = 111_319.49 * 1e-7   # metres per 1e-7 degree of latitude (a bound, not a survey)

# Counts the GPS line can carry per second at most: 57600 baud, 8N1 = 5760 bytes/s; the shortest
# UBX frame is 8 bytes (6 header, 2 checksum), and a rejected one (docs/protocol.md: checksum or
# length errors) has used at least its 6 header bytes. Over the gondola's own time between two
# packets (their ticks), so one 20 ms tick allows 15 frames and 20 rejects: a damaged bit 7 of a
# low byte (+-128) is caught across up to 6 lost packets, a damaged high byte always.
GPS_COUNTER_RATES_HZ = (("gps_good", 5760 / 8), ("gps_bad", 5760 / 6))
# The uplink's counters are bounded by what this station sent: `cmd_good` by its packets,
# `cmd_bad` (every rejected candidate eats at least one byte) by its bytes, sent from
# UPLINK_WINDOW_US before the reference packet arrived (the two radio latencies) until now.
UPLINK_WINDOW_US = 1_000_000
# Without that record (a track used on its own), the radio line's capacity: 11520 bytes/s, the
# shortest valid uplink packet 7 bytes (RESET_*: 2 signature, 2 payload, 2 checksum, 1 stop).
UPLINK_COUNTER_RATES_HZ = (("cmd_good", 11520 / 7), ("cmd_bad", 11520))

# Largest step of a raw ADC code between two IMU packets (20 ms apart). 1 code = 4.88 mV. The
# largest steps in the built-in scenarios (seeds 1, 2) were 5 codes (gyro), 1 (accelerometer)
# and 2 (temperature).
# gyro: 32 codes = 12.5 deg/s in 20 ms; the hull's yaw acceleration under the full 1.8 N m is
#   1.8 / (46.5 + 47.15) kg m^2 = 1.1 deg/s^2 (J_z and its added mass, eq 2.8, 2.28), and the
#   gyro's noise is 0.4 deg/s rms = 1 code.
# accelerometer: 32 codes = 0.58 g in 20 ms; the gondola on its hull never sees such a step,
#   and the noise is 0.1 code.
# gyro temperature: 16 codes = 9 C in 20 ms.
# Not the wind vane: when the wind at the vane reverses or dies it swings round at once in the
# rig's model (gusty-0-4 steps by 512 codes, 180 deg, between two packets).
ANALOG_STEP_CODES = (("gyro_raw", 32), ("accel_x_raw", 32), ("accel_y_raw", 32),
                     ("gyro_temp_raw", 16))
ANALOG_WINDOW_US = 1_000_000    # beyond this gap a sensor may have moved anywhere
COMPASS_PERIOD_US = 200_000     # the firmware reads the HMC6352 every 200 ms (REFERENCE 3)
# the anemometer's period in Timer3 ticks (28.8 kHz): a pulse more than 1 s after the previous
# one is never measured, the firmware sends 0 then (fig 4.2, docs/protocol.md), so a period
# is at most 1 s of ticks (the rig's longest in the built-in scenarios: 28779)
ANEMOMETER_MAX_TICKS = 28_800
# GPS height above mean sea level: the ANTARIS 4's altitude limit is 50 km **[check]**; the
# lowest dry land is 430 m below sea level
HMSL_RANGE_MM = (-1_000_000, 50_000_000)


@dataclass(frozen=True)
class PlausibilityLimits:
    """`[groundstation.plausibility]`: the bounds the checks use (module docstring)."""

    enabled: bool = True
    # thesis 4.1.1: Timer1 every 20 ms, one IMU packet per tick
    imu_period_s: float = 0.02
    # how far the gondola's tick (or the receiver's iTOW, the tracker's clock) may run ahead of
    # the arrival times: the radio's jitter and the bunching of packets read in one chunk; a
    # damaged low byte's bit 7 moves the tick by 128 ticks = 2.56 s
    tick_ahead_s: float = 0.25
    # how far it may lag: a ground station that stalled reads its packets late (a UI redraw, a
    # loaded machine); going backwards is caught apart from this
    tick_behind_s: float = 5.0
    # a tethered airship's ground speed: it flies at a few m/s at most (the thesis flew in winds
    # up to 3 m/s; 4.2 N of thrust drives the hull at about 2 m/s), and the GPS's own velocity
    # noise is 0.1 m/s; 20 m/s is several times anything it can do. A jump faster than this
    # (plus the reported accuracy) is a damaged packet or a receiver glitch.
    max_ground_speed_mps: float = 20.0
    # the compass may move by compass_step_deg + max_yaw_rate_dps x the time since the reference
    # packet (at least the 200 ms between two compass readings): 3 + 30 x 0.2 = 9 deg per
    # reading. The largest step between two readings in the built-in scenarios (seeds 1, 2) was
    # 4.3 deg (gusty-0-4; 1.8 deg in the 120 deg heading step): twice that is allowed. A damaged
    # low byte's bit 7 moves it by 12.8 deg.
    max_yaw_rate_dps: float = 30.0
    compass_step_deg: float = 3.0

    def __post_init__(self) -> None:
        if not isinstance(self.enabled, bool):
            raise ValueError(f"enabled: expected true or false, got {self.enabled!r}")
        for f in dataclasses.fields(self):
            if f.name == "enabled":
                continue
            value = getattr(self, f.name)
            if (isinstance(value, bool) or not isinstance(value, (int, float))
                    or not math.isfinite(value) or value <= 0):
                raise ValueError(f"{f.name}: expected a positive number, got {value!r}")
            object.__setattr__(self, f.name, float(value))

    @classmethod
    def from_mapping(cls, table: Mapping[str, Any], section: str) -> "PlausibilityLimits":
        if not isinstance(table, Mapping):
            raise ValueError(f"{section}: expected a table, got {table!r}")
        known = {f.name for f in dataclasses.fields(cls)}
        for key in table:
            if key not in known:
                raise ValueError(f"{section}.{key}: unknown key (known: {', '.join(sorted(known))})")
        try:
            return cls(**table)
        except ValueError as exc:
            raise ValueError(f"{section}.{exc}") from None


class _Track:
    """The reference packets of one kind: the last plausible one, and the last one received.

    `check(fields, t_us)` returns None (plausible: it becomes the reference) or the name of
    the check it failed. `resyncs` counts packets accepted because they followed on from a
    rejected one, `resets` plausible resets (IMU); `on_verdict(verdict)`, if set, hears of each
    ("reset" or "resync"), and `last_verdict` says how the latest packet fared ("first", "ok",
    "reset", "resync" or the failed check).
    """

    def __init__(self, limits: PlausibilityLimits) -> None:
        self.limits = limits
        self._last: tuple[Mapping[str, Any], int] | None = None
        self._prev: tuple[Mapping[str, Any], int] | None = None
        self.resyncs = 0
        self.resets = 0
        self.last_verdict = "first"
        self.on_verdict: Callable[[str], None] | None = None

    def check(self, fields: Mapping[str, Any], t_us: int) -> str | None:
        last, prev = self._last, self._prev
        self._prev = entry = (fields, t_us)
        if last is not None:
            problem = self._against(fields, t_us, last[0], last[1])
            if problem is None:
                self._last = entry
                self.last_verdict = "ok"
                return None
        else:
            self._last = entry
            self.last_verdict = "first"
            return None
        if problem == "reset":          # _against found a plausible reset
            verdict = "reset"
            self.resets += 1
        elif prev is not last and prev is not None and self._against(
                fields, t_us, prev[0], prev[1]) in (None, "reset"):
            verdict = "resync"
            self.resyncs += 1
        else:
            self.last_verdict = problem
            return problem
        self._last = entry
        self.last_verdict = verdict
        if self.on_verdict is not None:
            self.on_verdict(verdict)
        return None

    @property
    def reference(self) -> Mapping[str, Any] | None:
        """The last plausible packet's fields."""
        return None if self._last is None else self._last[0]

    def _against(self, f: Mapping[str, Any], t_us: int, r: Mapping[str, Any],
                 r_us: int) -> str | None:
        raise NotImplementedError


def _clock_problem(delta: int, modulus: int, dt_us: int, unit_us: float,
                   limits: PlausibilityLimits, name: str) -> str | None:
    """A clock of `unit_us` per count moved by `delta` (mod `modulus`) while `dt_us` of arrival
    time passed: forward, and neither far ahead of nor far behind the arrival times."""
    half = modulus // 2
    step = (delta + half) % modulus - half          # signed, on the counter's circle
    if step <= 0 and dt_us * 2 < modulus * unit_us:  # (beyond half a wrap, forward is ambiguous)
        return f"{name} backwards"
    off = (delta - round(dt_us / unit_us) + half) % modulus - half
    if off * unit_us > limits.tick_ahead_s * 1e6 + 0.01 * dt_us:
        return f"{name} ahead"
    if -off * unit_us > limits.tick_behind_s * 1e6 + 0.5 * dt_us:
        return f"{name} behind"
    return None


class ImuTrack(_Track):
    """`uplink_sent(t0_us) -> (packets, bytes)`: what the station sent since t0_us (optional)."""

    uplink_sent: Callable[[int], tuple[int, int]] | None = None

    def __init__(self, limits: PlausibilityLimits) -> None:
        super().__init__(limits)
        self._period_us = limits.imu_period_s * 1e6
        # one tick later and no more than this after the reference: the clock is fine (it is
        # at most one tick ahead, and behind only beyond tick_behind_s)
        self._next_tick_us = int(limits.tick_behind_s * 1e6)
        rates = dict(GPS_COUNTER_RATES_HZ)
        self._gps_good_per_tick = rates["gps_good"] * limits.imu_period_s
        self._gps_bad_per_tick = rates["gps_bad"] * limits.imu_period_s
        rates = dict(UPLINK_COUNTER_RATES_HZ)
        self._cmd_good_per_tick = rates["cmd_good"] * limits.imu_period_s
        self._cmd_bad_per_tick = rates["cmd_bad"] * limits.imu_period_s
        self._analog = ANALOG_STEP_CODES
        self._compass_fixed = limits.compass_step_deg * 10.0       # tenths
        self._compass_per_us = limits.max_yaw_rate_dps * 1e-5      # tenths per us

    def _against(self, f, t_us, r, r_us):
        dt_us = t_us - r_us
        problem = self._continuity(f, t_us, r, dt_us, r_us)
        if problem is None:
            return None
        if f["status"] & STATUS_JUST_RESET:
            tick = f["tick"]
            if tick * self._period_us <= dt_us + self.limits.tick_ahead_s * 1e6 and (
                    tick > 255 or f["seq"] <= tick):
                return "reset"
            return "reset implausible"
        return problem

    def _continuity(self, f, t_us, r, dt_us, r_us) -> str | None:
        # straight-line code: this runs for every IMU packet (50 a second)
        tick, r_tick = f["tick"], r["tick"]
        ticks = (tick - r_tick) & 0xFFFF
        if ticks != 1 or dt_us > self._next_tick_us:
            problem = _clock_problem(ticks, 0x10000, dt_us, self._period_us, self.limits, "tick")
            if problem:
                return problem
        if (tick - f["seq"] - r_tick + r["seq"]) & 0xFF:     # tick - seq is not the same
            return "seq"
        if f["reset_cause"] != r["reset_cause"]:
            return "reset_cause"
        # counters: never down (a huge step modulo 2^16), up by no more than possible
        if (f["gps_good"] - r["gps_good"]) & 0xFFFF > self._gps_good_per_tick * ticks + 1:
            return "gps_good"
        if (f["gps_bad"] - r["gps_bad"]) & 0xFFFF > self._gps_bad_per_tick * ticks + 1:
            return "gps_bad"
        good = (f["cmd_good"] - r["cmd_good"]) & 0xFFFF
        bad = (f["cmd_bad"] - r["cmd_bad"]) & 0xFFFF
        if good > 2 or bad > 2:          # within the slack of any bound: no need to look
            if self.uplink_sent is not None:
                packets, nbytes = self.uplink_sent(r_us - UPLINK_WINDOW_US)
                if good > packets + 2:   # +2: a packet the radio's noise made valid, rounding
                    return "cmd_good"
                if bad > nbytes + 2:
                    return "cmd_bad"
            else:
                if good > self._cmd_good_per_tick * ticks + 1:
                    return "cmd_good"
                if bad > self._cmd_bad_per_tick * ticks + 1:
                    return "cmd_bad"
        status = f["status"]
        overruns, r_overruns = f["uart_overruns"], r["uart_overruns"]
        if overruns != r_overruns or status & STATUS_UART_OVERRUN:
            if overruns < r_overruns:
                return "uart_overruns"
            # the bit says an overrun happened since the previous packet the gondola built: then
            # the count went up (unless saturated at 255); and with no packet between the two
            # (one tick) a count that went up has the bit set
            if status & STATUS_UART_OVERRUN:
                if overruns == r_overruns and overruns < 255:
                    return "uart_overrun"
            elif ticks == 1:
                return "uart_overrun"
        if status & STATUS_MOTOR_TIMEOUT and (f["motor1_permille"] or f["motor2_permille"]):
            return "motor_timeout"       # the gondola stopped the motors: it applies nothing
        if f["anemo_period_ticks"] > ANEMOMETER_MAX_TICKS:
            return "anemo_period_ticks"
        if dt_us <= ANALOG_WINDOW_US:
            for name, limit in self._analog:
                if abs(f[name] - r[name]) > limit:
                    return name
        tenths, r_tenths = f["compass_tenths_deg"], r["compass_tenths_deg"]
        if tenths != r_tenths and tenths <= 3599 and r_tenths <= 3599:
            step = (tenths - r_tenths + 1800) % 3600 - 1800
            if abs(step) > self._compass_fixed + self._compass_per_us * max(dt_us,
                                                                            COMPASS_PERIOD_US):
                return "compass"
        return None


class GpsTrack(_Track):
    def _against(self, f, t_us, r, r_us):
        limits = self.limits
        dt_us = t_us - r_us
        problem = _clock_problem((f["itow_ms"] - r["itow_ms"]) % WEEK_MS, WEEK_MS, dt_us,
                                 1000.0, limits, "itow")
        if problem:
            return problem
        lo, hi = HMSL_RANGE_MM
        if not lo <= f["hmsl_mm"] <= hi:
            return "hmsl_mm"
        vmax = limits.max_ground_speed_mps
        if f["fix_type"] in _POSITION_FIXES:
            if max(abs(f["vel_n_cms"]), abs(f["vel_e_cms"]), abs(f["vel_d_cms"])) > vmax * 100:
                return "velocity"
            if r["fix_type"] in _POSITION_FIXES:
                # the time between the two fixes by the receiver's clock (checked above)
                dt_s = ((f["itow_ms"] - r["itow_ms"]) % WEEK_MS) / 1000.0
                accuracy_m = 3.0 * min(max(f["hacc_mm"], r["hacc_mm"]) / 1000.0, 100.0)
                allowed_m = vmax * dt_s + accuracy_m
                north_m = (f["lat_1e7deg"] - r["lat_1e7deg"]) * _M_PER_1E7_DEG
                east_m = ((f["lon_1e7deg"] - r["lon_1e7deg"]) * _M_PER_1E7_DEG
                          * math.cos(math.radians(r["lat_1e7deg"] * 1e-7)))
                if math.hypot(north_m, east_m) > allowed_m:
                    return "position jump"
                if abs(f["hmsl_mm"] - r["hmsl_mm"]) / 1000.0 > allowed_m + accuracy_m:
                    return "height jump"
        return None


class TrackTrack(_Track):
    def __init__(self, limits: PlausibilityLimits) -> None:
        super().__init__(limits)
        self._ahead_us = limits.tick_ahead_s * 1e6
        self._behind_us = limits.tick_behind_s * 1e6

    def _against(self, f, t_us, r, r_us):
        dt_us = t_us - r_us
        frames = (f["frame"] - r["frame"]) & 0xFFFF
        if frames == 0 or frames >= 0x8000 and dt_us < 600_000_000:
            return "frame"
        step_ms = (f["time_ms"] - r["time_ms"]) & 0xFFFF_FFFF
        if 0 < step_ms and -self._behind_us <= step_ms * 1000 - dt_us <= self._ahead_us:
            return None                  # the usual case of _clock_problem's verdict
        return _clock_problem(step_ms, 1 << 32, dt_us, 1000.0, self.limits, "time_ms")


TRACKS = {"IMU": ImuTrack, "GPS": GpsTrack, "TRACK": TrackTrack}
