"""A device's serial transmitter: whole messages queued back to back onto a Wire, 8N1.

Used by the GPS receiver and the camera tracker. Bytes are announced on the wire when queued
(with their future start cycles, as docs/mcu.md allows); `set_baud` changes the rate for what
has not started yet: those frames are retracted and sent again at the new rate after the byte in
progress (a receiver's UART that switches rate while its buffer is not empty does the same).
"""
from __future__ import annotations

import math
from bisect import bisect_left

__all__ = ["SerialTransmitter"]

_COMPACT = 4096     # started frames dropped from the queue's front in chunks of this size


class SerialTransmitter:
    def __init__(self, wire, sched, baud: float) -> None:
        if not baud > 0:
            raise ValueError(f"baud must be > 0, got {baud!r}")
        self.wire = wire
        self.sched = sched
        self.baud = float(baud)
        self._set_step(wire.frame_cycles(self.baud))
        self._free = float(sched.now)       # cycle (float) after the last queued stop bit
        # the frames announced, in start order: start cycles and bytes from _head on have not
        # started (as of the last _prune); the ones before it are dropped in chunks
        self._starts: list[int] = []
        self._bytes = bytearray()
        self._head = 0
        self._started_end = float(sched.now)  # end of the last frame that has started
        self.bytes_sent = 0

    def _set_step(self, step: float) -> None:
        self._step = step                   # cycles per frame at the current baud
        # a whole number of cycles (640 at 115200, 1280 at 57600 with Fcy 7.3728 MHz): the
        # start cycles are then exact integers, computed without the float sum and round()
        self._int_step = int(step) if step == int(step) else None

    @property
    def frame_cycles(self) -> float:
        return self.wire.frame_cycles(self.baud)

    def _prune(self, now: int) -> None:
        starts, head = self._starts, self._head
        if head == len(starts) or starts[head] >= now:
            return
        j = bisect_left(starts, now, head)
        # the frames share one step and start in order: the last started one ends last
        self._started_end = max(self._started_end, starts[j - 1] + self._step)
        if j >= _COMPACT:
            del starts[:j]
            del self._bytes[:j]
            j = 0
        self._head = j

    def backlog(self) -> int:
        """Bytes queued that have not started yet."""
        self._prune(self.sched.now)
        return len(self._starts) - self._head

    def send(self, data: bytes, earliest_cycle: int | None = None) -> int:
        """Queue `data` to start no earlier than `earliest_cycle` (default now). Returns the cycle
        of its first start bit."""
        now = self.sched.now
        self._prune(now)
        t = max(float(now if earliest_cycle is None else earliest_cycle), self._free)
        first = math.ceil(t - 1e-9)
        n = len(data)
        istep = self._int_step
        if istep is not None:
            # the float sum below, exactly: whole numbers well inside a double's 53 bits
            starts = list(range(first, first + n * istep, istep))
            t = float(first + n * istep)
        else:
            t = float(first)
            step = self._step
            starts = []
            for _ in data:
                starts.append(round(t))         # an int (round of a float)
                t += step
        self.wire.put_many(starts, data, self.baud)
        self._starts += starts
        self._bytes += data
        self._free = t
        self.bytes_sent += n
        return first

    def drop_waiting(self) -> int:
        """Forget the frames not yet started (the sender was reset); returns how many."""
        now = self.sched.now
        self._prune(now)
        n = len(self._starts) - self._head
        if n:
            self.wire.retract(now)
            self.bytes_sent -= n
        self._starts = []
        self._bytes = bytearray()
        self._head = 0
        self._free = max(float(now), self._started_end)
        return n

    def set_baud(self, baud: float) -> None:
        """From now on send at `baud`; frames not yet started are re-sent at the new rate."""
        if not baud > 0:
            raise ValueError(f"baud must be > 0, got {baud!r}")
        now = self.sched.now
        self._prune(now)
        waiting = bytes(self._bytes[self._head:])
        if waiting:
            self.wire.retract(now)
            self.bytes_sent -= len(waiting)
        self._starts = []
        self._bytes = bytearray()
        self._head = 0
        # the byte in progress (if any) finishes at the old rate
        self._free = max(float(now), self._started_end)
        self.baud = float(baud)
        self._set_step(self.wire.frame_cycles(self.baud))
        if waiting:
            self.send(waiting, now)
