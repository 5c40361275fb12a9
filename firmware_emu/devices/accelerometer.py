"""Two-axis accelerometer at the gondola (thesis 3.2.9): specific force along body x and y.

V = 2.50 + 0.27 (f / g + bias_g + noise_g) per axis (docs/architecture.md "Sensors"), f the
specific force at the gondola from the plant's truth (level at rest: f = (0, 0, -g), so both axes
read 2.50 V; nose up by theta: fx = g sin theta). About 55 ADC codes per g, as the thesis's
512 -> 567 says. Noise 2 mg rms (an ADXL-class 200 ug/sqrt(Hz) over a 50 Hz filter, rounded up),
below one ADC code (18 mg): the ADC's quantisation dominates. Outputs clip at the supply rails.
Fault target `accelerometer` (analog_fault.py; `axis` picks x, y or both), by the time asked about.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from firmware_emu import board
from firmware_emu.devices.analog_fault import AnalogFault
from firmware_emu.devices.fault_timeline import FaultTimeline
from firmware_emu.devices.noise import GridNoise
from firmware_emu.devices.params import DeviceParams, require
from firmware_emu.devices.truth_access import component_reader

__all__ = ["AccelerometerParams", "Accelerometer"]


@dataclass(frozen=True)
class AccelerometerParams(DeviceParams):
    zero_v: float = 2.50
    sensitivity_v_per_g: float = 0.27
    gravity_mps2: float = 9.81               # the g the calibration divides by
    bias_x_g: float = 0.0
    bias_y_g: float = 0.0
    noise_g: float = 0.002                   # rms per axis
    bandwidth_hz: float = 50.0
    output_min_v: float = 0.0
    output_max_v: float = 5.0

    def check(self, section: str) -> None:
        require(section, "sensitivity_v_per_g", self.sensitivity_v_per_g > 0, "must be > 0",
                self.sensitivity_v_per_g)
        require(section, "gravity_mps2", self.gravity_mps2 > 0, "must be > 0", self.gravity_mps2)
        require(section, "noise_g", self.noise_g >= 0, "must be >= 0", self.noise_g)
        require(section, "bandwidth_hz", self.bandwidth_hz > 0, "must be > 0", self.bandwidth_hz)
        require(section, "output_max_v", self.output_max_v > self.output_min_v,
                "must be above output_min_v", self.output_max_v)


class Accelerometer:
    """`x_volts(t_s)` (AN1, forward) and `y_volts(t_s)` (AN2, starboard), pure functions of t."""

    def __init__(self, params: AccelerometerParams = AccelerometerParams(), seed: int = 0,
                 truth_at: Callable | None = None) -> None:
        if truth_at is None:
            raise ValueError("Accelerometer: truth_at is required (a function t_s -> plant.Truth)")
        self.params = p = params
        self.truth_at = truth_at
        self._fx_at = component_reader(truth_at, "specific_force_gondola_mps2", 0)
        self._fy_at = component_reader(truth_at, "specific_force_gondola_mps2", 1)
        cell_s = 1.0 / (2.0 * p.bandwidth_hz)
        self._noise_x = GridNoise(seed, "accelerometer.x", p.noise_g, cell_s)
        self._noise_y = GridNoise(seed, "accelerometer.y", p.noise_g, cell_s)
        # the transfer function's constants, read once (the ADC asks 400 times a second)
        self._k = (p.zero_v, p.sensitivity_v_per_g, p.gravity_mps2, p.output_min_v, p.output_max_v)
        self.faults = FaultTimeline()

    fault_settings = AnalogFault

    def set_fault(self, fault: AnalogFault | None, t_s: float) -> None:
        """Fault target `accelerometer`: `fault` on the axis it names from t_s (None: normal)."""
        self.faults.set(fault, t_s)

    def _faulty(self, v: float, t_s: float, axis: str) -> float:
        fault, start_s = self.faults.at(t_s)
        _, sens, _, lo, hi = self._k
        if fault is not None and fault.axis in (axis, "both"):
            return fault.volts(v, t_s - start_s, sens, lo, hi)
        return min(max(v, lo), hi)

    def x_volts(self, t_s: float) -> float:
        zero, sens, g, lo, hi = self._k
        v = zero + sens * (self._fx_at(t_s) / g + self.params.bias_x_g + self._noise_x.value(t_s))
        if self.faults:
            return self._faulty(v, t_s, "x")
        return min(max(v, lo), hi)

    def y_volts(self, t_s: float) -> float:
        zero, sens, g, lo, hi = self._k
        v = zero + sens * (self._fy_at(t_s) / g + self.params.bias_y_g + self._noise_y.value(t_s))
        if self.faults:
            return self._faulty(v, t_s, "y")
        return min(max(v, lo), hi)

    def attach(self, mcu, x_channel: int = board.ADC_ACCEL_X,
               y_channel: int = board.ADC_ACCEL_Y) -> "Accelerometer":
        mcu.adc.attach(x_channel, self.x_volts)
        mcu.adc.attach(y_channel, self.y_volts)
        return self
