"""The far end of a serial line, bench side: bytes out of a Wire, bytes into a Wire.

A byte exists for the far end when its stop bit has ended (that is when a UART at the other end
would have it): `LineReceiver.take(cycle)` returns the bytes completed by `cycle`, in order.
Frames are announced on a Wire ahead of their start (the MCU's UART announces a byte when the
firmware writes it) and frames not yet started may be retracted (a reset aborts the
transmitter): the receiver keeps them pending until they complete.

`LineSender.send(cycle, data)` puts bytes on a Wire back to back at the line's baud, starting at
`cycle` or when the previous byte's stop bit ends, whichever is later (a UART's transmit queue).
"""
from __future__ import annotations

from firmware_emu.mcu.wire import FRAME_BITS

__all__ = ["LineReceiver", "LineSender"]


class LineReceiver:
    """Collects the bytes of one Wire as they complete (a reader of the wire: nothing is spent
    per byte until `take`)."""

    def __init__(self, wire, baud: float, tolerance: float = 0.02):
        self.wire = wire
        self.baud = baud
        self.tolerance = tolerance
        self._in = wire.reader()
        self.bytes = 0
        self.baud_mismatches = 0           # frames taken that were sent at a baud this end would not read
        self._last_baud = None             # the last frame's baud and whether it mismatched
        self._last_mismatch = False

    @property
    def retracted(self) -> int:
        """Frames withdrawn by the sender before they completed."""
        return self._in.retracted

    def take(self, cycle: int) -> bytes:
        """The bytes whose stop bit ended at or before `cycle`."""
        runs = self._in.take(cycle)
        if not runs:
            return b""
        out = []
        for starts, data, baud in runs:
            if baud != self._last_baud:        # a line keeps its baud: checked when it changes
                self._last_baud = baud
                self._last_mismatch = abs(baud - self.baud) > self.tolerance * self.baud
            if self._last_mismatch:
                self.baud_mismatches += len(data)
            self.bytes += len(data)
            out.append(data)
        return out[0] if len(out) == 1 else b"".join(out)

    def next_end(self) -> float | None:
        """Cycle at which the next pending byte completes, or None."""
        return self._in.next_end()


class LineSender:
    """Writes bytes into a Wire at `baud`, queued behind what is already on the line."""

    def __init__(self, wire, baud: float):
        self.wire = wire
        self.baud = baud
        self.frame_cycles = FRAME_BITS * wire.fcy_hz / baud
        self._free = 0.0         # cycle at which the line is free again
        self.bytes = 0

    def send(self, cycle: int, data: bytes) -> int:
        """Queue `data` from `cycle`; returns the cycle after its last stop bit."""
        if not data:
            return int(self._free)
        t = max(float(cycle), self._free)
        step = self.frame_cycles
        starts = []
        for _ in data:
            starts.append(int(round(t)))
            t += step
        self.wire.put_many(starts, data, self.baud)
        self._free = t
        self.bytes += len(data)
        return int(round(t))

    @property
    def free_cycle(self) -> float:
        return self._free
