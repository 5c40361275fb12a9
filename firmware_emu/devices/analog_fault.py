"""Faults of an analog sensor output (gyro, accelerometer): fault targets `gyro`, `accelerometer`.

    [[faults.events]]
    target = "gyro"
    at_s = 20.0
    until_s = 30.0
    mode = "bias_step"       # bias_step | drift | saturate | disconnected
    bias = 5.0               # bias_step: in the sensor's unit (gyro deg/s, accelerometer g)
    drift_per_s = 0.5        # drift: the bias grows by this per second from the fault's start
    rail = "high"            # saturate: the output sits at its swing's "high" or "low" limit
    disconnected_v = 0.0     # disconnected: the ADC pin's voltage with the sensor gone
    axis = "both"            # accelerometer only: "x", "y" or "both"

What each does to the output voltage V (the sensor's own transfer function, docs/devices.md):
bias_step adds `bias x sensitivity`; drift adds `drift_per_s x (t - start) x sensitivity`; both
are clipped to the output swing as the part's output is. saturate holds the output at
`output_max_v` (high) or `output_min_v` (low): what a shorted or latched-up part gives.
disconnected puts `disconnected_v` on the pin (0 V: the input's pull-down, a broken wire or a
dead supply [check]: the gondola board's input network is not in the thesis), unclipped.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from firmware_emu.devices.params import DeviceParams, require

__all__ = ["AnalogFault"]


@dataclass(frozen=True)
class AnalogFault(DeviceParams):
    mode: Literal["bias_step", "drift", "saturate", "disconnected"] = "bias_step"
    bias: float = 0.0
    drift_per_s: float = 0.0
    rail: Literal["high", "low"] = "high"
    disconnected_v: float = 0.0
    axis: Literal["x", "y", "both"] = "both"

    def check(self, section: str) -> None:
        require(section, "bias", self.mode != "bias_step" or self.bias != 0,
                "must be non-zero for mode bias_step", self.bias)
        require(section, "drift_per_s", self.mode != "drift" or self.drift_per_s != 0,
                "must be non-zero for mode drift", self.drift_per_s)
        require(section, "disconnected_v", 0.0 <= self.disconnected_v <= 5.0,
                "must be a pin voltage in 0..5 V", self.disconnected_v)

    def volts(self, v: float, since_s: float, volts_per_unit: float, v_min: float,
              v_max: float) -> float:
        """The output `v` (before clipping) as this fault makes it, clipped where the part clips."""
        mode = self.mode
        if mode == "bias_step":
            v += self.bias * volts_per_unit
        elif mode == "drift":
            v += self.drift_per_s * since_s * volts_per_unit
        elif mode == "saturate":
            return v_max if self.rail == "high" else v_min
        else:
            return self.disconnected_v
        return min(max(v, v_min), v_max)
