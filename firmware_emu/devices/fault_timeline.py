"""When a device's fault is in force, for devices whose outputs are pure functions of time.

The bench switches faults at scheduler events (whole cycles, docs/faults.md); the analog
sensors are evaluated by the ADC at its hold instants, which need not be the cycle the switch
ran at, so those devices keep the switches as a timeline and look the fault up by the time they
are asked about: `set(fault | None, t_s)` appends (times never go back), `at(t_s)` gives
(fault, start_s) in force at t_s, (None, 0.0) when none is.
"""
from __future__ import annotations

import bisect

__all__ = ["FaultTimeline"]


class FaultTimeline:
    __slots__ = ("_starts", "_faults")

    def __init__(self) -> None:
        self._starts: list[float] = []
        self._faults: list = []

    def __bool__(self) -> bool:
        return bool(self._starts)

    def set(self, fault, t_s: float) -> None:
        if self._starts and t_s < self._starts[-1]:
            raise ValueError(f"fault switched at {t_s} s, before the previous switch at {self._starts[-1]} s")
        self._starts.append(t_s)
        self._faults.append(fault)

    def at(self, t_s: float):
        i = bisect.bisect_right(self._starts, t_s) - 1
        if i < 0 or self._faults[i] is None:
            return None, 0.0
        return self._faults[i], self._starts[i]
