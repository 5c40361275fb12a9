"""Sweep throughput: flights per minute on 1 and 2 local workers and on a Dask LocalCluster of 2
worker processes over loopback TCP, the parallel efficiency, the per-flight overhead of
dispatch and collection, and from those an estimate for a 10 000-flight envelope on 64 workers.

    .venv/bin/python benchmarks/bench_sweep.py [--flights N] [--virtual-s S] [--no-dask]
                                               [--estimate-virtual-s S]

Every figure is measured in this run against this run's own references (the machine is shared:
wall figures are noisy; re-run it for today's numbers):
- a flight in this process, serially (fly(), no pool): the flight's own cost, the reference
  every engine is compared with;
- each engine on the same N-flight sweep (thesis-wind-3-30, one axis of N wind speeds, one
  seed, S virtual seconds), the pool warmed first (its workers started and the rig imported:
  that is a one-off cost per sweep, printed separately);
- the round trip of an empty task on each engine (one in flight at a time): the dispatch and
  collection overhead alone, without a flight;
- in the sweep, the workers' time not spent flying (workers x the span from the first flight
  submitted to the last row kept, minus the flights' own wall time in the workers), per flight:
  what the engine and the runner cost each flight, the tail of the sweep included.
The estimate scales a flight's CPU seconds in a Dask worker per virtual second to the envelope's
flight length and adds the idle time per flight measured on the LocalCluster; it assumes 64
workers each with a core as fast as one here (the scheduler's load is well under one task a
second, far from its limits). CPU seconds do not depend on what else the machine runs; the
wall figures (flights/min, efficiency) do: run it on an idle machine for those.
"""
from __future__ import annotations

import argparse
import datetime
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from firmware_emu.sweep.engine import DaskEngine, LocalEngine  # noqa: E402
from firmware_emu.sweep.flight import fly  # noqa: E402
from firmware_emu.sweep.runner import run_sweep  # noqa: E402
from firmware_emu.sweep.spec import load_spec  # noqa: E402


def empty_task(x):
    return x


def _warm(engine, workers: int) -> float:
    """Start the engine's workers and import the flight code in each; the seconds it took."""
    t0 = time.perf_counter()
    futs = [engine.submit(_import_rig, i) for i in range(max(workers, 1) * 2)]
    for f in futs:
        while not engine.wait([f], 1.0):
            pass
        engine.outcome(f)
    return time.perf_counter() - t0


def _import_rig(i):
    import firmware_emu.bench  # noqa: F401
    import firmware_emu.sweep.flight  # noqa: F401
    return i


def round_trip_ms(engine, n: int) -> float:
    times = []
    for i in range(n):
        t0 = time.perf_counter()
        f = engine.submit(empty_task, i)
        while not engine.wait([f], 1.0):
            pass
        engine.outcome(f)
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3


def spec_file(d: pathlib.Path, flights: int, virtual_s: float) -> pathlib.Path:
    winds = ", ".join(f"{0.5 + 3.0 * i / max(flights - 1, 1):.3f}" for i in range(flights))
    p = d / "bench.toml"
    p.write_text(f'scenario = "thesis-wind-3-30"\nduration_s = {virtual_s}\nseeds = [1]\n'
                 f'[axes]\n"wind.speed_mps" = [{winds}]\n')
    return p


def measure(name: str, engine, workers: int, spec, out: pathlib.Path) -> dict:
    warm_s = _warm(engine, workers)
    rt_ms = round_trip_ms(engine, 50)
    t0 = time.perf_counter()
    result = run_sweep(spec, out, engine, plots=False)
    wall = time.perf_counter() - t0
    assert result.complete and result.errors == 0, (name, result)
    flight_s = [w for _, _, w, _ in result.timings]
    cpu_s = [c for _, _, _, c in result.timings]
    span = max(d for _, d, _, _ in result.timings) - min(s for s, _, _, _ in result.timings)
    # the workers' time not spent flying, per flight: dispatch, collection, the runner's own
    # work between flights, and the tail (the last flights running while a worker waits)
    idle_per_flight = (workers * span - sum(flight_s)) / len(flight_s)
    return {"name": name, "workers": workers, "warm_s": warm_s, "round_trip_ms": rt_ms,
            "wall_s": wall, "flights": result.flown, "per_min": result.flown / span * 60,
            "rest_s": wall - span,
            "overhead_ms": idle_per_flight * 1e3,
            "flight_s": statistics.mean(flight_s), "cpu_s": statistics.mean(cpu_s)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--flights", type=int, default=8, help="flights per sweep (default 8)")
    ap.add_argument("--virtual-s", type=float, default=20.0, help="each flight's virtual seconds (20)")
    ap.add_argument("--no-dask", action="store_true", help="skip the Dask LocalCluster")
    ap.add_argument("--estimate-virtual-s", type=float, default=300.0,
                    help="the envelope's flight length for the estimate (300: actuator-envelope)")
    args = ap.parse_args(argv)
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip() or "?"
    dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no"],
                           capture_output=True, text=True).stdout.strip()
    print(f"bench_sweep: {datetime.date.today()} commit {commit}{' (modified)' if dirty else ''}, "
          f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}; "
          f"{args.flights} flights of {args.virtual_s:g} s (thesis-wind-3-30)")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        spec = load_spec(spec_file(tmp, args.flights, args.virtual_s))
        # the reference: the flight's own cost, in this process
        n_ref = max(2, args.flights // 2)
        t0, c0 = time.perf_counter(), time.process_time()
        from firmware_emu.sweep.points import flights_of
        for f in flights_of(spec)[:n_ref]:
            out = fly(spec.scenario_text, spec.scenario_name, f.point.values, spec.duration_s, f.seed)
            assert out["status"] == "ok", out
        per_flight = (time.perf_counter() - t0) / n_ref
        ref_cpu = (time.process_time() - c0) / n_ref
        print(f"  in this process, serially: {per_flight:.2f} s a flight, {ref_cpu:.2f} CPU s "
              f"({args.virtual_s / per_flight:.1f}x real time on the wall, "
              f"{args.virtual_s / ref_cpu:.1f}x per CPU second; {60 / per_flight:.1f} flights/min)")
        runs = []
        for workers in (1, 2):
            engine = LocalEngine(workers)
            try:
                runs.append(measure(f"local, {workers} worker{'s' if workers > 1 else ''}", engine,
                                    workers, spec, tmp / f"local{workers}"))
            finally:
                engine.close()
        if not args.no_dask:
            engine = DaskEngine.local(2)
            try:
                runs.append(measure("Dask LocalCluster, 2 processes, tcp://127.0.0.1", engine, 2,
                                    spec, tmp / "dask2"))
            finally:
                engine.close()
    one = runs[0]["per_min"]
    print(f"  {'engine':48s} {'flights/min':>11s} {'efficiency':>10s} {'start':>7s} {'checks':>7s} "
          f"{'empty task':>10s} {'idle/flight':>12s} {'flight in worker':>16s} {'CPU s':>6s} {'CPU ratio':>9s}")
    for r in runs:
        eff = r["per_min"] / (r["workers"] * one)
        print(f"  {r['name']:48s} {r['per_min']:11.1f} {eff:10.0%} {r['warm_s']:6.2f}s "
              f"{r['rest_s']:6.2f}s {r['round_trip_ms']:8.2f}ms {r['overhead_ms']:10.1f}ms "
              f"{r['flight_s']:15.2f}s {r['cpu_s']:6.2f} {r['cpu_s'] / ref_cpu:9.2f}")
    print("  flights/min: from the first flight submitted to the last row kept; efficiency: that "
          "rate over workers x the 1-worker rate;\n  start: the workers started and the rig "
          "imported (once a sweep); checks: the spec's checks and the table's writing (once a "
          "sweep);\n  empty task: median round trip of a no-op; idle/flight: the workers' time not "
          "spent flying, per flight (workers x span - the flights' own time);\n  CPU s: a flight's "
          "CPU seconds in its worker, and its ratio to the same flight's in this process (1.00: "
          "the engine makes a flight no dearer; wall figures need an idle machine, CPU ones do not)")
    load = os.getloadavg()[0]
    if load > 1.5:
        print(f"  NOTE: load average {load:.1f} on {os.cpu_count()} cores: the workers shared the cores "
              "with other work, so flights/min and the efficiency understate what 2 free cores give; "
              "the CPU columns and the estimate below do not depend on it")
    # the estimate: each of 64 workers (a core each) flies 10 000 / 64 flights, each costing
    # the CPU seconds a flight cost in a Dask worker here (per virtual second, scaled to the
    # envelope's flights) plus the idle time per flight measured on the Dask LocalCluster
    # (which includes this short sweep's tail: an overestimate for 156 flights a worker)
    dask = runs[-1]
    n, w, d = 10_000, 64, args.estimate_virtual_s
    flight_s = dask["cpu_s"] / args.virtual_s * d
    idle_s = max(dask["overhead_ms"], 0.0) / 1e3
    hours = (n / w) * (flight_s + idle_s) / 3600
    print(f"  estimate: 10 000 flights of {d:g} s on {w} workers, a core each ({dask['name']}'s "
          f"figures): {flight_s:.0f} CPU s a flight ({dask['cpu_s'] / args.virtual_s * 1e3:.0f} ms "
          f"per virtual second in a worker), {n / w:.0f} flights per worker, {idle_s:.2f} s idle "
          f"each -> about {hours:.1f} h ({n * flight_s / 3600:.0f} core-hours); the scheduler sees "
          f"{w / (flight_s + idle_s):.2f} tasks/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
