"""One interrupt source's timing in a trace, as numpy arrays of cycles (trace_query.Trace.irq).

    t1 = trace.irq("T1")
    t1.requests        # every flag rise (the hardware's request), cycles
    t1.entries         # every ISR's first instruction
    t1.exits           # every RETFIE's end
    t1.periods         # np.diff(requests)
    t1.latencies       # entry - its request, per ISR run (the summary's latency)
    t1.service         # per run: entry + body + RETFIE, nested ISRs excluded
    t1.preemptions     # per run: ISRs that preempted it
    t1.depth           # per run: stack depth when taken (1 = over main)
    t1.percentile(t1.latencies, 99)

Runs (entries, exits, latencies, ...) are in entry order; `requests` and `periods` are every
flag rise, also those of a polled source that has no ISR. Latency, service time and depth are
the MCU model's own definitions (docs/mcu.md "Statistics"); on the same run they equal the
summary's figures exactly (tests/firmware_emu/testing). Runs cut short by a reset or by the end
of the trace have `cut` set; their service time counts to that cycle.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["IrqTiming", "percentile"]


def percentile(values, p):
    """Smallest value v with at least p % of the samples <= v (nearest rank, as the summary's
    latency p99); None for no samples."""
    v = np.sort(np.asarray(values))
    n = len(v)
    if not n:
        return None
    if float(p).is_integer():
        rank = -(-n * int(p) // 100)             # ceil(n p / 100), in integers (stats.py)
    else:
        rank = math.ceil(n * p / 100)
    return v[min(max(rank, 1), n) - 1].item()


class IrqTiming:
    def __init__(self, trace, source, run_mask=None, request_mask=None):
        self.trace = trace
        self.source = source
        self.fcy_hz = trace.fcy_hz
        runs = trace.runs
        all_runs = runs.of(source)
        self._run_idx = np.flatnonzero(all_runs if run_mask is None else all_runs & run_mask)
        c, v = trace.arrays.select("FLAG", "irq." + source)
        rises = c[v == 1]
        self._all_requests = rises
        self.requests = rises if request_mask is None else rises[request_mask(rises)]
        self.clears = c[v == 0]
        self.missed = trace.arrays.select("MISSED", "irq." + source)[0]
        r = self._run_idx
        self.vectors = runs.vector[r]
        self.entries = runs.enter[r]
        self.exits = runs.exit[r]
        self.cut = runs.cut[r]
        self.service = runs.service[r]
        self.preemptions = runs.preemptions[r]
        self.depth = runs.depth[r]
        self.run_index = r                       # into trace.runs
        # the request a run answers: the last rise at or before its vector (the CPU keeps the
        # flag's cycle when it takes the interrupt; a rise during the entry is another request)
        k = np.searchsorted(rises, self.vectors, "right") - 1
        ok = k >= 0
        self.request_of_run = np.where(ok, rises[np.maximum(k, 0)], -1)
        self.latencies = np.where(ok, self.entries - self.request_of_run, -1)

    # -- derived -------------------------------------------------------------------------------
    @property
    def count(self):
        """ISR runs (the summary's `count`)."""
        return len(self.entries)

    @property
    def periods(self):
        """Cycles between successive requests (flag rises)."""
        return np.diff(self.requests)

    @property
    def entry_periods(self):
        """Cycles between successive ISR entries (the period as the ISR sees it, with jitter)."""
        return np.diff(self.entries)

    @property
    def preempted_by(self):
        """For each run, the sources of the runs that preempted it (a list of lists)."""
        runs = self.trace.runs
        parent = runs.parent
        kids = {}
        for i in np.flatnonzero(np.isin(parent, self._run_idx)).tolist():
            kids.setdefault(int(parent[i]), []).append(runs.source[i])
        return [kids.get(int(r), []) for r in self._run_idx.tolist()]

    @staticmethod
    def percentile(values, p):
        return percentile(values, p)

    def seconds(self, cycles):
        return np.asarray(cycles, dtype=np.float64) / self.fcy_hz

    # -- windows -------------------------------------------------------------------------------
    def between(self, start_cycle, end_cycle):
        """The runs whose request, and the requests that, fall in [start, end)."""
        return self.during([(start_cycle, end_cycle)])

    def during(self, intervals):
        """The runs whose request falls in one of `intervals` ([(start, end), ...] cycles,
        sorted, not overlapping), and the requests that do."""
        iv = np.asarray(intervals, dtype=np.int64).reshape(-1, 2)

        def inside(c):
            k = np.searchsorted(iv[:, 0], c, "right") - 1
            return (k >= 0) & (c < iv[np.maximum(k, 0), 1])
        mask = np.zeros(len(self.trace.runs), dtype=bool)
        mask[self._run_idx] = inside(self.request_of_run)
        return IrqTiming(self.trace, self.source, run_mask=mask, request_mask=inside)

    def __repr__(self):
        return f"<IrqTiming {self.source}: {len(self.requests)} requests, {self.count} ISR runs>"
