"""Virtual time: one heap of timed entries, integer instruction cycles.

simpy-style: events at absolute cycles, ties broken by priority then by insertion order, so the
same inputs always run in the same order: hardware events of a cycle (PRIO_PERIPHERAL) before the
CPU resumes routines at that cycle (PRIO_CPU), and within a priority the entry pushed first.

This module owns the entry format; everything else goes through its methods:
- `push(cycle, fn, priority)` returns an entry, `cancel(entry)` withdraws it (lazy deletion: O(1)),
  `pending(entry)` and `entry_cycle(entry)` read it. `at`/`after` do the same and return an `Event`
  (an entry with `.cycle`, `.pending`, `.cancel()`) for code outside the model's hot paths.
- `reserve(n)` takes n consecutive insertion numbers now, for entries that will be pushed later
  with `push_reserved(cycle, number, fn)`: a peripheral that learns of n future events at once
  (a UART receiving a burst of frames) keeps one entry in the heap at a time and still runs each at
  the place among same-cycle events it would have had if all n had been pushed now.
- `horizon` is the earliest cycle any entry (cancelled or not) is due at: nothing can happen
  before it. `runon` is the last cycle the CPU may advance time to by itself, without leaving an
  entry for its own resumption (cpu.py): before the horizon, and within the limit of the current
  run: the end of `run_until` while the CPU's own entries run, the entry's own cycle while a
  peripheral's entry runs (it may still have work to do at that cycle after it woke a routine)
  and outside runs. A cancelled entry at the horizon only makes `runon` earlier than it need be
  (the CPU then resumes through its slot at the same cycle, which changes nothing it observes).
- The CPU's slot: the one pending resumption of the routine on top of the CPU's stack (the end of
  an entry latency, a cost, RETFIE, a busy-wait with a known end) is kept out of the heap:
  `set_cpu(cycle, fn)` takes an insertion number like `push` and `run_until` runs it in its place
  among the heap's entries (cycle, then priority PRIO_CPU, then insertion number), as if it had
  been pushed; `clear_cpu()` withdraws it; `cpu_to_heap(fn)` moves it into the heap unchanged (a
  routine preempted while its wake-up is pending keeps its place).
"""
import heapq

PRIO_PERIPHERAL = 0   # hardware events at a cycle run first ...
PRIO_CPU = 1          # ... then the CPU resumes routines at that cycle

NEVER = 1 << 62       # a cycle no run reaches (the horizon of an empty heap)

_heappush = heapq.heappush
_heappop = heapq.heappop


class Event(list):
    """Handle returned by `at`/`after`: an entry with its cycle, whether it is pending, cancel()."""
    __slots__ = ()

    @property
    def cycle(self) -> int:
        return self[0]

    @property
    def pending(self) -> bool:
        return self[3] is not None

    def cancel(self) -> None:
        self[3] = None


class Scheduler:
    __slots__ = ("now", "fcy_hz", "_heap", "_seq", "events_run", "horizon", "runon",
                 "cpu_at", "_cpu_seq", "_cpu_fn")

    def __init__(self, fcy_hz: int = 7_372_800):
        self.now = 0
        self.fcy_hz = fcy_hz
        self._heap = []
        self._seq = 0
        self.events_run = 0
        self.horizon = NEVER
        self.runon = 0
        self.cpu_at = NEVER          # the CPU's slot: cycle (NEVER: empty), insertion number, fn
        self._cpu_seq = 0
        self._cpu_fn = None

    # -- entries ---------------------------------------------------------------------------------
    def push(self, cycle: int, fn, priority: int = PRIO_PERIPHERAL) -> list:
        """Run `fn()` at `cycle`; returns the entry (for `cancel`)."""
        if cycle < self.now:
            raise ValueError(f"Scheduler.at: cycle {cycle} is in the past (now {self.now})")
        self._seq = seq = self._seq + 1
        entry = [cycle, priority, seq, fn]
        _heappush(self._heap, entry)
        if cycle < self.horizon:
            self.horizon = cycle
            if cycle <= self.runon:
                self.runon = cycle - 1
        return entry

    def reserve(self, n: int) -> int:
        """Take n consecutive insertion numbers; returns the first (see `push_reserved`)."""
        first = self._seq + 1
        self._seq += n
        return first

    def push_reserved(self, cycle: int, seq: int, fn, priority: int = PRIO_PERIPHERAL) -> list:
        """`push` with an insertion number taken earlier by `reserve`."""
        if cycle < self.now:
            raise ValueError(f"Scheduler.at: cycle {cycle} is in the past (now {self.now})")
        entry = [cycle, priority, seq, fn]
        _heappush(self._heap, entry)
        if cycle < self.horizon:
            self.horizon = cycle
            if cycle <= self.runon:
                self.runon = cycle - 1
        return entry

    @staticmethod
    def cancel(entry) -> None:
        entry[3] = None

    @staticmethod
    def pending(entry) -> bool:
        return entry is not None and entry[3] is not None

    @staticmethod
    def entry_cycle(entry) -> int:
        return entry[0]

    # -- the CPU's slot ---------------------------------------------------------------------------
    def set_cpu(self, cycle: int, fn) -> None:
        """The CPU resumes with `fn()` at `cycle`, at priority PRIO_CPU (the slot must be empty)."""
        self._seq = seq = self._seq + 1
        self.cpu_at = cycle
        self._cpu_seq = seq
        self._cpu_fn = fn

    def clear_cpu(self) -> None:
        self.cpu_at = NEVER

    def cpu_to_heap(self, fn) -> list:
        """Move the slot's resumption into the heap as an entry running `fn` (its place kept)."""
        entry = self.push_reserved(self.cpu_at, self._cpu_seq, fn, PRIO_CPU)
        self.cpu_at = NEVER
        return entry

    def at(self, cycle: int, fn, priority: int = PRIO_PERIPHERAL) -> Event:
        if cycle < self.now:
            raise ValueError(f"Scheduler.at: cycle {cycle} is in the past (now {self.now})")
        self._seq = seq = self._seq + 1
        ev = Event((cycle, priority, seq, fn))
        _heappush(self._heap, ev)
        if cycle < self.horizon:
            self.horizon = cycle
            if cycle <= self.runon:
                self.runon = cycle - 1
        return ev

    def after(self, cycles: int, fn, priority: int = PRIO_PERIPHERAL) -> Event:
        return self.at(self.now + cycles, fn, priority)

    # -- time ------------------------------------------------------------------------------------
    def next_cycle(self):
        """Cycle of the next live entry (the CPU's slot included), or None."""
        heap = self._heap
        while heap and heap[0][3] is None:
            _heappop(heap)
        self.horizon = h = heap[0][0] if heap else NEVER
        h = min(h, self.cpu_at)
        return None if h == NEVER else h

    def run_until(self, cycle: int) -> None:
        """Run every entry due at or before `cycle`; then time stands at `cycle`."""
        if cycle < self.now:
            raise ValueError(f"Scheduler.run_until: cycle {cycle} is before now ({self.now})")
        heap = self._heap
        pop = _heappop
        n = 0
        while True:
            h = self.horizon
            c = self.cpu_at
            if c < h or (c == h and c != NEVER and heap[0][1] and heap[0][2] > self._cpu_seq):
                if c > cycle:
                    break
                # the CPU's slot comes first: it runs where its entry would have
                self.now = c
                self.cpu_at = NEVER
                self.runon = cycle if cycle < h else h - 1
                self._cpu_fn()
                continue
            if h > cycle:
                break
            ev = pop(heap)
            self.horizon = h = heap[0][0] if heap else NEVER
            fn = ev[3]
            if fn is None:
                continue
            self.now = t = ev[0]
            ev[3] = None
            n += 1
            # Only the CPU's own entries may let time run on: a peripheral's entry may wake a
            # routine and still have work to do at this cycle after it.
            t = cycle if ev[1] else t
            self.runon = t if t < h else h - 1
            fn()
        self.events_run += n
        self.now = cycle
        self.runon = cycle if cycle < self.horizon else self.horizon - 1

    def run_for(self, seconds: float) -> None:
        self.run_until(self.now + round(seconds * self.fcy_hz))
