"""Electronic wind vane (thesis 3.2.5, 6.1): the wind's from-direction as a voltage.

V = 5.0 x from_deg / 360 (docs/architecture.md "Sensors"). Mounts:
- "ground" (default; thesis 6.1: the vane was moved to the ground and wired to the gondola by a
  long cable): the direction the wind at the ground station blows from, degrees from north
  (`Truth.wind_ground_ned_mps`). The cable picks up noise (6.1 blames it for the poor accuracy):
  white noise of `cable_noise_v` rms (50 mV = 3.6 deg, 10 ADC codes) over a 500 Hz band, plus an
  optional hum (`hum_v` at `hum_hz`).
- "gondola": on the gondola, reading the air's from-direction relative to the nose, clockwise
  (`Truth.air_velocity_gondola_body_mps`): 0 = air coming from straight ahead.
The vane itself is ideal (no inertia): it follows every gust, so a gusty wind spins it as the
thesis saw (6.1). In a dead calm it rests at `calm_from_deg`. The noise is additive on the wire,
so near north it can push the reading past 0 V or 5 V, where the ADC clips.

Fault target `wind_vane` (`WindVaneFault`, by the time asked about): "stuck" holds the output
at the voltage it had when the fault began (the vane's electronics latched, or the signal wire
shorted onto a steady voltage); with `keep_cable_noise` the vane holds its direction but the
cable's noise stays on top (a seized bearing on the noisy cable: then the ground station's
stuck check, an unchanged code, cannot see it). "noisy" adds `noise_v` rms more white noise
over `noise_bandwidth_hz` (a damaged cable screen or a loose connector).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Literal

from firmware_emu import board
from firmware_emu.devices.fault_timeline import FaultTimeline
from firmware_emu.devices.noise import GridNoise
from firmware_emu.devices.params import DeviceParams, require
from firmware_emu.devices.truth_access import component_reader

__all__ = ["WindVaneParams", "WindVane", "WindVaneFault", "from_direction_deg"]

_CALM_MPS = 1e-9


def from_direction_deg(north_mps: float, east_mps: float, calm_deg: float = 0.0) -> float:
    """The direction (degrees from north, clockwise, [0, 360)) a flow (north, east) comes from."""
    if math.hypot(north_mps, east_mps) < _CALM_MPS:
        return calm_deg % 360.0
    return math.degrees(math.atan2(-east_mps, -north_mps)) % 360.0


@dataclass(frozen=True)
class WindVaneParams(DeviceParams):
    mount: Literal["ground", "gondola"] = "ground"
    full_scale_v: float = 5.0                # at 360 deg
    cable_noise_v: float = 0.05              # rms
    noise_bandwidth_hz: float = 500.0
    hum_v: float = 0.0                       # amplitude of mains pickup
    hum_hz: float = 50.0
    calm_from_deg: float = 0.0

    def check(self, section: str) -> None:
        require(section, "full_scale_v", self.full_scale_v > 0, "must be > 0", self.full_scale_v)
        require(section, "cable_noise_v", self.cable_noise_v >= 0, "must be >= 0", self.cable_noise_v)
        require(section, "noise_bandwidth_hz", self.noise_bandwidth_hz > 0, "must be > 0",
                self.noise_bandwidth_hz)
        require(section, "hum_v", self.hum_v >= 0, "must be >= 0", self.hum_v)


@dataclass(frozen=True)
class WindVaneFault(DeviceParams):
    mode: Literal["stuck", "noisy"] = "stuck"
    keep_cable_noise: bool = False           # stuck: the cable's noise stays on the held direction
    noise_v: float = 0.5                     # noisy: rms, on top of the cable's own
    noise_bandwidth_hz: float = 500.0

    def check(self, section: str) -> None:
        require(section, "noise_v", self.noise_v > 0, "must be > 0", self.noise_v)
        require(section, "noise_bandwidth_hz", self.noise_bandwidth_hz > 0, "must be > 0",
                self.noise_bandwidth_hz)


class WindVane:
    """`volts(t_s)` for AN3, a pure function of time."""

    def __init__(self, params: WindVaneParams = WindVaneParams(), seed: int = 0,
                 truth_at: Callable | None = None) -> None:
        if truth_at is None:
            raise ValueError("WindVane: truth_at is required (a function t_s -> plant.Truth)")
        self.params = p = params
        self.truth_at = truth_at
        # ground: the wind at the ground station (NED); gondola: the air at the gondola (body axes)
        self._flow_at = component_reader(truth_at, "wind_ground_ned_mps" if p.mount == "ground"
                                         else "air_velocity_gondola_body_mps")
        self._noise = GridNoise(seed, "wind_vane.cable", p.cable_noise_v,
                                1.0 / (2.0 * p.noise_bandwidth_hz))
        self._hum_w = 2.0 * math.pi * p.hum_hz
        self._seed = seed
        self.faults = FaultTimeline()
        self._fault_noise: dict = {}         # fault -> its GridNoise
        self._stuck_deg: dict[float, float] = {}   # stuck fault's start -> the direction it holds
        self._stuck_v: dict[float, float] = {}     # ... and the voltage

    fault_settings = WindVaneFault

    def set_fault(self, fault: WindVaneFault | None, t_s: float) -> None:
        """Fault target `wind_vane` from t_s (None: back to normal); called at t_s."""
        if fault is not None and fault.mode == "stuck":
            self._stuck_deg[t_s] = self.direction_deg(t_s)
            self._stuck_v[t_s] = self.volts(t_s)
        self.faults.set(fault, t_s)

    def direction_deg(self, t_s: float) -> float:
        """What the vane points at (before the cable): degrees in [0, 360)."""
        # ground: (north, east); gondola: body axes, x forward, y starboard, where the same
        # formula gives "from, clockwise from the nose"
        a, b, _ = self._flow_at(t_s)
        return from_direction_deg(a, b, self.params.calm_from_deg)

    def volts(self, t_s: float) -> float:
        p = self.params
        if self.faults:
            return self._faulty_volts(t_s)
        a, b, _ = self._flow_at(t_s)              # direction_deg's body (200 calls a second)
        v = p.full_scale_v * from_direction_deg(a, b, p.calm_from_deg) / 360.0 + self._noise.value(t_s)
        if p.hum_v:
            v += p.hum_v * math.sin(self._hum_w * t_s)
        return v

    def _faulty_volts(self, t_s: float) -> float:
        p = self.params
        fault, start_s = self.faults.at(t_s)
        if fault is not None and fault.mode == "stuck":
            if not fault.keep_cable_noise:
                return self._stuck_v[start_s]
            direction = self._stuck_deg[start_s]
        else:
            direction = self.direction_deg(t_s)
        v = p.full_scale_v * direction / 360.0 + self._noise.value(t_s)
        if fault is not None and fault.mode == "noisy":
            noise = self._fault_noise.get(fault)
            if noise is None:
                noise = self._fault_noise[fault] = GridNoise(
                    self._seed, "wind_vane.fault", fault.noise_v, 1.0 / (2.0 * fault.noise_bandwidth_hz))
            v += noise.value(t_s)
        if p.hum_v:
            v += p.hum_v * math.sin(self._hum_w * t_s)
        return v

    def attach(self, mcu, channel: int = board.ADC_WIND_VANE) -> "WindVane":
        mcu.adc.attach(channel, self.volts)
        return self
