"""Every ISR run of a trace, rebuilt from its ISR_ENTER / ISR_EXIT / RESET records (numpy).

    runs = isr_instances(arrays, entry_latency_cycles=4)
    runs.source[i], runs.enter[i], runs.exit[i], runs.vector[i], runs.depth[i], ...

One entry per ISR_ENTER, in file order. The trace has, per run, the cycle of the ISR's first
instruction (ISR_ENTER, after the entry latency) and the end of its RETFIE (ISR_EXIT); the CPU
model (cpu.py) takes an interrupt `entry_latency_cycles` before its first instruction, and an
interrupt of higher priority can preempt that entry too. From these:

- the pairs: ENTER/EXIT records nest like brackets (a preempted ISR stays on the stack until
  the one above it returns); the k-th bracket level's records alternate ENTER, EXIT, so a stable
  sort by (level, position) pairs them. A RESET closes every open run (`cut`); so does the end of
  the trace.
- `vector`: the cycle the CPU took the interrupt. It is `enter - L` (L = entry latency) unless
  higher-priority runs preempted the entry. A run S that ended less than the entry's remaining
  cycles before X's first instruction must have run inside X's entry (had X been taken after S
  returned, X's first instruction would be at least L later): walking back from X's ENTER over
  such runs, with the budget of L cycles left, gives X's vector exactly. Only those few runs
  (gap < L) are walked in Python; the rest is vectorised.
- `depth`: the CPU's stack depth when it took the interrupt (1 = it preempted main; the
  summary's `max_nesting` is its maximum), counted as the runs open at the vector.
- `parent`: the run it preempted (-1: main); `preemptions`: how many runs preempted this one.
- `service`: the cycles the run held the CPU (entry + body + RETFIE, nested runs excluded: the
  summary's service time): `exit - enter + L` minus, for each run nested in its body, that run's
  own `exit - enter + L` (a run nested in X's entry is counted in X's `enter - vector`).
These agree exactly with the MCU's own statistics for the same run (tested against summary.json).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .reader import TraceFormatError
from .tracer import KINDS

__all__ = ["IsrInstances", "isr_instances", "DEFAULT_ENTRY_LATENCY_CYCLES"]

DEFAULT_ENTRY_LATENCY_CYCLES = 4      # the MCU model's default (dspic30f4011.py, REFERENCE.md sec 2)
NO_EXIT = -1


@dataclass
class IsrInstances:
    source: np.ndarray       # name of each run's source (object array of str, "T1")
    source_id: np.ndarray    # its trace name id
    enter: np.ndarray        # first instruction (int64 cycles)
    exit: np.ndarray         # end of RETFIE, or the cycle it was cut (reset / end of trace)
    cut: np.ndarray          # bool: never returned (a reset, or the trace ended first)
    vector: np.ndarray       # the CPU took the interrupt here
    depth: np.ndarray        # stack depth at the vector (1 = over main)
    parent: np.ndarray       # index of the run it preempted, -1 = main
    preemptions: np.ndarray  # runs that preempted this one
    service: np.ndarray      # cycles of its own (entry + body + RETFIE), nested runs excluded
    entry_latency_cycles: int

    def __len__(self):
        return len(self.enter)

    def of(self, source):
        """Boolean mask of the runs of `source`."""
        return self.source == source


def isr_instances(t, entry_latency_cycles=DEFAULT_ENTRY_LATENCY_CYCLES) -> IsrInstances:
    """`t`: a TraceArrays. Raises TraceFormatError if the brackets do not match (an ISR_EXIT of
    another source than the open run's, or one with no run open): a corrupt trace."""
    L = int(entry_latency_cycles)
    ke, kx, kr = KINDS["ISR_ENTER"], KINDS["ISR_EXIT"], KINDS["RESET"]
    m = np.isin(t.kind, [ke, kx, kr])
    kind = t.kind[m]
    cyc = t.cycle[m]
    nid = t.name_id[m]
    is_e = kind == ke
    is_x = kind == kx
    is_r = kind == kr
    step = is_e.astype(np.int64) - is_x.astype(np.int64)
    seg = np.cumsum(is_r)                                   # a reset starts a new segment
    total = np.cumsum(step)
    at_reset = np.zeros(int(seg[-1]) + 1 if len(seg) else 1, dtype=np.int64)
    if is_r.any():
        at_reset[seg[is_r]] = total[is_r]
    depth_after = total - at_reset[seg]                     # open runs after each record
    if (depth_after < 0).any():
        b = int(np.flatnonzero(depth_after < 0)[0])
        raise TraceFormatError(f"{t.path}: ISR_EXIT of {t.names[nid[b]]} at cycle {cyc[b]} with no ISR in service")
    level = np.where(is_e, depth_after, depth_after + 1)    # bracket level of ENTER / EXIT
    idx = np.flatnonzero(is_e | is_x)
    order = idx[np.lexsort((idx, level[idx], seg[idx]))]    # by segment, level, position
    e_pos = np.flatnonzero(is_e[order])
    nxt = e_pos + 1
    has_next = nxt < len(order)
    closes = np.zeros(len(e_pos), dtype=bool)
    cand = nxt[has_next]
    ok = is_x[order[cand]] & (seg[order[cand]] == seg[order[e_pos[has_next]]]) \
        & (level[order[cand]] == level[order[e_pos[has_next]]])
    closes[np.flatnonzero(has_next)[ok]] = True
    e_rec = order[e_pos]                                    # record index of each ENTER ...
    x_rec = np.full(len(e_pos), -1, dtype=np.int64)
    x_rec[closes] = order[e_pos[closes] + 1]               # ... and of its EXIT
    # ENTERs in file order
    fo = np.argsort(e_rec, kind="stable")
    e_rec, x_rec = e_rec[fo], x_rec[fo]
    n = len(e_rec)
    source_id = nid[e_rec]
    closed = x_rec >= 0
    if closed.any() and (nid[x_rec[closed]] != source_id[closed]).any():
        b = int(np.flatnonzero(closed & (nid[np.maximum(x_rec, 0)] != source_id))[0])
        raise TraceFormatError(f"{t.path}: ISR_EXIT of {t.names[nid[x_rec[b]]]} at cycle {cyc[x_rec[b]]} "
                               f"closes {t.names[source_id[b]]}, which entered at cycle {cyc[e_rec[b]]}")
    enter = cyc[e_rec]
    # a run cut short ends at the next reset of its segment, or at the trace's last record
    reset_cycles = cyc[is_r]
    e_seg = seg[e_rec]
    end_of_trace = t.last_cycle
    if len(reset_cycles):
        last = len(reset_cycles) - 1
        cut_end = np.where(e_seg <= last, reset_cycles[np.minimum(e_seg, last)], end_of_trace)
    else:
        cut_end = np.full(n, end_of_trace, dtype=np.int64)
    exit_ = np.where(closed, cyc[np.maximum(x_rec, 0)], cut_end)
    lvl = level[e_rec]
    # naive parent: the last ENTER one level down, in the same segment, before this one
    parent = np.full(n, -1, dtype=np.int64)
    for d in np.unique(lvl[lvl > 1]):
        kids = np.flatnonzero(lvl == d)
        ups = np.flatnonzero(lvl == d - 1)
        k = np.searchsorted(ups, kids) - 1          # ENTER order = file order = index order
        parent[kids] = ups[k]
    span = exit_ - enter + L                                # naive: entry assumed unpreempted
    nested = np.bincount(parent[parent >= 0], weights=span[parent >= 0], minlength=n)
    service = (exit_ - enter + L - nested).astype(np.int64)
    # entry-phase preemptions: the previous run at the same level (same parent, same segment)
    # ended less than L cycles before this one's first instruction
    vector = enter - L
    true_parent = parent.copy()
    prev = np.full(n, -1, dtype=np.int64)
    key = np.lexsort((np.arange(n), parent, lvl, e_seg))
    same = (lvl[key[1:]] == lvl[key[:-1]]) & (parent[key[1:]] == parent[key[:-1]]) & (e_seg[key[1:]] == e_seg[key[:-1]])
    prev[key[1:][same]] = key[:-1][same]
    gap_ok = prev >= 0
    gap = np.where(gap_ok, enter - exit_[np.maximum(prev, 0)], L)
    walk = np.flatnonzero(gap_ok & (gap < L) & closed[np.maximum(prev, 0)])
    if len(walk):
        walk_prev = prev.copy()
        for x in walk:                                      # file order: earlier runs are final
            t_ = int(enter[x])
            budget = L
            s = int(prev[x])
            while s >= 0 and closed[s] and t_ - int(exit_[s]) < budget:
                budget -= t_ - int(exit_[s])
                true_parent[s] = x
                t_ = int(vector[s])
                s = int(walk_prev[s])
            vector[x] = t_ - budget
            walk_prev[x] = s
    # depth: runs open at the vector (a run that returned in that same cycle is gone)
    sv = np.sort(vector)
    sx = np.sort(exit_)
    depth = 1 + np.searchsorted(sv, vector, "left") - np.searchsorted(sx, vector, "right")
    preemptions = np.bincount(true_parent[true_parent >= 0], minlength=n)
    names = np.array([None] + [nm[4:] if nm and nm.startswith("irq.") else nm for nm in t.names[1:]],
                     dtype=object)
    return IsrInstances(source=names[source_id] if n else np.array([], dtype=object),
                        source_id=source_id, enter=enter, exit=exit_, cut=~closed, vector=vector,
                        depth=depth.astype(np.int64), parent=true_parent, preemptions=preemptions,
                        service=service, entry_latency_cycles=L)
