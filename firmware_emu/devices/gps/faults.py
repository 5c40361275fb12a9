"""Fault target `gps`: what the receiver (receiver.py) does wrong while the fault is in force.

    [[faults.events]]
    target = "gps"
    at_s = 20.0
    until_s = 30.0
    mode = "outage"             # outage | no_fix | jump | drift | corrupt | drop | reset

- "outage": no bytes at all (an antenna cable or the receiver's output gone); epochs go on
  inside the receiver.
- "no_fix": bytes flow, the fix is lost (sky blocked): NAV-SOL gpsFix = `fix_type` (0 no fix,
  1 dead reckoning only) with gpsfixOK clear, numSV falling from the receiver's `num_sv` by
  `sv_loss_per_s` down to `min_num_sv`; the position and velocity fields read as before a first
  fix (navigation.py: zero, accuracies at their maximum).
- "jump": the solution's position moves by `jump_ned_m` (north, east, down, metres) and its
  velocity by `velocity_jump_ned_mps` at once (a multipath glitch); "drift": it walks away at
  `drift_ned_mps` from the fault's start (a slow glitch, the kind a plausibility check on
  speed cannot see). Both end when the fault does.
- "corrupt": each data bit the receiver sends on UART2 flipped with probability
  `bit_error_rate`; "drop": each byte lost with `drop_probability` (a bad connector). Seeded
  from the scenario's seed (device name "gps").
- "reset": the receiver restarts at the instant (a brown-out of its own supply, its watchdog):
  back to its power-on configuration, its port at `baud` (0 = the [gps] section's `baud`, the
  configuration it keeps in flash; 9600 models a receiver that lost it, the u-blox factory
  default [check]), no output for its `boot_time_s`, and no fix again until
  `time_to_first_fix_s` after the restart (its clock, iTOW, runs on). `until_s` only ends the
  window: the receiver recovers by itself, or (at another baud) not at all, since this
  firmware, like the thesis's, never configures the receiver.
"""
from __future__ import annotations

from dataclasses import dataclass

from firmware_emu.devices.gps.params import SUPPORTED_BAUDS
from firmware_emu.devices.params import DeviceParams, require

__all__ = ["GpsFault", "GPS_FAULT_MODES"]

GPS_FAULT_MODES = ("outage", "no_fix", "jump", "drift", "corrupt", "drop", "reset")


@dataclass(frozen=True)
class GpsFault(DeviceParams):
    mode: str = "outage"
    fix_type: int = 0
    min_num_sv: int = 2
    sv_loss_per_s: float = 1.0
    jump_ned_m: tuple[float, float, float] = (50.0, 0.0, 0.0)
    velocity_jump_ned_mps: tuple[float, float, float] = (0.0, 0.0, 0.0)
    drift_ned_mps: tuple[float, float, float] = (0.5, 0.0, 0.0)
    bit_error_rate: float = 1e-3
    drop_probability: float = 0.05
    baud: int = 0

    def check(self, section: str) -> None:
        require(section, "mode", self.mode in GPS_FAULT_MODES,
                f"must be one of {', '.join(GPS_FAULT_MODES)}", self.mode)
        require(section, "fix_type", self.fix_type in (0, 1), "must be 0 (no fix) or 1 (dead reckoning)",
                self.fix_type)
        require(section, "min_num_sv", 0 <= self.min_num_sv <= 255, "must be 0..255", self.min_num_sv)
        require(section, "sv_loss_per_s", self.sv_loss_per_s >= 0, "must be >= 0", self.sv_loss_per_s)
        for name in ("jump_ned_m", "velocity_jump_ned_mps", "drift_ned_mps"):
            v = getattr(self, name)
            require(section, name, all(abs(x) < 1e6 for x in v), "must be three finite numbers below 1e6", v)
        require(section, "bit_error_rate", 0 < self.bit_error_rate <= 1, "must be a probability in (0, 1]",
                self.bit_error_rate)
        require(section, "drop_probability", 0 < self.drop_probability <= 1,
                "must be a probability in (0, 1]", self.drop_probability)
        require(section, "baud", self.baud == 0 or self.baud in SUPPORTED_BAUDS,
                f"must be 0 (the configured baud) or one of {', '.join(map(str, SUPPORTED_BAUDS))}",
                self.baud)
