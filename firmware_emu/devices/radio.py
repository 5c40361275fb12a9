"""The 2.4 GHz serial radio (thesis 3.2.2, 4.2): a transparent byte link per direction.

One `RadioLink` carries one direction between two Wires: every frame sent on `src` is sent again
on `dst` `latency_s` later at the same baud (bytes keep their timing, so back-to-back bytes stay
back to back). The radio's own latency is a named parameter (default 5 ms, [check]: a typical
figure for a transparent 2.4 GHz modem; not confirmed for the thesis's unit).

Faults, seeded and switchable in time (`RadioFaults`):
- `bit_error_rate`: each data bit flipped independently with this probability (drawn as
  geometric gaps between errors, so a clean byte costs no random draw);
- `drop_probability`: a byte is lost;
- `burst_probability`: at a byte, a burst starts: `burst_bits` consecutive bits are flipped, from a
  random bit of that byte on, running into the following bytes;
- `outage`: every byte is lost (link down).
Only the 8 data bits are ever flipped; start and stop bits are not represented on a Wire, so the
receiving UART sees wrong bytes, never framing errors: every corruption must be caught by the
packets' checksums. `stats` counts what the link did (`bits_flipped`, `bytes_corrupted`,
`bytes_dropped`, `bytes_lost_outage`, `bursts`, `bytes_in`, `bytes_out`), and with `record=True`
`log` lists every byte touched as (start cycle, byte sent, byte delivered or None, kind), so tests
can prove that each injected error was caught downstream.

Which faults apply to a byte is decided by its start cycle on `src`: `set_faults(faults, from_s)`
changes them from a time on (the base timeline), `schedule_faults(start_s, end_s, faults)`
overlays a window (the last scheduled window containing a byte wins). Bytes are taken through
the link in the order the sender announced them, each once, so the random draws are the same
whenever it happens: when `dst` has a listener that must hear of a byte as soon as it is
announced (a UART: the uplink), at once; otherwise (the downlink, read by the bench's line ends)
when something reads `dst` (the wire's upstream: `flush`), or before a fault change, a
retraction or a look at the counters. A fault change applies to the bytes announced after it;
the bench schedules `[faults]` at start-up. If the sender retracts frames (its transmitter
disabled or reset), the link retracts them on `dst` and takes them out of its counters.
"""
from __future__ import annotations

import bisect
import math
from collections import deque
from dataclasses import dataclass, replace

from firmware_emu.devices.noise import sequential_generator
from firmware_emu.devices.params import MAX_LATENCY_S, DeviceParams, require

__all__ = ["RadioFaults", "RadioParams", "RadioLink"]


@dataclass(frozen=True)
class RadioFaults(DeviceParams):
    bit_error_rate: float = 0.0
    drop_probability: float = 0.0
    burst_probability: float = 0.0
    burst_bits: int = 8
    outage: bool = False

    def check(self, section: str) -> None:
        for name in ("bit_error_rate", "drop_probability", "burst_probability"):
            v = getattr(self, name)
            require(section, name, 0.0 <= v <= 1.0, "must be a probability in [0, 1]", v)
        require(section, "burst_bits", self.burst_bits >= 1, "must be >= 1", self.burst_bits)

    @property
    def clean(self) -> bool:
        return not (self.bit_error_rate or self.drop_probability or self.burst_probability
                    or self.outage)


@dataclass(frozen=True)
class RadioParams(DeviceParams):
    latency_s: float = 0.005
    faults: RadioFaults = RadioFaults()     # in effect from the start, both directions

    def check(self, section: str) -> None:
        require(section, "latency_s", 0 <= self.latency_s <= MAX_LATENCY_S,
                f"must be >= 0 and <= {MAX_LATENCY_S:g} s", self.latency_s)


_CLEAN = {"bytes_in": 1, "bytes_out": 1}     # counter deltas of a byte passed untouched
_COUNTERS = ("bytes_in", "bytes_out", "bytes_dropped", "bytes_lost_outage", "bytes_corrupted",
             "bits_flipped", "bursts")


class RadioLink:
    def __init__(self, params: RadioParams = RadioParams(), seed: int = 0, name: str = "radio",
                 record: bool = False) -> None:
        self.params = params
        self.name = name
        self._rng = sequential_generator(seed, f"{name}.faults")
        self._counts = dict.fromkeys(_COUNTERS, 0)
        self._passed = 0        # bytes passed untouched (kept apart: the hot path adds one int)
        self.record = record
        self._log: list[tuple[int, int, int | None, str]] = []
        self._base: list[tuple[int, RadioFaults]] = [(-1, params.faults)]
        self._base_keys = [-1]
        self._static: RadioFaults | None = params.faults   # set while one setting covers all time
        self._transparent = params.faults.clean   # one clean setting for all time: bytes pass as they are
        self._faults: RadioFaults | None = None   # the faults the gaps below were drawn for
        self._windows: list[tuple[int, int, RadioFaults]] = []
        self._burst_left = 0                 # bits of a burst still to flip in the next bytes
        self._recent: deque = deque(maxlen=64)   # (start cycle, counter deltas) for retracts
        self.src = self.dst = None
        self._in = None
        self._eager = False
        self._fcy = None

    @property
    def stats(self) -> dict:
        """What the link did, a snapshot: bytes_in, bytes_out, bytes_dropped, bytes_lost_outage,
        bytes_corrupted, bits_flipped, bursts."""
        self.flush(None)
        out = dict(self._counts)
        out["bytes_in"] += self._passed
        out["bytes_out"] += self._passed
        return out

    # -- wiring ---------------------------------------------------------------------------------
    def connect(self, src, dst) -> "RadioLink":
        if src.fcy_hz != dst.fcy_hz:
            raise ValueError(f"{self.name}: src and dst wires run at different Fcy")
        self.src, self.dst = src, dst
        self._fcy = dst.fcy_hz
        self.latency_cycles = round(self.params.latency_s * self._fcy)
        self._in = src.reader(on_retract=self._on_retract, before_retract=self._before_retract)
        dst.set_upstream(self)
        return self

    def far_end_listens(self) -> None:
        """`dst` has a listener: relay each byte as it is announced from now on."""
        if not self._eager:
            self._eager = True
            self.flush(None)
            self.src.connect_batch(self._announced, self._announced_one)

    def _announced(self, starts, data, baud) -> None:
        self.flush(None)

    def _announced_one(self, start, byte, baud) -> None:
        self.flush(None)

    def flush(self, cycle) -> None:
        """Relay what `src` holds: every frame announced (None), or those that reach the far end
        of `dst` by `cycle` (their stop bit on `src` ends by cycle - latency)."""
        for starts, data, baud in self._in.take(None if cycle is None else cycle - self.latency_cycles):
            self._relay(starts, data, baud)

    @property
    def log(self) -> list:
        """With record=True, every byte touched: (start cycle, byte sent, byte delivered or None, kind)."""
        self.flush(None)
        return self._log

    def _cycle(self, t_s: float) -> int:
        if self._fcy is None:
            raise RuntimeError(f"{self.name}: connect() the link before setting faults")
        return round(t_s * self._fcy)

    # -- fault control ----------------------------------------------------------------------------
    def set_faults(self, faults: RadioFaults, from_s: float) -> None:
        """From `from_s` on (and until changed), the link's faults are `faults`."""
        self.flush(None)                      # what was announced keeps the faults it had
        c = self._cycle(from_s)
        i = bisect.bisect_right(self._base_keys, c)
        self._base[i:] = [(c, faults)]        # a later base change replaces anything after it
        self._base_keys = [e[0] for e in self._base]
        self._static = None
        self._transparent = False

    def schedule_faults(self, start_s: float, end_s: float, faults: RadioFaults) -> None:
        """Overlay `faults` on [start_s, end_s)."""
        if not end_s > start_s:
            raise ValueError(f"{self.name}: fault window must end after it starts "
                             f"({start_s!r} .. {end_s!r})")
        self.flush(None)
        self._windows.append((self._cycle(start_s), self._cycle(end_s), faults))
        self._static = None
        self._transparent = False

    def outage(self, start_s: float, end_s: float) -> None:
        self.schedule_faults(start_s, end_s, replace(RadioFaults(), outage=True))

    def faults_at(self, cycle: int) -> RadioFaults:
        for start, end, f in reversed(self._windows):
            if start <= cycle < end:
                return f
        return self._base[bisect.bisect_right(self._base_keys, cycle) - 1][1]

    # -- the link ---------------------------------------------------------------------------------
    def _gap(self, p: float) -> float:
        """Trials before the next event of probability p (geometric; memoryless, so a gap may be
        drawn again whenever p changes)."""
        return int(self._rng.geometric(p)) - 1 if p > 0 else math.inf

    def _new_faults(self, f: RadioFaults) -> None:
        self._faults = f
        self._drop_gap = self._gap(f.drop_probability)
        self._burst_gap = self._gap(f.burst_probability)
        self._bit_gap = self._gap(f.bit_error_rate)

    def _relay(self, starts, data, baud) -> None:
        """Pass frames (`starts`, `data` from `src`, in order, at `baud`) to `dst`, each with the
        faults of its start cycle."""
        lat = self.latency_cycles
        if self._transparent:
            # the common case, kept cheap: no faults at any time (so no random draws either)
            self._passed += len(data)
            self.dst.put_many([s + lat for s in starts], data, baud)
            self._recent.extend([(s, _CLEAN) for s in starts[-64:]])
            return
        out_starts = []
        out_bytes = bytearray()
        one = self._one
        for start, byte in zip(starts, data):
            out = one(start, byte)
            if out is not None:
                out_starts.append(start + lat)
                out_bytes.append(out)
        self.dst.put_many(out_starts, bytes(out_bytes), baud)

    def _one(self, start: int, byte: int):
        """The fate of one byte: what `dst` gets (None: lost); counted and, if asked, logged."""
        f = self._static or self.faults_at(start)
        if f is not self._faults:
            self._new_faults(f)
        if f.clean and not self._burst_left:      # the common case, kept cheap
            self._passed += 1
            self._recent.append((start, _CLEAN))
            return byte
        delta = {"bytes_in": 1}
        out = byte
        kind = ""
        if f.outage:
            delta["bytes_lost_outage"] = 1
            out, kind = None, "outage"
        elif self._drop_gap == 0:
            self._drop_gap = self._gap(f.drop_probability)
            delta["bytes_dropped"] = 1
            out, kind = None, "dropped"
        else:
            self._drop_gap -= 1
            mask = 0
            if self._burst_left:
                n = min(8, self._burst_left)
                mask ^= (1 << n) - 1
                self._burst_left -= n
            elif self._burst_gap == 0:
                self._burst_gap = self._gap(f.burst_probability)
                first = int(self._rng.integers(0, 8))
                n = min(8 - first, f.burst_bits)
                mask ^= ((1 << n) - 1) << first
                self._burst_left = f.burst_bits - n
                delta["bursts"] = 1
            else:
                self._burst_gap -= 1
            while self._bit_gap < 8:                 # independent bit errors, by their gaps
                mask ^= 1 << int(self._bit_gap)
                self._bit_gap += 1 + self._gap(f.bit_error_rate)
            self._bit_gap -= 8
            if mask:
                out = byte ^ mask
                delta["bytes_corrupted"] = 1
                delta["bits_flipped"] = mask.bit_count()
                kind = "corrupted"
        if out is not None:
            delta["bytes_out"] = 1
        stats = self._counts
        for k, v in delta.items():
            stats[k] += v
        self._recent.append((start, delta))
        if self.record and kind:
            self._log.append((start, byte, out, kind))
        return out

    def _before_retract(self, from_cycle: int) -> None:
        self.flush(None)          # every byte announced meets its fate, as when it was announced

    def _on_retract(self, from_cycle: int, withdrawn: int) -> None:
        self.dst.retract(from_cycle + self.latency_cycles)
        while self._recent and self._recent[-1][0] >= from_cycle:
            start, delta = self._recent.pop()
            if delta is _CLEAN:
                self._passed -= 1
                continue
            for k, v in delta.items():
                self._counts[k] -= v
            if self.record:
                while self._log and self._log[-1][0] >= from_cycle:
                    self._log.pop()
