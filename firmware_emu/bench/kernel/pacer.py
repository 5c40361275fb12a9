"""Real-time mode: lock virtual time to the wall clock. The only code of the bench that reads
the wall clock (`WallClock`); everything else runs on virtual time.

The bench runs in slices of virtual time (default 2 ms). Before it runs the slice that ends at
virtual time v, `Pacer.wait_until(v)` waits until the wall clock reaches the instant due for v,

    due(v) = anchor_wall + (v - anchor_virtual) / speed,

so nothing is emitted before its virtual time has come on the wall clock; outputs go out at most
one slice plus the host's latency after their virtual instant. `speed` > 1 runs locked but
faster than real time (--speed 10: ten virtual seconds per wall second).

Catch-up policy: when the host falls behind (due(v) already passed), the slice runs at once
and the lag is noted. If the lag exceeds `max_lag_s` (default 0.1 s of wall time), the pacer
does not try to catch up by running flat out (that would compress virtual time and burst bytes
at the peers): it re-anchors, `due(v) = now`, i.e. skips the lag, and counts it (`skips`,
`skipped_wall_s`). So while the host keeps up, |virtual/speed - wall| stays within one slice
plus the sleep's wake-up latency; while it does not, the drift stays below `max_lag_s` and every
larger slip is counted in summary.json.
"""
from __future__ import annotations

import math
import time

__all__ = ["WallClock", "Pacer", "MIN_SPEED", "MAX_SPEED", "check_speed"]

# --speed's bounds. Above 1000 a 2 ms slice lasts under 2 us of wall time, finer than a sleep
# resolves (~50 us here): locking means nothing and the run is fast mode with sleeps (which
# itself goes ~17x real time on the whole loop). Below 0.001 a slice lasts over 2 s of wall
# and a minute of flight over 16 hours: slow motion past any use, and a typo (`1e-9`) would
# look like a hang.
MIN_SPEED = 0.001
MAX_SPEED = 1000.0


def check_speed(speed, label: str = "--speed") -> float:
    """`speed` if it is a finite number in [MIN_SPEED, MAX_SPEED], else ValueError naming it."""
    if isinstance(speed, bool) or not isinstance(speed, (int, float)):
        raise ValueError(f"{label}: expected a number, got {speed!r}")
    if not (math.isfinite(speed) and MIN_SPEED <= speed <= MAX_SPEED):
        raise ValueError(f"{label}: must be a finite number >= {MIN_SPEED:g} and <= {MAX_SPEED:g} "
                         f"(virtual seconds per wall second), got {speed:g}")
    return float(speed)


class WallClock:
    """The wall clock (monotonic seconds) and sleeping on it."""

    def now_s(self) -> float:
        return time.monotonic()

    def sleep(self, seconds: float) -> None:
        if seconds > 0:
            time.sleep(seconds)


class Pacer:
    def __init__(self, speed: float = 1.0, slice_s: float = 0.002, max_lag_s: float = 0.1,
                 clock: WallClock | None = None, wait=None):
        """`wait(seconds)` blocks for up to `seconds` (default: the clock's sleep); serve passes
        a select() on its ptys so that bytes from a peer are read while waiting."""
        check_speed(speed)
        if not slice_s > 0:
            raise ValueError(f"slice_s: must be > 0, got {slice_s}")
        if not max_lag_s > 0:
            raise ValueError(f"max_lag_s: must be > 0, got {max_lag_s}")
        self.speed = float(speed)
        self.slice_s = float(slice_s)
        self.max_lag_s = float(max_lag_s)
        self.clock = clock or WallClock()
        self.wait = wait or self.clock.sleep
        self._anchor_wall = None
        self._anchor_virtual = 0.0
        self.start_wall = None
        self.slices = 0
        self.late_slices = 0
        self.max_lag_seen_s = 0.0
        self.skips = 0
        self.skipped_wall_s = 0.0

    def start(self, virtual_s: float = 0.0) -> None:
        now = self.clock.now_s()
        self._anchor_wall = now
        self._anchor_virtual = virtual_s
        self.start_wall = now

    def due(self, virtual_s: float) -> float:
        return self._anchor_wall + (virtual_s - self._anchor_virtual) / self.speed

    def wait_until(self, virtual_s: float) -> float:
        """Block until `virtual_s` is due on the wall clock; returns the lag (s, >= 0)."""
        if self._anchor_wall is None:
            self.start(0.0)
        self.slices += 1
        due = self.due(virtual_s)
        now = self.clock.now_s()
        while now < due:
            self.wait(due - now)
            now = self.clock.now_s()
        lag = now - due
        if lag > self.max_lag_seen_s:
            self.max_lag_seen_s = lag
        if lag > self.slice_s:
            self.late_slices += 1
        if lag > self.max_lag_s:
            self.skips += 1
            self.skipped_wall_s += lag
            self._anchor_wall = now
            self._anchor_virtual = virtual_s
        return lag

    def elapsed_wall_s(self) -> float:
        return 0.0 if self.start_wall is None else self.clock.now_s() - self.start_wall

    def stats(self) -> dict:
        return {"speed": self.speed, "slice_s": self.slice_s, "max_lag_s": self.max_lag_s,
                "slices": self.slices, "late_slices": self.late_slices,
                "max_lag_seen_s": self.max_lag_seen_s, "skips": self.skips,
                "skipped_wall_s": self.skipped_wall_s}
