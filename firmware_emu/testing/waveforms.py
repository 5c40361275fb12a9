"""Pins, peripheral events and intervals of a trace as numpy arrays (trace_query.Trace).

    pwm = trace.pin("PWM1H")
    pwm.rises, pwm.falls
    starts, widths = pwm.pulses()           # each high pulse: its rise and its length (cycles)
    pwm.level_at(cycles)

    oerr = trace.events("UART2.OERR")       # EventSeries: .cycles, .values
    uart2 = trace.peripheral("UART2")       # .flags {"U2RX": FlagSeries, ...}, .events {"OERR": ...}
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["PinWaveform", "EventSeries", "FlagSeries", "Peripheral", "Intervals"]


class PinWaveform:
    def __init__(self, pin, cycles, levels, initial=0):
        self.pin = pin
        c = np.asarray(cycles, dtype=np.int64)
        lv = np.asarray(levels, dtype=np.int64)
        # keep the changes only (a trace may repeat a level: IC1 is recorded at every drive)
        prev = np.concatenate([[initial], lv[:-1]]) if len(lv) else lv
        keep = lv != prev
        self.cycles = c[keep]
        self.levels = lv[keep]
        self.initial = initial

    @property
    def rises(self):
        return self.cycles[self.levels == 1]

    @property
    def falls(self):
        return self.cycles[self.levels == 0]

    def pulses(self, level=1):
        """(starts, widths) of each complete pulse at `level` (a last one still open is left out)."""
        starts = self.cycles[self.levels == level]
        ends = self.cycles[self.levels != level]
        k = np.searchsorted(ends, starts, "right")
        ok = k < len(ends)
        return starts[ok], ends[k[ok]] - starts[ok]

    def level_at(self, cycles):
        c = np.asarray(cycles)
        k = np.searchsorted(self.cycles, c, "right") - 1
        return np.where(k >= 0, self.levels[np.maximum(k, 0)], self.initial)

    def __repr__(self):
        return f"<PinWaveform {self.pin}: {len(self.cycles)} changes>"


@dataclass
class EventSeries:
    name: str
    cycles: np.ndarray
    values: np.ndarray

    def __len__(self):
        return len(self.cycles)


@dataclass
class FlagSeries:
    source: str
    rises: np.ndarray
    clears: np.ndarray
    missed: np.ndarray


@dataclass
class Peripheral:
    name: str
    flags: dict = field(default_factory=dict)      # source -> FlagSeries
    events: dict = field(default_factory=dict)     # event -> EventSeries (register events)


@dataclass
class Intervals:
    """[start, end) intervals in cycles, with a label each (busy-waits: what was waited for)."""
    starts: np.ndarray
    ends: np.ndarray
    labels: np.ndarray = None

    def __len__(self):
        return len(self.starts)

    @property
    def lengths(self):
        return self.ends - self.starts

    @property
    def total(self):
        return int(self.lengths.sum())
