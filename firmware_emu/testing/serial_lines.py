"""The bytes on a UART pin and the bytes a UART took in (trace_query.Trace.line / .received).

    line = trace.line("U2RX")       # the frames as their sender put them on the wire
    line.data                       # bytes
    line.start_cycles               # each frame's start bit
    line.stop_cycles                # each frame's stop bit (start + 9 bit times)
    line.end_cycles                 # the stop bit's end (start + 10 bit times)
    line.bit_cycles, line.baud      # per frame (the sender's)
    line.bursts(gap_cycles)         # [(first start, last end), ...] of back-to-back traffic
    line.find(b"\\xb5\\x62")          # indices where a byte string starts

    rx = trace.received("UART2")    # what UART2's receiver made of it: byte, FERR, the cycle
                                    # of its stop-bit sample (when it entered the FIFO)
"""
from __future__ import annotations

import numpy as np

__all__ = ["SerialLine", "ReceivedBytes"]

FRAME_BITS = 10


class SerialLine:
    def __init__(self, pin, fcy_hz, start_cycles, data, bit_cycles):
        self.pin = pin
        self.fcy_hz = fcy_hz
        self.start_cycles = np.asarray(start_cycles, dtype=np.int64)
        self.bytes = np.asarray(data, dtype=np.uint8)
        self.bit_cycles = np.asarray(bit_cycles, dtype=np.float64)

    def __len__(self):
        return len(self.start_cycles)

    @property
    def data(self) -> bytes:
        return self.bytes.tobytes()

    @property
    def stop_cycles(self):
        """Each stop bit's first cycle (fractional for a bit time that is not whole cycles)."""
        return self.start_cycles + 9 * self.bit_cycles

    @property
    def end_cycles(self):
        return self.start_cycles + FRAME_BITS * self.bit_cycles

    @property
    def baud(self):
        return self.fcy_hz / self.bit_cycles

    def ended_by(self, cycle):
        """The frames whose stop bit had ended by `cycle` (what a tap has recorded then)."""
        keep = self.end_cycles <= cycle
        return SerialLine(self.pin, self.fcy_hz, self.start_cycles[keep], self.bytes[keep], self.bit_cycles[keep])

    def between(self, start_cycle, end_cycle):
        """The frames that start in [start, end)."""
        keep = (self.start_cycles >= start_cycle) & (self.start_cycles < end_cycle)
        return SerialLine(self.pin, self.fcy_hz, self.start_cycles[keep], self.bytes[keep], self.bit_cycles[keep])

    def bursts(self, gap_cycles=None):
        """[(first start, last end), ...] of runs of frames separated by less than `gap_cycles`
        (default: 2 frame times) of idle line."""
        if not len(self):
            return []
        if gap_cycles is None:
            gap_cycles = 2 * FRAME_BITS * float(np.median(self.bit_cycles))
        ends = self.end_cycles
        idle = self.start_cycles[1:] - ends[:-1]
        cut = np.flatnonzero(idle >= gap_cycles)
        first = np.concatenate([[0], cut + 1])
        last = np.concatenate([cut, [len(self) - 1]])
        return [(int(self.start_cycles[a]), int(np.ceil(ends[b]))) for a, b in zip(first, last)]

    def find(self, pattern: bytes):
        """Indices of the frames where `pattern` starts."""
        data = self.data
        out = []
        i = data.find(pattern)
        while i >= 0:
            out.append(i)
            i = data.find(pattern, i + 1)
        return np.array(out, dtype=np.int64)

    def __repr__(self):
        return f"<SerialLine {self.pin}: {len(self)} bytes>"


class ReceivedBytes:
    def __init__(self, uart, fcy_hz, cycles, values):
        self.uart = uart
        self.fcy_hz = fcy_hz
        self.cycles = np.asarray(cycles, dtype=np.int64)        # stop-bit sample: into the FIFO
        values = np.asarray(values, dtype=np.int64)
        self.bytes = (values & 0xFF).astype(np.uint8)
        self.framing_errors = (values & 0x100) != 0

    def __len__(self):
        return len(self.cycles)

    @property
    def data(self) -> bytes:
        return self.bytes.tobytes()

    def __repr__(self):
        return f"<ReceivedBytes {self.uart}: {len(self)} bytes, {int(self.framing_errors.sum())} FERR>"
