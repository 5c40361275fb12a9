"""The trace tools on a long gondola trace: what a traced run costs, and how fast the query API,
the VCD export and the timeline export go (figures printed, never asserted).

    .venv/bin/python benchmarks/bench_trace_tools.py [VIRTUAL_S] [--scenario NAME] [--keep DIR]

Flies the scenario (default checkout, 60 s) twice, untraced and traced with the bench's probes
(the CPU time of each, in this process), then on the trace: Trace.load, the ISR runs, every
source's latencies and periods, the lines, the CPU load; export_vcd; export_timeline (the whole
trace, and its first second). CPU times (time.process_time), per record where it says so.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from firmware_emu.mcu.trace.perfetto_export import export_timeline  # noqa: E402
from firmware_emu.mcu.trace.vcd_export import export_vcd  # noqa: E402
from firmware_emu.testing import Trace, fly  # noqa: E402


def _cpu(fn):
    t0 = time.process_time()
    out = fn()
    return time.process_time() - t0, out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("virtual_s", nargs="?", type=float, default=60.0)
    p.add_argument("--scenario", default="checkout")
    p.add_argument("--keep", help="fly into this directory and keep the files")
    args = p.parse_args(argv)
    work = args.keep or tempfile.mkdtemp(prefix="bench_trace_tools_")
    s = args.virtual_s
    plain_s, _ = _cpu(lambda: fly(args.scenario, out_dir=os.path.join(work, "plain"), duration_s=s))
    traced_s, run = _cpu(lambda: fly(args.scenario, out_dir=os.path.join(work, "traced"), duration_s=s, trace=True))
    size = os.path.getsize(run.trace_path)
    print(f"{args.scenario}, {s:g} virtual s: untraced {plain_s:.2f} s CPU, traced (probes) {traced_s:.2f} s CPU "
          f"({traced_s / plain_s:.2f}x); trace {size / 1e6:.1f} MB")
    load_s, t = _cpu(lambda: Trace.load(run.trace_path))
    n = len(t.arrays)
    runs_s, runs = _cpu(lambda: t.runs)
    print(f"Trace.load: {n} records in {load_s:.3f} s ({load_s / n * 1e9:.0f} ns a record); "
          f"ISR runs: {len(runs)} in {runs_s:.3f} s")

    def queries():
        for src in t.sources:
            q = t.irq(src)
            q.percentile(q.latencies, 99), q.periods, q.service.max() if q.count else 0
        for pin in ("U1TX", "U1RX", "U2RX"):
            t.line(pin).bursts()
        t.cpu_load(window_s=0.01)
        t.pin("PWM1H").pulses()
    q_s, _ = _cpu(queries)
    print(f"every source's latency p99, periods, service; three lines' bursts; CPU load; ESC pulses: {q_s:.3f} s")
    vcd = os.path.join(work, "traced", "t.vcd")
    v_s, _ = _cpu(lambda: export_vcd(run.trace_path, vcd))
    print(f"export_vcd: {v_s:.2f} s ({v_s / n * 1e6:.2f} us a record); VCD {os.path.getsize(vcd) / 1e6:.1f} MB")
    js = os.path.join(work, "traced", "t.json")
    j_s, events = _cpu(lambda: export_timeline(run.trace_path, js))
    print(f"export_timeline: {events} events in {j_s:.2f} s; JSON {os.path.getsize(js) / 1e6:.1f} MB")
    js1 = os.path.join(work, "traced", "t1.json")
    j1_s, events1 = _cpu(lambda: export_timeline(run.trace_path, js1, start_s=0.0, end_s=1.0))
    print(f"export_timeline --to 1: {events1} events in {j1_s:.2f} s")
    if not args.keep:
        import shutil
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
