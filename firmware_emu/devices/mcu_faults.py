"""Fault target `mcu`: a reset of the dsPIC30F4011 at an instant (DS70135 sec 20).

    [[faults.events]]
    target = "mcu"
    at_s = 20.0                 # the instant (any cycle: mid-ISR if an ISR runs then)
    mode = "brown_out"          # brown_out | watchdog

- "brown_out": VDD dips below the brown-out threshold and comes back: a BOR reset, RCON.BOR set,
  the sticky bits the firmware has not cleared kept (mcu/reset.py). The dip itself is not
  modelled (the MCU restarts at once, as with `startup_delay_cycles` = 0), and the rest of the
  board is taken to ride through it [check]: the thesis does not give the gondola's supply.
- "watchdog": a WDT time-out now, as if the firmware had stopped clearing the watchdog (RCON.WDTO).
Either is one instant: `until_s`, if given, only ends the fault's window (the campaign's).
Which routine the reset cut short is recorded (`resets`: time, cause, routine) for the tests.
"""
from __future__ import annotations

from dataclasses import dataclass

from firmware_emu.devices.params import DeviceParams, require

__all__ = ["McuFault", "McuResetInjector"]

_CAUSE = {"brown_out": "BOR", "watchdog": "WDT"}


@dataclass(frozen=True)
class McuFault(DeviceParams):
    mode: str = "brown_out"

    def check(self, section: str) -> None:
        require(section, "mode", self.mode in _CAUSE, "must be brown_out or watchdog", self.mode)


class McuResetInjector:
    """The `mcu` target's device: the board's supply monitor and the watchdog, on demand."""

    fault_settings = McuFault

    def __init__(self, mcu) -> None:
        self.mcu = mcu
        self.resets: list[dict] = []

    def set_fault(self, fault: McuFault | None, t_s: float) -> None:
        if fault is None:
            return                       # an instant: nothing to switch off
        stack = self.mcu.cpu.stack
        top = stack[-1].source.name if stack and stack[-1].source is not None else "main"
        self.resets.append({"t_s": t_s, "cause": _CAUSE[fault.mode], "routine": top})
        self.mcu.reset(_CAUSE[fault.mode])
