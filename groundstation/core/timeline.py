"""The core's time: one origin, integer-microsecond grids, the ports' deadlines, handled in order.

All instants are integer microseconds on grids that share one origin, the first time the core
saw: MOTORS every 0.1 s, HEARTBEAT every 1 s, heading samples every Ts (0.5 or 1.0 s), position
samples every 1.0 s (`PeriodicSchedule`: origin + k period, never accumulated). The ports' link
monitors add their loss deadlines. `advance(t_us)` handles every instant that has come due up to
t_us, in time order; at one instant in the order link deadlines, controller samples, MOTORS,
HEARTBEAT. Only the last due MOTORS and HEARTBEAT instant of one advance sends (a late call does
not burst stale repeats); every controller instant runs, each at its own time.

The caller (the station) calls `advance` before it handles the bytes of a feed, so a controller
sample at t_k sees the readings received strictly before t_k: a zero-order hold, whatever the
calls' interleaving.
"""
from __future__ import annotations

import math
import numbers
from typing import Callable, Sequence

from groundstation.core.link_monitor import LinkMonitor
from groundstation.core.schedule import PeriodicSchedule

MOTOR_PERIOD_US = 100_000        # MOTORS repeated at 10 Hz (docs/architecture.md)
HEARTBEAT_PERIOD_US = 1_000_000  # at least 1 Hz
POSITION_PERIOD_US = 1_000_000   # 5.2.2: Ts = 1.0 s

_INF = math.inf
# kinds of instant, in the order they are handled when they fall together
LINK, CONTROL, MOTORS, HEARTBEAT = 0, 1, 2, 3


def us(seconds: float) -> int:
    """Seconds -> integer microseconds (rounded)."""
    return int(round(seconds * 1e6))


class Timeline:
    """The grids and deadlines of one core, and the loop that runs them.

    `on_links(t_us)`, `on_control(t_us, heading_due, position_due)`, `on_motors(t_us)` and
    `on_heartbeat(t_us)` are the station's handlers, called at each instant as it comes due.
    """

    def __init__(self, heading_ts_us: int, monitors: Sequence[LinkMonitor],
                 on_links: Callable[[int], None],
                 on_control: Callable[[int, bool, bool], None],
                 on_motors: Callable[[int], None], on_heartbeat: Callable[[int], None],
                 heading_on: bool, position_on: bool,
                 clock_now_s: Callable[[], float]) -> None:
        self.heading_ts_us = heading_ts_us
        self._clock_now_s = clock_now_s
        self._monitors = tuple(monitors)
        self._on_links = on_links
        self._on_control = on_control
        self._on_motors = on_motors
        self._on_heartbeat = on_heartbeat
        self._heading_at_start = heading_on
        self._position_at_start = position_on
        self.origin_us: int | None = None
        self.now_us = 0
        self.wake_us = 0          # nothing can be due before this (0: look again)
        self._motor: PeriodicSchedule | None = None
        self._heartbeat: PeriodicSchedule | None = None
        self.heading: PeriodicSchedule | None = None
        self.position: PeriodicSchedule | None = None

    # -- time in ------------------------------------------------------------------------------
    def time_us(self, t_s: float | None) -> int:
        """A call's time in us: t_s, or the clock's now; ValueError if invalid or backwards."""
        if t_s is None:
            t_s = self._clock_now_s()
        if t_s.__class__ is float and 0.0 <= t_s < math.inf:     # the common case, cheaply
            t_us = int(round(t_s * 1e6))
            if t_us < self.now_us and self.origin_us is not None:
                raise ValueError(f"t_s: time ran backwards ({t_s!r} s after "
                                 f"{self.now_us / 1e6!r} s)")
            return t_us
        if isinstance(t_s, bool) or not isinstance(t_s, numbers.Real) or not math.isfinite(t_s):
            raise ValueError(f"t_s: expected a finite time in seconds, got {t_s!r}")
        if t_s < 0:
            raise ValueError(f"t_s: expected a time >= 0 s, got {t_s!r}")
        t_us = us(t_s)
        if self.origin_us is not None and t_us < self.now_us:
            raise ValueError(f"t_s: time ran backwards ({t_s!r} s after {self.now_us / 1e6!r} s)")
        return t_us

    def enter(self, t_s: float | None) -> int:
        """A feed's or tick's time: checked as `time_us` does, then advanced to; returned."""
        if t_s.__class__ is float and 0.0 <= t_s < _INF and self.origin_us is not None:
            t_us = round(t_s * 1e6)         # the common case of time_us, without the call
            if t_us < self.now_us:
                raise ValueError(f"t_s: time ran backwards ({t_s!r} s after "
                                 f"{self.now_us / 1e6!r} s)")
        else:
            t_us = self.time_us(t_s)
        if t_us < self.wake_us:             # the common case of advance: nothing due
            self.now_us = t_us
        else:
            self.advance(t_us)
        return t_us

    def command_time_us(self) -> int:
        """An operator command's time: the clock's now, or the latest time fed if that is later
        (a bench may feed exact arrival times ahead of a coarser clock); advanced to."""
        t_s = self._clock_now_s()
        if self.origin_us is not None:
            t_us = max(us(t_s), self.now_us)
        else:
            t_us = self.time_us(t_s)
        self.advance(t_us)
        return t_us

    # -- the grids ----------------------------------------------------------------------------
    def _start(self, t_us: int) -> None:
        self.origin_us = t_us
        self.now_us = t_us
        self._motor = PeriodicSchedule(MOTOR_PERIOD_US, t_us)
        self._heartbeat = PeriodicSchedule(HEARTBEAT_PERIOD_US, t_us)
        if self._heading_at_start:
            self.heading = PeriodicSchedule(self.heading_ts_us, t_us)
        if self._position_at_start:
            self.position = PeriodicSchedule(POSITION_PERIOD_US, t_us)

    def _schedule_after(self, period_us: int, t_us: int) -> PeriodicSchedule:
        assert self.origin_us is not None
        sched = PeriodicSchedule(period_us, self.origin_us)
        sched.start_after(t_us)
        self.wake_us = 0
        return sched

    def set_heading(self, on: bool, t_us: int) -> None:
        """Heading samples from the first grid instant strictly after t_us, or none."""
        self.heading = self._schedule_after(self.heading_ts_us, t_us) if on else None

    def set_position(self, on: bool, t_us: int) -> None:
        self.position = self._schedule_after(POSITION_PERIOD_US, t_us) if on else None

    def set_heading_ts(self, ts_us: int, t_us: int) -> None:
        """A new heading period; a running grid restarts on it after t_us."""
        self.heading_ts_us = ts_us
        if self.heading is not None:
            self.heading = self._schedule_after(ts_us, t_us)

    def stop_controllers(self) -> None:
        self.heading = self.position = None

    def next_deadline_us(self) -> int | None:
        if self.origin_us is None:
            return None
        return self._next_instant()[0]

    def _next_instant(self) -> tuple[int, int]:
        """(time, kind) of the next thing to do, ties broken by kind."""
        best = (self._motor.next_us, MOTORS)  # type: ignore[union-attr]
        hb = self._heartbeat.next_us  # type: ignore[union-attr]
        if hb < best[0]:
            best = (hb, HEARTBEAT)
        for sched in (self.heading, self.position):
            if sched is not None and (sched.next_us, CONTROL) < best:
                best = (sched.next_us, CONTROL)
        for monitor in self._monitors:
            deadline = monitor.deadline_us()
            if deadline is not None and (deadline, LINK) < best:
                best = (deadline, LINK)
        return best

    # -- the loop -----------------------------------------------------------------------------
    def advance(self, t_us: int) -> None:
        """Handle every instant due up to t_us, in order; then now = t_us."""
        if t_us < self.wake_us:         # fast path: nothing can be due
            self.now_us = t_us
            return
        if self.origin_us is None:
            self._start(t_us)
        while True:
            when, kind = self._next_instant()
            if when > t_us:
                self.wake_us = when
                break
            self.now_us = when
            if kind == LINK:
                self._on_links(when)
            elif kind == CONTROL:
                h, p = self.heading, self.position
                heading_due = h is not None and h.next_us == when
                position_due = p is not None and p.next_us == when
                if heading_due:
                    h.advance()  # type: ignore[union-attr]
                if position_due:
                    p.advance()  # type: ignore[union-attr]
                self._on_control(when, heading_due, position_due)
            elif kind == MOTORS:
                sched = self._motor
                assert sched is not None
                if sched.is_last_due(t_us):
                    self._on_motors(when)
                sched.advance()
            else:
                sched = self._heartbeat
                assert sched is not None
                if sched.is_last_due(t_us):
                    self._on_heartbeat(when)
                sched.advance()
        self.now_us = t_us
