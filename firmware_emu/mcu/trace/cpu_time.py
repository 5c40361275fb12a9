"""Where the CPU's time went, from a trace with the bench's probes (probes.py): main's idle
time, its busy-waits, and the CPU load per window, as numpy arrays.

Main idles from a `yield IDLE` until an interrupt is taken (the CPU model counts that time as
idle, cpu.py `_account`); the IDLE record spans to when main ran again, after the ISRs, so the
idle part is the record's start up to the first ISR vector (or IPL rise) after it. CPU load = 1 - idle share,
the summary's `cpu.load` (exactly, over the same span: tests/firmware_emu/testing).
"""
from __future__ import annotations

import numpy as np

from .probes import WAIT_PREFIX

__all__ = ["idle_intervals", "wait_intervals", "load_windows", "isr_busy_intervals"]


def idle_intervals(t, runs):
    """(starts, ends) of main's idle time, or None for a trace without IDLE records."""
    c, v = t.select("IDLE")
    if not len(c) and not t.mask("END").any():
        return None               # not a trace with the probes: main's time is not in it
    start = c - v.astype(np.int64)
    # idle ends when the CPU takes an interrupt: a run's vector, or an IPL rise (main, idle,
    # cannot raise it; the rise is there even for an interrupt taken just before the trace
    # stopped, whose run has no ISR_ENTER yet)
    ic, iv = t.select("IPL")
    iv = iv.astype(np.int64)
    rises = ic[iv > np.concatenate([[0], iv[:-1]])] if len(ic) else ic
    taken = np.union1d(runs.vector[runs.depth == 1], rises)
    k = np.searchsorted(taken, start, "left")
    first = np.where(k < len(taken), taken[np.minimum(k, max(len(taken) - 1, 0))], c) if len(taken) else c
    return start, np.minimum(c, first)


def wait_intervals(t, routine=None):
    """(labels, starts, ends) of the busy-waits (WAIT records), of one routine ("main", "T1")
    or all."""
    labels, starts, ends = [], [], []
    for name in t.names_of("WAIT", WAIT_PREFIX):
        r = name[len(WAIT_PREFIX):].split(".", 1)
        if routine is not None and r[0] != routine:
            continue
        c, v = t.select("WAIT", name)
        labels += [name[len(WAIT_PREFIX):]] * len(c)
        starts.append(c - v.astype(np.int64))
        ends.append(c)
    if not starts:
        return np.array([], dtype=object), np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    starts, ends = np.concatenate(starts), np.concatenate(ends)
    o = np.argsort(starts, kind="stable")
    return np.array(labels, dtype=object)[o], starts[o], ends[o]


def isr_busy_intervals(runs):
    """(starts, ends) of the time spent in ISRs: the outermost runs, vector to RETFIE's end."""
    top = runs.depth == 1
    return runs.vector[top], runs.exit[top]


def _covered(starts, ends, edges):
    """Cycles of [starts, ends) (disjoint, sorted) inside each [edges[i], edges[i+1])."""
    if not len(starts):
        return np.zeros(len(edges) - 1)
    o = np.argsort(starts, kind="stable")
    s, e = starts[o].astype(np.float64), ends[o].astype(np.float64)
    cum = np.concatenate([[0.0], np.cumsum(e - s)])

    def upto(x):            # total covered before x
        k = np.searchsorted(s, x, "right")          # intervals starting before x
        inside = np.clip(x - s[np.maximum(k - 1, 0)], 0, e[np.maximum(k - 1, 0)] - s[np.maximum(k - 1, 0)])
        return cum[np.maximum(k - 1, 0)] + np.where(k > 0, inside, 0.0)
    u = upto(np.asarray(edges, dtype=np.float64))
    return np.diff(u)


def load_windows(t, runs, window_cycles, start=0, end=None):
    """(window starts, load 0..1, kind) per window of `window_cycles`: kind "cpu" (1 - idle
    share; needs IDLE records) or "isr" (share of time in ISRs, for a trace without them)."""
    end = t.last_cycle if end is None else end
    edges = np.arange(start, end + window_cycles, window_cycles, dtype=np.int64)
    edges[-1] = min(edges[-1], max(end, start + 1))
    idle = idle_intervals(t, runs)
    if idle is not None:
        frac = _covered(idle[0], idle[1], edges) / np.diff(edges)
        return edges[:-1], 1.0 - frac, "cpu"
    s, e = isr_busy_intervals(runs)
    if not len(s):
        return edges[:-1], np.zeros(len(edges) - 1), "isr"
    return edges[:-1], _covered(s, e, edges) / np.diff(edges), "isr"
