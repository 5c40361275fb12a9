"""A serial line between two UART-like ends: each byte travels as (start_cycle, byte, baud).

The receiver decides framing from the baud it is set to, so a mismatch produces framing errors
and garbled bytes as on hardware. Frames on one wire never overlap (a sender finishes its stop
bit before the next start bit). A sender may announce frames before their start cycles (the MCU's
UART announces each byte when firmware writes it, a device a whole message) and may retract frames
not yet started (transmitter disabled or reset).

Senders: `put(start, byte, baud)` one frame; `put_many(starts, data, baud)` a batch (one check
pass, one call per listener); `send_bytes(start, data, baud)` back to back; `send` returns a
`Frame`.

Two kinds of far end:
- listeners, called when frames are announced, in connection order: `connect(on_frame)` gets a
  `Frame` per frame, `connect_raw(fn(start, byte, baud))` the fields, `connect_batch(fn(starts,
  data, baud), ...)` a whole batch at once (a UART receiver, which must schedule its stop-bit
  samples as soon as it knows the frames). With two or more listeners a batch is handed out frame
  by frame, each frame to every listener in turn, so the listeners see the same interleaving as
  with `put`.
- readers (`reader()`), which take the frames later, when they need them: the bench's line ends,
  taps and audits read completed bytes once per slice, and nothing is spent on them per byte as
  the sender writes. The wire keeps the frames its readers have not all taken, as columns (start
  cycles, bytes, end cycles, and the baud of each run of frames), so a reader takes a slice of
  each in one step; memory is bounded by the slowest reader's backlog.
A relay (the radio) that reads one wire and puts onto another registers with `set_upstream`: a
reader of the far wire first has the relay bring it up to date (`relay.flush(cycle)`), so
frames flow only when someone downstream looks.
"""
from bisect import bisect_left, bisect_right
from typing import NamedTuple

FRAME_BITS = 10  # 8N1: start + 8 data + stop
_TRIM = 4096     # frames taken by every reader are dropped in chunks of this size


class Frame(NamedTuple):
    start_cycle: int
    byte: int
    baud: float


_new_tuple = tuple.__new__


class WireReader:
    """A far end that takes frames when it needs them. `take(cycle)` -> the frames whose stop
    bit has ended by `cycle` (None: every frame announced) as runs of one baud each:
    [(start cycles, bytes, baud), ...] (usually one run; [] if none). A reader that takes frames
    before they end (a relay) is told of a retraction first (`before_retract(from_cycle)`) and
    then (`on_retract(from_cycle, withdrawn)`) how many of the frames it took were withdrawn."""
    __slots__ = ("wire", "pos", "retracted", "on_retract", "before_retract")

    def __init__(self, wire, on_retract=None, before_retract=None):
        self.wire = wire
        self.pos = wire._base + len(wire._starts)    # frames announced from now on
        self.retracted = 0                           # frames withdrawn before this end read them
        self.on_retract = on_retract
        self.before_retract = before_retract

    def take(self, cycle) -> list:
        w = self.wire
        if w._upstream is not None:
            w._upstream.flush(cycle)
        base = w._base
        i = self.pos - base
        n = len(w._starts)
        if i >= n:
            return []
        j = n if cycle is None else bisect_right(w._ends, cycle, i)
        if j == i:
            return []
        self.pos = base + j
        runs = w._runs(i, j)
        if j >= _TRIM:
            w._trim()
        return runs

    def next_end(self):
        """Cycle at which the next frame not taken completes, or None."""
        w = self.wire
        if w._upstream is not None:
            w._upstream.flush(None)
        i = self.pos - w._base
        return w._ends[i] if i < len(w._ends) else None


class Wire:
    def __init__(self, name: str, fcy_hz: int = 7_372_800):
        self.name = name
        self.fcy_hz = fcy_hz
        self._listeners = []         # (fn(start, byte, baud), fn(starts, data, baud) or None)
        self._on_retract = []
        self._readers = []
        # the frames not yet taken by every reader, as columns; _base is the index of the first
        # in the wire's whole history; _bauds: (index, baud) where each run of one baud begins
        self._starts = []
        self._data = bytearray()
        self._ends = []
        self._bauds = []
        self._base = 0
        self._upstream = None
        self._last_end = -1.0
        self._sent = 0
        self._baud = None            # the baud of the last frame sent, and its frame length
        self._frame_cycles = 0.0

    # -- far ends -------------------------------------------------------------------------------
    def connect(self, on_frame, on_retract=None):
        """`on_frame(frame)` is called for every frame sent; `on_retract(from_cycle)` when the sender
        withdraws the frames that start at or after `from_cycle`."""
        self.connect_raw(lambda start_cycle, byte, baud: on_frame(_new_tuple(Frame, (start_cycle, byte, baud))),
                         on_retract)

    def connect_raw(self, on_bytes, on_retract=None):
        """`connect` with `on_bytes(start_cycle, byte, baud)`: the frame's fields as arguments."""
        self.connect_batch(None, on_bytes, on_retract)

    def connect_batch(self, on_frames, on_bytes, on_retract=None):
        """`on_frames(starts, data, baud)` for each batch (`on_bytes` for single frames)."""
        self._listeners.append((on_bytes, on_frames))
        if on_retract is not None:
            self._on_retract.append(on_retract)
        if self._upstream is not None:
            self._upstream.far_end_listens()

    @property
    def listened(self) -> bool:
        """True if some far end must hear of frames as they are announced."""
        return bool(self._listeners)

    def reader(self, on_retract=None, before_retract=None) -> WireReader:
        r = WireReader(self, on_retract, before_retract)
        if not self._bauds and self._baud is not None:     # the run the next frames belong to
            self._bauds.append((r.pos, self._baud))
        self._readers.append(r)
        return r

    def set_upstream(self, relay) -> None:
        """`relay.flush(cycle)` puts onto this wire what its source has up to `cycle` (None: all);
        `relay.far_end_listens()` is called when this wire gets a listener (frames must then be
        relayed as they are announced)."""
        self._upstream = relay
        if self._listeners:
            relay.far_end_listens()

    @property
    def frames_sent(self) -> int:
        if self._upstream is not None:
            self._upstream.flush(None)
        return self._sent

    def frame_cycles(self, baud: float) -> float:
        return FRAME_BITS * self.fcy_hz / baud

    # -- senders --------------------------------------------------------------------------------
    def send(self, start_cycle: int, byte: int, baud: float) -> Frame:
        """Put a frame on the line (see `put`) and return it."""
        self.put(start_cycle, byte, baud)
        return _new_tuple(Frame, (start_cycle, byte, baud))       # Frame(...), without its __new__

    def _new_baud(self, baud):
        if not baud > 0:
            raise ValueError(f"wire {self.name}: baud must be > 0, got {baud!r}")
        self._baud = baud
        self._frame_cycles = FRAME_BITS * self.fcy_hz / baud          # frame_cycles(baud)
        if self._readers:
            self._bauds.append((self._base + len(self._starts), baud))

    def _overlap(self, start_cycle):
        return ValueError(f"wire {self.name}: frame at cycle {start_cycle} starts before the previous "
                          f"frame ends (cycle {self._last_end:.1f})")

    def put(self, start_cycle: int, byte: int, baud: float) -> None:
        """Put a frame on the line: checked, kept for the readers, handed to every listener."""
        if start_cycle.__class__ is not int:
            raise TypeError(f"wire {self.name}: start_cycle must be an int, got {start_cycle!r}")
        if not 0 <= byte <= 0xFF:
            raise ValueError(f"wire {self.name}: byte must be 0..255, got {byte!r}")
        if baud != self._baud:                # a line keeps its baud: the frame length is cached
            self._new_baud(baud)
        # 1 cycle of slack: a frame of fractional length may end inside the next frame's first cycle.
        if start_cycle < self._last_end - 1.0:
            raise self._overlap(start_cycle)
        self._last_end = end = start_cycle + self._frame_cycles
        self._sent += 1
        if self._readers:
            self._starts.append(start_cycle)
            self._data.append(byte)
            self._ends.append(end)
        for fn, _ in self._listeners:
            fn(start_cycle, byte, baud)

    def put_many(self, starts, data, baud: float) -> None:
        """Put frames `data[i]` at `starts[i]` (in order, `data` bytes or ints 0..255), checked as
        `put` checks each, and handed to the listeners."""
        n = len(data)
        if not n:
            return
        if len(starts) != n:
            raise ValueError(f"wire {self.name}: {len(starts)} start cycles for {n} bytes")
        if data.__class__ is not bytes:
            if any(not 0 <= b <= 0xFF for b in data):
                bad = next(b for b in data if not 0 <= b <= 0xFF)
                raise ValueError(f"wire {self.name}: byte must be 0..255, got {bad!r}")
            data = bytes(data)
        if baud != self._baud:
            self._new_baud(baud)
        length = self._frame_cycles
        last = self._last_end
        ends = []
        for start in starts:
            if start.__class__ is not int:
                raise TypeError(f"wire {self.name}: start_cycle must be an int, got {start!r}")
            if start < last - 1.0:
                self._last_end = last
                raise self._overlap(start)
            last = start + length
            ends.append(last)
        self._last_end = last
        self._sent += n
        if self._readers:
            self._starts.extend(starts)
            self._data += data
            self._ends += ends
        listeners = self._listeners
        if len(listeners) == 1 and listeners[0][1] is not None:
            listeners[0][1](starts, data, baud)
        elif listeners:
            for start, byte in zip(starts, data):
                for fn, _ in listeners:
                    fn(start, byte, baud)

    def send_bytes(self, start_cycle: int, data: bytes, baud: float) -> int:
        """Send bytes back to back from `start_cycle`; returns the cycle after the last stop bit."""
        t = float(start_cycle)
        step = self.frame_cycles(baud)
        starts = []
        for _ in data:
            starts.append(int(round(t)))
            t += step
        self.put_many(starts, bytes(data), baud)
        return int(round(t))

    def retract(self, from_cycle: int) -> None:
        readers = self._readers
        for r in readers:
            if r.before_retract is not None:
                r.before_retract(from_cycle)
        starts = self._starts
        n = len(starts)
        k = bisect_left(starts, from_cycle)
        top = self._base + k
        if k < n:
            del starts[k:]
            del self._data[k:]
            del self._ends[k:]
            bauds = self._bauds
            while bauds and bauds[-1][0] >= top:
                bauds.pop()
            if not bauds or bauds[-1][1] != self._baud:   # the run the next frames belong to
                bauds.append((top, self._baud))
        for r in readers:
            withdrawn = 0
            if r.pos > top:                 # a relay took them ahead of their time
                withdrawn = r.pos - top
                r.pos = top
            r.retracted += n - k - withdrawn
            if r.on_retract is not None:
                r.on_retract(from_cycle, withdrawn)
        for fn in self._on_retract:
            fn(from_cycle)
        self._last_end = min(self._last_end, float(from_cycle))

    # -- the store ------------------------------------------------------------------------------
    def _runs(self, i, j):
        """Frames i..j-1 (indices into the columns) as [(starts, data, baud), ...] of one baud."""
        base = self._base
        bauds = self._bauds
        if len(bauds) == 1 or bauds[-1][0] <= base + i:
            return [(self._starts[i:j], bytes(self._data[i:j]), bauds[-1][1])]
        out = []
        k = 0
        while k + 1 < len(bauds) and bauds[k + 1][0] <= base + i:
            k += 1
        a = i
        while a < j:
            b = j if k + 1 >= len(bauds) else min(j, bauds[k + 1][0] - base)
            out.append((self._starts[a:b], bytes(self._data[a:b]), bauds[k][1]))
            a = b
            k += 1
        return out

    def _trim(self) -> None:
        """Drop the frames every reader has taken."""
        low = min(r.pos for r in self._readers) - self._base
        if low > 0:
            del self._starts[:low]
            del self._data[:low]
            del self._ends[:low]
            self._base += low
            bauds = self._bauds
            while len(bauds) > 1 and bauds[1][0] <= self._base:
                bauds.pop(0)
