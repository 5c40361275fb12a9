"""Real-time factor of the MCU model under the thesis's interrupt load (no plant, no devices).

Two variants of the telemetry firmware (benchmarks/thesis_load.py): "busy" (the T1 ISR writes the
37-byte packet itself, busy-waiting on UTXBF) and "interrupt" (T1 fills a RAM ring, the U1TX ISR
drains it 4 bytes per interrupt). For each: virtual seconds, wall seconds (best of --repeat runs,
with the spread), real-time factor (also per CPU second of this process), scheduler events per wall
second and the run's interrupt statistics. Then the cost of tracing (on/off, same process) and a cProfile summary.
The machine is shared (2 cores): figures are noisy; ratios measured in one process are steadier.
Usage: python benchmarks/bench_mcu.py [virtual_seconds] [--no-profile] [--tx=busy|interrupt|both]
       [--repeat=N]      (bad arguments: a usage line and the problem, exit 2)
"""
import argparse
import cProfile
import io
import os
import pstats
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from thesis_load import TX_VARIANTS, build  # noqa: E402


def run(virtual_s, tx, trace_path=None):
    mcu, acc, radio = build(tx=tx)
    tracer = mcu.trace_to(trace_path) if trace_path is not None else None
    mcu.power_on()
    c0, t0 = time.process_time(), time.perf_counter()
    mcu.run_for(virtual_s)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    if tracer is not None:
        mcu.stop_trace()
    run.cpu_s = cpu
    return mcu, wall, radio, tracer


def _positive_float(text):
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"virtual_seconds must be a number of seconds, got {text!r}") from None
    if not v > 0 or v == float("inf"):
        raise argparse.ArgumentTypeError(f"virtual_seconds must be positive and finite, got {text!r}")
    return v


def _positive_int(text):
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--repeat must be a whole number, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"--repeat must be at least 1, got {v}")
    return v


def parse_args(argv=None):
    p = argparse.ArgumentParser(prog="benchmarks/bench_mcu.py",
                                description="Real-time factor of the MCU model under the thesis's interrupt load.")
    p.add_argument("virtual_seconds", nargs="?", type=_positive_float, default=60.0,
                   help="virtual seconds per run (default 60)")
    p.add_argument("--no-profile", action="store_true", help="skip the cProfile summary")
    p.add_argument("--tx", choices=(*TX_VARIANTS, "both"), default="both", help="telemetry variant(s)")
    p.add_argument("--repeat", type=_positive_int, default=3, help="runs per variant; the best is kept (default 3)")
    return p.parse_args(argv)


def report(tx, virtual_s, repeat):
    walls, cpus = [], []
    for _ in range(repeat):
        mcu, wall, radio, _ = run(virtual_s, tx)
        walls.append(wall)
        cpus.append(run.cpu_s)
    best = min(walls)
    ev = mcu.sched.events_run
    print(f"== tx={tx} ==")
    print(f"virtual seconds      {virtual_s:.1f}")
    print(f"wall seconds         {best:.3f}  (best of {repeat}; worst {max(walls):.3f})")
    print(f"real-time factor     {virtual_s / best:.1f}x   (aim: 200x; worst run {virtual_s / max(walls):.1f}x)")
    print(f"per CPU second       {virtual_s / min(cpus):.1f}x   (process time, less sensitive to other "
          f"processes on the shared cores)")
    print(f"scheduler events     {ev}  ({ev / virtual_s:.0f} per virtual s, {ev / best:.0f} per wall s)")
    print(f"radio bytes sent     {radio.frames_sent}  UART1 TX overflows {mcu.uart1.tx_overflows}  "
          f"UART2 overruns {mcu.uart2.rx_overruns}")
    st = mcu.stats()
    print(f"CPU load             {st.cpu_load * 100:.2f} %   max nesting {st.max_nesting}")
    print(f"{'source':6} {'count':>7} {'lat min':>7} {'mean':>9} {'p99':>6} {'max':>7} {'load %':>7} {'missed':>6} {'nest':>4}")
    for s in st.sources.values():
        print(f"{s.name:6} {s.count:7d} {s.latency_min_cycles or 0:7d} {s.latency_mean_cycles or 0:9.1f} "
              f"{s.latency_p99_cycles or 0:6d} {s.latency_max_cycles or 0:7d} {s.cpu_load * 100:7.3f} "
              f"{s.missed:6d} {s.max_nesting:4d}")
    return best


def main(argv=None):
    args = parse_args(argv)
    virtual_s, repeat = args.virtual_seconds, args.repeat
    variants = TX_VARIANTS if args.tx == "both" else (args.tx,)
    best = {tx: report(tx, virtual_s, repeat) for tx in variants}
    if len(best) == 2:
        print(f"interrupt / busy     {best['interrupt'] / best['busy']:.2f}x wall time")
    # tracing cost, measured in this process: same load, 3 virtual s, trace off vs streamed to a
    # file, alternated 3 times; the minimum of each is kept (the machine is shared and noisy)
    tx = variants[0]
    offs, ons = [], []
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "bench.trc")
        for _ in range(3):
            offs.append(run(3.0, tx)[1])
            _, wall, _, tracer = run(3.0, tx, path)
            ons.append(wall)
            size = os.path.getsize(path)
    print(f"trace on / off       {min(ons) / min(offs):.2f}x wall time (tx={tx}; {tracer.records / 3:.0f} "
          f"records, {size / 3 / 1024:.0f} KiB per virtual s)")
    if not args.no_profile:
        for tx in variants:
            prof = cProfile.Profile()
            mcu2, _, _ = build(tx=tx)
            mcu2.power_on()
            prof.enable()
            mcu2.run_for(min(virtual_s, 10.0))
            prof.disable()
            out = io.StringIO()
            pstats.Stats(prof, stream=out).sort_stats("tottime").print_stats(15)
            print(f"cProfile tx={tx} (10 virtual s, sorted by own time; profiling inflates small calls):")
            print("\n".join(out.getvalue().splitlines()[:40]))


if __name__ == "__main__":
    main()
