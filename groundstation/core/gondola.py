"""The gondola's own counters, totalled by the station across the gondola's resets.

The IMU packet carries the firmware's counters since its last reset (`cmd_good`, `cmd_bad`,
`gps_good`, `gps_bad`, 16 bits, wrapping; `uart_overruns`, saturating at 255). A PIC reset (a
brown-out, the watchdog, the operator's RESET_PIC) starts them from 0 again; the station's
tally does not: it adds each stretch between resets, the counts' steps modulo their width, and
after a reset the new counts, so its totals are the gondola's counts since the station first
heard it, whatever resets came between.

A reset is the plausibility checks' verdict "reset" (groundstation/plausibility.py), or, after a
"resync" (a reset whose first packets were lost), the tick or a counter going back; without the
checks, the tick going back. The steps are added up every `FOLD_PACKETS` packets and when asked for: in 20 s no
counter can move by half its 16-bit range (the checks bound them: 960 rejected UBX frames a
second at most), so no wrap is missed, and the per-packet cost is a comparison.
The per-packet latches (`uart_overrun`, `tick_overrun`) are counted too.
"""
from __future__ import annotations

from typing import Any, Mapping

from protocol.link import RESET_CAUSES

from groundstation.core.status import LATCHED

WRAPPING = ("cmd_good", "cmd_bad", "gps_good", "gps_bad")
COUNTERS = WRAPPING + ("uart_overruns",)
FOLD_PACKETS = 1000         # 20 s of IMU packets
LATCHED_MASK = sum(mask for mask, _ in LATCHED)


class GondolaTally:
    def __init__(self) -> None:
        self._folded: dict[str, int] = dict.fromkeys(COUNTERS, 0)
        self.latched: dict[str, int] = {name: 0 for _, name in LATCHED}
        self.resets = 0              # resets seen after the first packet
        self.reset_cause: str | None = None
        self._ref: Mapping[str, Any] | None = None    # where the folded totals stand
        self._last: Mapping[str, Any] | None = None
        self._unfolded = 0

    def on_imu(self, f: Mapping[str, Any], verdict: str | None = None) -> bool:
        """One accepted IMU packet and the checks' verdict on it (None: no checks); True if it
        is the first after a reset."""
        status = f["status"]
        if status & LATCHED_MASK:
            for mask, name in LATCHED:
                if status & mask:
                    self.latched[name] += 1
        last, self._last = self._last, f
        if last is None:
            self.reset_cause = RESET_CAUSES[f["reset_cause"]]
            for name in COUNTERS:
                self._folded[name] = f[name]
            self._ref = f
            return False
        if verdict == "ok":
            reset = False
        elif verdict == "reset":
            reset = True
        else:                       # no checks, or a resync: did the gondola start again?
            reset = not 0 < (f["tick"] - last["tick"]) & 0xFFFF < 0x8000
            if not reset and verdict == "resync":
                reset = (f["uart_overruns"] < last["uart_overruns"]
                         or any((f[name] - last[name]) & 0xFFFF >= 0x8000 for name in WRAPPING))
        if reset:
            self._fold(last)
            self.resets += 1
            self.reset_cause = RESET_CAUSES[f["reset_cause"]]
            for name in COUNTERS:
                self._folded[name] += f[name]
            self._ref = f
            return True
        self._unfolded += 1
        if self._unfolded >= FOLD_PACKETS:
            self._fold(f)
        return False

    def _fold(self, upto: Mapping[str, Any]) -> None:
        ref, folded = self._ref, self._folded
        if ref is None or upto is ref:
            return
        for name in WRAPPING:
            folded[name] += (upto[name] - ref[name]) & 0xFFFF
        folded["uart_overruns"] += max(0, upto["uart_overruns"] - ref["uart_overruns"])
        self._ref = upto
        self._unfolded = 0

    @property
    def totals(self) -> dict[str, int]:
        """Each counter's total since the station first heard the gondola."""
        if self._last is not None:
            self._fold(self._last)
        return dict(self._folded)
