"""What the bench asks of a board (the devices and firmware of one run), with defaults, so the
bench calls every method and probes nothing (python-can's BusABC is the model). The gondola's
board is board_assembly.GondolaBoard; tests bring stand-ins.

    thrust_n(t_s)                      (motor 1, motor 2) thrust in N: must be given
    fault_targets                      the names `[[faults.events]]` may use (default none)
    check_fault(target, settings, label)   refuse bad settings at load (ScenarioError naming
                                       label.key); default: any settings
    plans_faults                       True: the bench hands over each event's whole window at
                                       start-up (schedule_fault); False (default): it calls
                                       set_fault(target, settings | None, t_s) at each instant
    firmware                           the firmware object (boot_count, counters_since_power_on,
                                       for the link tally across resets), or None
    uplink_listeners()                 the list the firmware's uplink parser calls with each
                                       packet it accepts (the trust audit), or None
    stats()                            the board's part of summary.json
    close()                            at the end of the run
"""
from __future__ import annotations

__all__ = ["Board"]


class Board:
    fault_targets: tuple[str, ...] = ()
    plans_faults = False
    firmware = None

    def thrust_n(self, t_s: float) -> tuple[float, float]:
        raise NotImplementedError(f"{type(self).__name__}.thrust_n")

    def check_fault(self, target: str, settings: dict, label: str) -> None:
        pass

    def schedule_fault(self, target: str, settings: dict, at_s: float, until_s: float | None) -> None:
        raise NotImplementedError(f"{type(self).__name__} plans_faults but has no schedule_fault")

    def set_fault(self, target: str, settings: dict | None, t_s: float) -> None:
        raise NotImplementedError(f"{type(self).__name__} has fault target {target!r} but no set_fault")

    def uplink_listeners(self) -> list | None:
        return None

    def stats(self) -> dict:
        return {}

    def close(self) -> None:
        pass
