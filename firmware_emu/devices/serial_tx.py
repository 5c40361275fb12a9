"""A device's serial transmitter: whole messages queued back to back onto a Wire, 8N1.

Used by the GPS receiver and the camera tracker. Bytes are announced on the wire when queued
(with their future start cycles, as docs/mcu.md allows); `set_baud` changes the rate for what
has not started yet: those frames are retracted and sent again at the new rate after the byte in
progress (a receiver's UART that switches rate while its buffer is not empty does the same).
"""
from __future__ import annotations

import math
from collections import deque

__all__ = ["SerialTransmitter"]


class SerialTransmitter:
    def __init__(self, wire, sched, baud: float) -> None:
        if not baud > 0:
            raise ValueError(f"baud must be > 0, got {baud!r}")
        self.wire = wire
        self.sched = sched
        self.baud = float(baud)
        self._step = wire.frame_cycles(self.baud)   # cycles per frame at the current baud
        self._free = float(sched.now)       # cycle (float) after the last queued stop bit
        self._queued: deque[tuple[int, int]] = deque()   # (start cycle, byte) announced
        self._started_end = float(sched.now)  # end of the last frame that has started
        self.bytes_sent = 0

    @property
    def frame_cycles(self) -> float:
        return self.wire.frame_cycles(self.baud)

    def _prune(self, now: int) -> None:
        q = self._queued
        if not q or q[0][0] >= now:
            return
        last = q.popleft()[0]
        while q and q[0][0] < now:
            last = q.popleft()[0]
        # the frames share one step and start in order: the last started one ends last
        self._started_end = max(self._started_end, last + self._step)

    def backlog(self) -> int:
        """Bytes queued that have not started yet."""
        self._prune(self.sched.now)
        return len(self._queued)

    def send(self, data: bytes, earliest_cycle: int | None = None) -> int:
        """Queue `data` to start no earlier than `earliest_cycle` (default now). Returns the cycle
        of its first start bit."""
        now = self.sched.now
        self._prune(now)
        t = max(float(now if earliest_cycle is None else earliest_cycle), self._free)
        first = math.ceil(t - 1e-9)
        t = float(first)
        step = self._step
        starts = []
        for _ in data:
            starts.append(round(t))         # an int (round of a float)
            t += step
        self.wire.put_many(starts, data, self.baud)
        self._queued.extend(zip(starts, data))
        self._free = t
        self.bytes_sent += len(data)
        return first

    def drop_waiting(self) -> int:
        """Forget the frames not yet started (the sender was reset); returns how many."""
        now = self.sched.now
        self._prune(now)
        n = len(self._queued)
        if n:
            self.wire.retract(now)
            self.bytes_sent -= n
        self._queued.clear()
        self._free = max(float(now), self._started_end)
        return n

    def set_baud(self, baud: float) -> None:
        """From now on send at `baud`; frames not yet started are re-sent at the new rate."""
        if not baud > 0:
            raise ValueError(f"baud must be > 0, got {baud!r}")
        now = self.sched.now
        self._prune(now)
        waiting = bytes(b for _, b in self._queued)
        if waiting:
            self.wire.retract(now)
            self.bytes_sent -= len(waiting)
        self._queued.clear()
        # the byte in progress (if any) finishes at the old rate
        self._free = max(float(now), self._started_end)
        self.baud = float(baud)
        self._step = self.wire.frame_cycles(self.baud)
        if waiting:
            self.send(waiting, now)
