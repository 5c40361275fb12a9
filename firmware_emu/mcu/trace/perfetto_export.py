"""The interrupt timeline as Chrome trace-event JSON, for ui.perfetto.dev and chrome://tracing.

    python -m firmware_emu.mcu.trace.perfetto_export TRACE OUT.json [--from S] [--to S]
        [--load-window-ms MS] [--no-flags] [--entry-latency N]
    airship-emu run ... --timeline OUT.json

The JSON Object Format of the Trace Event Format (Google's "Trace Event Format" document):
`{"traceEvents": [...], "displayTimeUnit": "ns", "otherData": {...}}`, timestamps `ts` and
durations `dur` in microseconds (written with 3 decimals: exact nanoseconds, each cycle at
round(cycle x 1e9 / Fcy) ns as in the VCD). One process, the MCU; its tracks ("threads"):

  tid 0      main          main's busy-waits ("wait MI2CIF") and idle time ("idle") as slices
  tid 1..7   IPL n         each ISR run as a complete slice ("X") on the track of the IPL it ran
                           at, from the cycle the CPU took it (vector) to the end of its RETFIE;
                           inside it, child slices: "entry" (vector to first instruction),
                           "preempted by U2RX" for each run that preempted it (vector to RETFIE's
                           end of that run, which is itself a slice on its higher track), and
                           its own busy-waits. So slices nest exactly as the CPU stacked them.
                           args: request/vector/entry/exit cycles, latency and service cycles,
                           depth, preemptions.
  tid 9      flags         instants ("i"): each flag rise ("T1 flag") and each missed interrupt
                           ("T1 missed": the flag set again while pending)
  counters   ("C")         "CPU load" per window (1 - idle share, the summary's cpu.load; a trace
                           without the probes' IDLE records gives "ISR load"), "UART1 TX FIFO",
                           "UART2 RX FIFO", ... (words, probes.py)

The slices are the runs of isr_instances.py, which agree exactly with the summary's statistics.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

from .arrays import TraceArrays
from .cpu_time import idle_intervals, load_windows, wait_intervals
from .isr_instances import DEFAULT_ENTRY_LATENCY_CYCLES, isr_instances
from .reader import TraceFormatError

__all__ = ["export_timeline", "timeline_events", "main", "MAIN_TID", "FLAGS_TID"]

MAIN_TID = 0
FLAGS_TID = 9
PID = 1


def _us(ns):
    """Microseconds with 3 decimals from integer nanoseconds (exact, no float rounding)."""
    ns = int(ns)
    sign = "-" if ns < 0 else ""
    ns = abs(ns)
    return f"{sign}{ns // 1000}.{ns % 1000:03d}"


def timeline_events(trace_path, entry_latency_cycles=DEFAULT_ENTRY_LATENCY_CYCLES, start_s=None,
                    end_s=None, load_window_ms=1.0, flags=True):
    """(metadata dict, list of event dicts in time order)."""
    t = TraceArrays.load(trace_path)
    runs = isr_instances(t, entry_latency_cycles)
    fcy = t.fcy_hz
    end_mark, _ = t.select("END")
    end_cycle = int(end_mark[0]) if len(end_mark) else t.last_cycle
    lo = 0 if start_s is None else round(start_s * fcy)
    hi = end_cycle if end_s is None else round(end_s * fcy)
    scale = 1e9 / fcy

    def ns(c):
        return np.rint(np.asarray(c, dtype=np.float64) * scale).astype(np.int64)

    events = []      # (ts_ns, -dur_ns, seq, dict)
    seq = [0]

    def add(ts, dur, ev):
        seq[0] += 1
        events.append((int(ts), -int(dur), seq[0], ev))

    def slice_(name, cat, tid, c0, c1, args=None):
        t0, t1 = round(int(c0) * scale), round(int(c1) * scale)      # as ns() does, for one value
        ev = {"name": name, "cat": cat, "ph": "X", "pid": PID, "tid": int(tid), "ts": t0, "dur": t1 - t0}
        if args:
            ev["args"] = args
        add(t0, t1 - t0, ev)

    # the level each run ran at: the IPL right after its vector
    ic, iv = t.select("IPL")
    k = np.searchsorted(ic, runs.vector, "right") - 1
    level = np.where(k >= 0, iv[np.maximum(k, 0)].astype(np.int64), 0) if len(ic) else np.zeros(len(runs), dtype=np.int64)
    rises = {}
    for name in t.names_of("FLAG", "irq."):
        c, v = t.select("FLAG", name)
        rises[name[4:]] = c[v == 1]
    keep = (runs.vector >= lo) & (runs.vector < hi)
    children = {}
    for i in np.flatnonzero(runs.parent >= 0).tolist():
        children.setdefault(int(runs.parent[i]), []).append(i)
    w_labels, w_start, w_end = wait_intervals(t)
    isr_wait = {}          # routine -> (starts, ends, labels)
    for routine in sorted({lb.split(".", 1)[0] for lb in w_labels.tolist()}):
        m = np.array([lb.split(".", 1)[0] == routine for lb in w_labels.tolist()], dtype=bool)
        isr_wait[routine] = (w_start[m], w_end[m], w_labels[m])
    used_levels = set()
    for i in np.flatnonzero(keep).tolist():
        src = runs.source[i]
        lvl = int(level[i]) or 1
        used_levels.add(lvl)
        r = rises.get(src, np.zeros(0, dtype=np.int64))
        j = np.searchsorted(r, runs.vector[i], "right") - 1
        req = int(r[j]) if j >= 0 else None
        args = {"request_cycle": req, "vector_cycle": int(runs.vector[i]), "entry_cycle": int(runs.enter[i]),
                "exit_cycle": int(runs.exit[i]), "latency_cycles": (int(runs.enter[i]) - req) if req is not None else None,
                "service_cycles": int(runs.service[i]), "depth": int(runs.depth[i]),
                "preemptions": int(runs.preemptions[i])}
        if runs.cut[i]:
            args["cut"] = True
        slice_(src, "isr", lvl, runs.vector[i], runs.exit[i], args)
        if runs.enter[i] > runs.vector[i]:
            slice_("entry", "isr.entry", lvl, runs.vector[i], runs.enter[i])
        for c in children.get(i, ()):
            slice_(f"preempted by {runs.source[c]}", "isr.preempted", lvl, runs.vector[c], runs.exit[c],
                   {"by": runs.source[c], "run": int(c)})
        waits = isr_wait.get(src)
        if waits is not None:
            ws, we, wl = waits
            a = np.searchsorted(ws, runs.enter[i], "left")
            b = np.searchsorted(ws, runs.exit[i], "right")
            for q in range(a, b):
                if we[q] <= runs.exit[i]:
                    slice_(f"wait {wl[q].split('.', 1)[1]}", "wait", lvl, ws[q], we[q])
    # main: idle and busy-waits
    idle = idle_intervals(t, runs)
    if idle is not None:
        s, e = idle
        m = (e > s) & (s >= lo) & (s < hi)
        for a, b in zip(s[m].tolist(), e[m].tolist()):
            slice_("idle", "idle", MAIN_TID, a, b)
    if "main" in isr_wait:
        ws, we, wl = isr_wait["main"]
        for a, b, lb in zip(ws.tolist(), we.tolist(), wl.tolist()):
            if lo <= a < hi:
                slice_(f"wait {lb.split('.', 1)[1]}", "wait", MAIN_TID, a, b)
    # instants
    if flags:
        for src, c in rises.items():
            for x in ns(c[(c >= lo) & (c < hi)]).tolist():
                add(x, 0, {"name": f"{src} flag", "cat": "flag", "ph": "i", "s": "t", "pid": PID,
                           "tid": FLAGS_TID, "ts": x})
        for name in t.names_of("MISSED", "irq."):
            c, _ = t.select("MISSED", name)
            for x in ns(c[(c >= lo) & (c < hi)]).tolist():
                add(x, 0, {"name": f"{name[4:]} missed", "cat": "missed", "ph": "i", "s": "t", "pid": PID,
                           "tid": FLAGS_TID, "ts": x})
    # counters
    window = max(1, round(load_window_ms * 1e-3 * fcy))
    if hi > lo:
        starts, load, kind = load_windows(t, runs, window, start=lo, end=hi)
        label = "CPU load" if kind == "cpu" else "ISR load"
        for x, v in zip(ns(starts).tolist(), load.tolist()):
            add(x, 0, {"name": label, "ph": "C", "pid": PID, "ts": x, "args": {"percent": round(100 * v, 4)}})
    for name in t.names_of("FIFO"):
        c, v = t.select("FIFO", name)
        depth = np.cumsum(v.view(np.int32).astype(np.int64))
        uart, d = name.split(".")
        label = f"{uart.upper()} {d.split('_')[0].upper()} FIFO"
        m = (c >= lo) & (c < hi)
        for x, dp in zip(ns(c[m]).tolist(), depth[m].tolist()):
            add(x, 0, {"name": label, "ph": "C", "pid": PID, "ts": x, "args": {"words": dp}})
    events.sort(key=lambda e: e[:3])
    meta = {"fcy_hz": fcy, "trace": os.path.basename(os.fspath(trace_path)),
            "entry_latency_cycles": int(entry_latency_cycles), "start_cycle": lo, "end_cycle": hi,
            "time": "ts/dur in us; each cycle at round(cycle x 1e9 / Fcy) ns"}
    tracks = [(MAIN_TID, "main (IPL 0)")] + [(lv, f"IPL {lv}") for lv in sorted(used_levels, reverse=True)]
    if flags:
        tracks.append((FLAGS_TID, "interrupt flags"))
    head = [{"name": "process_name", "ph": "M", "pid": PID, "args": {"name": f"dsPIC30F4011 (Fcy {fcy} Hz)"}}]
    for order, (tid, name) in enumerate(tracks):
        head.append({"name": "thread_name", "ph": "M", "pid": PID, "tid": tid, "args": {"name": name}})
        head.append({"name": "thread_sort_index", "ph": "M", "pid": PID, "tid": tid, "args": {"sort_index": order}})
    return meta, head + [e[3] for e in events]


def export_timeline(trace_path, json_path, entry_latency_cycles=DEFAULT_ENTRY_LATENCY_CYCLES, start_s=None,
                    end_s=None, load_window_ms=1.0, flags=True):
    """Write the timeline JSON; returns the number of events."""
    meta, events = timeline_events(trace_path, entry_latency_cycles, start_s, end_s, load_window_ms, flags)
    with open(json_path, "w") as f:
        f.write('{"displayTimeUnit": "ns",\n "otherData": ' + json.dumps(meta) + ',\n "traceEvents": [\n')
        for n, ev in enumerate(events):
            f.write((",\n" if n else "") + _event_json(ev))
        f.write("\n]}\n")
    return len(events)


def _event_json(ev):
    """One event; ts and dur (integer ns here) as exact microsecond decimals."""
    parts = []
    for k, v in ev.items():
        if k in ("ts", "dur"):
            parts.append(f'"{k}": {_us(v)}')
        else:
            parts.append(f'"{k}": {json.dumps(v)}')
    return "{" + ", ".join(parts) + "}"


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m firmware_emu.mcu.trace.perfetto_export",
                                description="An MCU event trace as Chrome trace-event JSON (ui.perfetto.dev, "
                                            "chrome://tracing): ISRs per priority level, main's busy-waits, "
                                            "flags, CPU load and UART FIFO depth.")
    p.add_argument("trace", help="binary trace (airship-emu run --vcd/--timeline keep FILE.mcutrace)")
    p.add_argument("out", help="JSON file to write")
    p.add_argument("--from", dest="start_s", type=float, help="start at this virtual second")
    p.add_argument("--to", dest="end_s", type=float, help="end at this virtual second")
    p.add_argument("--load-window-ms", type=float, default=1.0, help="CPU load counter window (default 1 ms)")
    p.add_argument("--no-flags", action="store_true", help="leave out the flag instants (smaller files)")
    p.add_argument("--entry-latency", type=int, default=DEFAULT_ENTRY_LATENCY_CYCLES,
                   help=f"the MCU's entry latency in cycles (default {DEFAULT_ENTRY_LATENCY_CYCLES}, the model's)")
    args = p.parse_args(argv)
    for name, v in (("--from", args.start_s), ("--to", args.end_s)):
        if v is not None and not v >= 0:
            print(f"perfetto_export: error: {name}: must be >= 0, got {v}", file=sys.stderr)
            return 2
    if args.start_s is not None and args.end_s is not None and args.end_s <= args.start_s:
        print(f"perfetto_export: error: --to: must be after --from ({args.start_s}), got {args.end_s}", file=sys.stderr)
        return 2
    if not args.load_window_ms > 0:
        print(f"perfetto_export: error: --load-window-ms: must be > 0, got {args.load_window_ms}", file=sys.stderr)
        return 2
    if args.entry_latency < 0:
        print(f"perfetto_export: error: --entry-latency: must be >= 0, got {args.entry_latency}", file=sys.stderr)
        return 2
    try:
        export_timeline(args.trace, args.out, args.entry_latency, args.start_s, args.end_s,
                        args.load_window_ms, not args.no_flags)
    except (TraceFormatError, OSError) as e:
        print(f"perfetto_export: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
