"""Yaw-rate gyro, ADXRS150 class (thesis 3.2.8): rate and temperature outputs to the ADC.

Transfer functions (docs/architecture.md "Sensors", ADXRS150 data sheet):
    rate:        V = 2.50 + 0.0125 (r_dps + bias_dps + tempco (T - 25) + noise)
    temperature: V = 2.50 + 0.0084 (T_C - 25) + noise
with r the body z rate (+ = nose turning clockwise seen from above). The rate output is clipped
to the part's output swing. Noise: the ADXRS150's 0.05 deg/s/sqrt(Hz) over a 40 Hz output filter
is 0.05 sqrt(40 pi / 2) = 0.40 deg/s rms, held over cells of 1 / (2 x 40 Hz) = 12.5 ms, so the
firmware's 5 ms samples are correlated as a filtered output's are (averaging 4 of them does
not divide the noise by 2). The thesis found this noise "substantial at low yaw-rates" (3.2.8).
Both outputs are pure functions of time (the ADC evaluates them at its hold instants).
Fault target `gyro` (analog_fault.py: bias step, drift, saturation, disconnected) acts on the
rate output, by the time asked about (fault_timeline.py).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from firmware_emu import board
from firmware_emu.devices.analog_fault import AnalogFault
from firmware_emu.devices.fault_timeline import FaultTimeline
from firmware_emu.devices.noise import GridNoise
from firmware_emu.devices.params import DeviceParams, require
from firmware_emu.devices.truth_access import component_reader

__all__ = ["GyroParams", "Gyro"]

_degrees = math.degrees


@dataclass(frozen=True)
class GyroParams(DeviceParams):
    zero_v: float = 2.50                      # null output
    sensitivity_v_per_dps: float = 0.0125     # 12.5 mV per deg/s
    bias_dps: float = 0.0                     # null offset the calibration does not know
    bias_tempco_dps_per_c: float = 0.0        # null drift with temperature
    noise_dps: float = 0.40                   # rms at the output, see the module docstring
    bandwidth_hz: float = 40.0                # output filter
    output_min_v: float = 0.25                # output swing (rail margins)
    output_max_v: float = 4.75
    temperature_c: float = 25.0               # the gyro's die temperature (constant)
    temperature_zero_v: float = 2.50
    temperature_zero_c: float = 25.0
    temperature_sensitivity_v_per_c: float = 0.0084
    temperature_noise_v: float = 0.002

    def check(self, section: str) -> None:
        require(section, "sensitivity_v_per_dps", self.sensitivity_v_per_dps > 0, "must be > 0",
                self.sensitivity_v_per_dps)
        require(section, "noise_dps", self.noise_dps >= 0, "must be >= 0", self.noise_dps)
        require(section, "bandwidth_hz", self.bandwidth_hz > 0, "must be > 0", self.bandwidth_hz)
        require(section, "output_max_v", self.output_max_v > self.output_min_v,
                "must be above output_min_v", self.output_max_v)
        require(section, "temperature_noise_v", self.temperature_noise_v >= 0, "must be >= 0",
                self.temperature_noise_v)


class Gyro:
    """Two analog outputs: `rate_volts(t_s)` (AN0) and `temperature_volts(t_s)` (AN4)."""

    def __init__(self, params: GyroParams = GyroParams(), seed: int = 0,
                 truth_at: Callable | None = None) -> None:
        if truth_at is None:
            raise ValueError("Gyro: truth_at is required (a function t_s -> plant.Truth)")
        self.params = p = params
        self.truth_at = truth_at
        self._yaw_rate_at = component_reader(truth_at, "rates_body_rps", 2)   # r, rad/s
        cell_s = 1.0 / (2.0 * p.bandwidth_hz)
        self._rate_noise = GridNoise(seed, "gyro.rate", p.noise_dps, cell_s)
        self._temp_noise = GridNoise(seed, "gyro.temperature", p.temperature_noise_v, cell_s)
        # everything but the true rate and the noise, in deg/s
        self._offset_dps = p.bias_dps + p.bias_tempco_dps_per_c * (p.temperature_c - 25.0)
        # the transfer functions' constants, read once (the ADC asks 200 times a second each);
        # the temperature output's noise-free part is a constant (the die temperature is)
        self._k = (p.zero_v, p.sensitivity_v_per_dps, self._offset_dps, p.output_min_v, p.output_max_v)
        self._temperature_v = (p.temperature_zero_v
                               + p.temperature_sensitivity_v_per_c * (p.temperature_c - p.temperature_zero_c))
        self.faults = FaultTimeline()

    fault_settings = AnalogFault

    def set_fault(self, fault: AnalogFault | None, t_s: float) -> None:
        """Fault target `gyro`: `fault` on the rate output from t_s (None: back to normal)."""
        self.faults.set(fault, t_s)

    def rate_volts(self, t_s: float) -> float:
        zero, sens, offset, lo, hi = self._k
        v = zero + sens * (_degrees(self._yaw_rate_at(t_s)) + offset + self._rate_noise.value(t_s))
        if self.faults:
            fault, start_s = self.faults.at(t_s)
            if fault is not None:
                return fault.volts(v, t_s - start_s, sens, lo, hi)
        return min(max(v, lo), hi)

    def temperature_volts(self, t_s: float) -> float:
        return self._temperature_v + self._temp_noise.value(t_s)

    def attach(self, mcu, rate_channel: int = board.ADC_GYRO_RATE,
               temperature_channel: int = board.ADC_GYRO_TEMP) -> "Gyro":
        mcu.adc.attach(rate_channel, self.rate_volts)
        mcu.adc.attach(temperature_channel, self.temperature_volts)
        return self
