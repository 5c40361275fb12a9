"""Cup anemometer on the gondola (thesis 3.2.5, 4.1.4, table 4.1): one pulse per revolution to IC1.

Pulse rate. Table 4.1 gives the pulse period at six air speeds (0.85 s at 1 m/s ... 0.39 s at
3.69 m/s). A cup rotor turns at a rate proportional to the wind, so the model interpolates the
pulse FREQUENCY f = 1/T linearly in speed between the table's points, and extends the end
segments beyond them (the same rule as groundstation/calibration.py's inverse, so the two agree
exactly at the table's points and within a tick's quantisation between them). Below
`start_threshold_mps` the cups do not turn (a real rotor's bearing friction): no pulses. The speed
is the horizontal air speed at the gondola (`Truth.air_velocity_gondola_body_mps`, x and y: the
rotor turns about the body's vertical axis).

Phase. The rotor's phase (revolutions) is integrated from the speed: every `update_interval_s`
(20 ms) the model samples the truth now, advances the phase at the frequency it found at the
previous sample, and works out the edges that fall before the next sample: a rising edge when
the phase crosses an integer, a falling one `pulse_high_fraction` of a revolution later (a reed
switch closed while the magnet passes). Those edges are handed to `mcu.ic1.attach(iterator)`,
which pulls them one at a time; the iterator ends before the next sample, which attaches the
next. The speed therefore acts with at most one sample (20 ms) of delay: small against the
periods (0.39-0.85 s) and against a real rotor's own lag (a distance constant of a few metres).
The starting phase comes from the seed.

Fault target `anemometer` (`AnemometerFault`, switched at a scheduler event, in force from the
next 20 ms sample): "stall" stops the rotor (a seized bearing: no edges, the phase frozen);
"spurious" adds pulses of `spurious_width_s` at random instants, `spurious_rate_hz` on average
(Poisson; a bouncing reed contact or pickup on the long cable), on top of the true ones.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import Callable

from firmware_emu.devices.noise import sequential_generator
from firmware_emu.devices.params import DeviceParams, require
from firmware_emu.devices.truth_access import component_reader

__all__ = ["AnemometerParams", "Anemometer", "AnemometerFault", "TABLE_4_1", "PulseRate"]

# thesis table 4.1: (pulse period s, wind speed m/s)
TABLE_4_1 = ((0.85, 1.0), (0.68, 2.0), (0.55, 2.75), (0.51, 3.0), (0.45, 3.32), (0.39, 3.69))


@dataclass(frozen=True)
class AnemometerParams(DeviceParams):
    table: tuple[tuple[float, float], ...] = TABLE_4_1
    start_threshold_mps: float = 0.3         # below it the cups stand still
    pulse_high_fraction: float = 0.2         # share of a revolution the switch is closed
    update_interval_s: float = 0.02          # how often the speed is sampled

    def check(self, section: str) -> None:
        t = self.table
        require(section, "table", len(t) >= 2, "needs at least two (period_s, speed_mps) rows", t)
        for (p0, v0), (p1, v1) in zip(t, t[1:]):
            require(section, "table", p1 < p0 and v1 > v0 and p1 > 0,
                    "periods must fall and speeds rise from row to row", t)
        require(section, "start_threshold_mps", self.start_threshold_mps >= 0, "must be >= 0",
                self.start_threshold_mps)
        require(section, "pulse_high_fraction", 0 < self.pulse_high_fraction < 1,
                "must be between 0 and 1", self.pulse_high_fraction)
        require(section, "update_interval_s", self.update_interval_s > 0, "must be > 0",
                self.update_interval_s)


@dataclass(frozen=True)
class AnemometerFault(DeviceParams):
    mode: str = "stall"                      # "stall" | "spurious"
    spurious_rate_hz: float = 5.0
    spurious_width_s: float = 0.001

    def check(self, section: str) -> None:
        require(section, "mode", self.mode in ("stall", "spurious"), "must be stall or spurious",
                self.mode)
        require(section, "spurious_rate_hz", self.spurious_rate_hz > 0, "must be > 0",
                self.spurious_rate_hz)
        require(section, "spurious_width_s", 0 < self.spurious_width_s < 0.02,
                "must be in (0, 0.02) s", self.spurious_width_s)


class PulseRate:
    """Air speed (m/s) -> pulse frequency (Hz), piecewise linear in frequency (table 4.1)."""

    def __init__(self, params: AnemometerParams) -> None:
        self._v = [v for _, v in params.table]
        self._f = [1.0 / p for p, _ in params.table]
        self.threshold_mps = params.start_threshold_mps

    def frequency_hz(self, speed_mps: float) -> float:
        if speed_mps <= self.threshold_mps:
            return 0.0
        vs, fs = self._v, self._f
        i = bisect.bisect_right(vs, speed_mps)
        i = min(max(i, 1), len(vs) - 1)      # segment [i-1, i], or an end one to extrapolate
        df_dv = (fs[i] - fs[i - 1]) / (vs[i] - vs[i - 1])
        return max(0.0, fs[i - 1] + df_dv * (speed_mps - vs[i - 1]))

    def period_s(self, speed_mps: float) -> float | None:
        f = self.frequency_hz(speed_mps)
        return 1.0 / f if f > 0 else None


class Anemometer:
    def __init__(self, params: AnemometerParams = AnemometerParams(), seed: int = 0,
                 truth_at: Callable | None = None) -> None:
        if truth_at is None:
            raise ValueError("Anemometer: truth_at is required (a function t_s -> plant.Truth)")
        self.params = params
        self.truth_at = truth_at
        self._air_at = component_reader(truth_at, "air_velocity_gondola_body_mps")
        self.rate = PulseRate(params)
        self.phase_rev = float(sequential_generator(seed, "anemometer.phase").random())
        # the first threshold at or after the starting phase (see _threshold_phase)
        rev = math.floor(self.phase_rev)
        self._next_n = 2 * rev + (0 if self.phase_rev == rev
                                  else 1 if self.phase_rev - rev <= params.pulse_high_fraction
                                  else 2)
        self.pulses = 0                  # rising edges produced
        self._mcu = None
        self._f_hz = 0.0
        self._cycle = 0                  # cycle of the last sample
        self._level = 0
        self._level_true = 0             # the true rotor switch's level (for spurious pulses)
        self.fault: AnemometerFault | None = None
        self.spurious_pulses = 0
        self._fault_rng = sequential_generator(seed, "anemometer.fault")

    fault_settings = AnemometerFault

    def set_fault(self, fault: AnemometerFault | None, t_s: float) -> None:
        """Fault target `anemometer`: in force from the next sample (None: back to normal)."""
        self.fault = fault

    def speed_mps(self, t_s: float) -> float:
        ax, ay, _ = self._air_at(t_s)
        return math.hypot(ax, ay)

    def attach(self, mcu, start_cycle: int | None = None) -> "Anemometer":
        """Start sampling at `start_cycle` (default: now) and feed IC1."""
        self._mcu = mcu
        self._fcy = mcu.fcy_hz
        self._interval_cycles = max(1, round(self.params.update_interval_s * mcu.fcy_hz))
        c = mcu.sched.now if start_cycle is None else start_cycle
        self._cycle = c
        mcu.sched.at(c, self._sample)
        return self

    def _sample(self) -> None:
        mcu = self._mcu
        now = mcu.sched.now
        # advance the phase over the interval just ended at the rate found at its start
        self.phase_rev += self._f_hz * (now - self._cycle) / self._fcy
        self._cycle = now
        self._f_hz = self.rate.frequency_hz(self.speed_mps(now / self._fcy))
        end = now + self._interval_cycles
        fault = self.fault
        if fault is not None:
            if fault.mode == "stall":
                self._f_hz = 0.0
            else:
                self._spurious(now, end, fault)
                mcu.sched.at(end, self._sample)
                return
        if self._f_hz > 0.0:
            edges = self._edges(now, end)
            if edges:
                mcu.ic1.attach(iter(edges))
        mcu.sched.at(end, self._sample)

    def _spurious(self, start: int, end: int, fault: AnemometerFault) -> None:
        """The true edges of [start, end) with the spurious pulses laid over them (a pulse is a
        rising edge and a falling one `spurious_width_s` later; the line is the OR of both)."""
        true = self._edges(start, end) if self._f_hz > 0.0 else []
        extra = []
        rng = self._fault_rng
        n = int(rng.poisson(fault.spurious_rate_hz * (end - start) / self._fcy))
        width = max(1, round(fault.spurious_width_s * self._fcy))
        # each pulse ends inside the interval (the next sample attaches the next edges)
        for c in sorted(int(x) for x in rng.integers(start, end - width - 1, n)):
            extra.append((c, 1))
            extra.append((c + width, 0))
        self.spurious_pulses += n
        # the OR of two pulse trains: count the sources holding the line high
        events = sorted([(c, lv, 0) for c, lv in true] + [(c, lv, 1) for c, lv in extra])
        high = [self._level_true, 0]
        level = 1 if any(high) else 0
        out = []
        for c, lv, src in events:
            if src == 1:
                high[1] += 1 if lv else -1
            else:
                high[0] = lv
            new = 1 if high[0] or high[1] > 0 else 0
            if new != level:
                out.append((c, new))
                level = new
        self._level_true = high[0]
        if out:
            self._mcu.ic1.attach(iter(out))

    def _threshold_phase(self, n: int) -> float:
        """Phase of threshold n: even n = rising edge at revolution n/2, odd = its falling edge."""
        return n // 2 + (self.params.pulse_high_fraction if n & 1 else 0.0)

    def _edges(self, start: int, end: int) -> list[tuple[int, int]]:
        """The (cycle, level) edges in [start, end) at the current frequency.

        Thresholds are counted (`_next_n`), so an edge is never given twice even when rounding
        puts one at the very end of an interval and the phase sum just short of it.
        """
        out = []
        cycles_per_rev = self._fcy / self._f_hz
        phase = self.phase_rev
        n = self._next_n
        while True:
            c = start + max(0, math.ceil((self._threshold_phase(n) - phase) * cycles_per_rev))
            if c >= end:
                break
            level = 0 if n & 1 else 1
            out.append((c, level))
            self._level_true = level
            self.pulses += level
            n += 1
        self._next_n = n
        return out
