"""Real-time factor of the whole gondola (MCU + firmware + devices + radio + camera + scripted
peer) with the plant in lockstep, in fast mode, and where the time goes.

    .venv/bin/python benchmarks/bench_gondola.py [VIRTUAL_S] [--scenario NAME] [--profile-s S]
                                                 [--no-profile] [--plant inprocess|pty]

Default: 600 virtual seconds of the `checkout` scenario (its script runs the motors, then goes
silent; the duration is extended with --duration semantics). Figures printed:
- the real-time factor of the full run (virtual s / wall s);
- in the same process, two references: the plant alone on the same scenario and step (how much
  of the budget physics needs) and benchmarks/thesis_load.py (issue 3's synthetic firmware on the
  bare MCU; the MCU's own speed on this machine right now). Ratios against them are steadier than
  the raw figures on this shared 2-core machine;
- a cProfile of a shorter run (default 60 s) with the time (own time of each function; time of
  builtins and the standard library charged to the package that called them) summed by
  package: mcu, firmware, devices, plant, protocol, bench, other.
Wall-clock figures vary by tens of percent with the other engineers' load: compare ratios.
"""
from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from profile_packages import print_profile, profile_run        # noqa: E402
from thesis_load import build as build_thesis_load         # noqa: E402

from firmware_emu.bench.kernel.bench import Bench               # noqa: E402
from firmware_emu.bench.kernel.scenario import load_scenario    # noqa: E402
from plant import Plant                                   # noqa: E402
from plant.config import plant_from_scenario              # noqa: E402


def run_bench(scenario, plant="inprocess"):
    b = Bench(scenario, plant=plant)
    t0 = time.perf_counter()
    b.run()
    wall = time.perf_counter() - t0
    s = b.summary(wall)
    b.close()
    return wall, s


def plant_alone(scenario, step_s):
    setup = plant_from_scenario(scenario.data, scenario.seed)
    p = Plant(setup.params, setup.wind, setup.initial, step_s=step_s)
    n = round(scenario.duration_s / step_s)
    t0 = time.perf_counter()
    for k in range(1, n + 1):
        p.set_thrust(0.5, 0.5)
        p.advance_to(k * step_s)
        p.truth()                       # the bench asks for the truth at every step too
    return time.perf_counter() - t0


def thesis_load(virtual_s):
    mcu, _, _ = build_thesis_load()
    mcu.power_on()
    t0 = time.perf_counter()
    mcu.run_for(virtual_s)
    return time.perf_counter() - t0


def profile_by_package(scenario, plant="inprocess"):
    return profile_run(Bench(scenario, plant=plant))


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("virtual_s", nargs="?", type=float, default=600.0)
    ap.add_argument("--scenario", default="checkout")
    ap.add_argument("--profile-s", type=float, default=60.0)
    ap.add_argument("--no-profile", action="store_true")
    ap.add_argument("--plant", choices=("inprocess", "pty"), default="inprocess")
    args = ap.parse_args(argv)

    scenario = load_scenario(args.scenario, duration_s=args.virtual_s)
    print(f"== bench_gondola: {args.scenario}, {args.virtual_s:g} virtual s, plant {args.plant}, fast mode")
    wall, s = run_bench(scenario, args.plant)
    rtf = args.virtual_s / wall
    print(f"full gondola + plant: {wall:.1f} s wall -> {rtf:.1f}x real time "
          f"(aim 100x; {s['cpu']['load']:.1%} emulated CPU load, "
          f"{s['interrupts'].get('T1', {}).get('count', 0)} T1 ticks, "
          f"{s['links']['radio-down']['bytes_sent_by_gondola']} radio bytes down)")
    ref_s = min(args.virtual_s, 120.0)
    pw = plant_alone(load_scenario(args.scenario, duration_s=ref_s), 0.02)
    print(f"reference, plant alone ({ref_s:g} s at 0.02 s steps): {ref_s / pw:.0f}x real time; "
          f"the plant's share of the full run ~ {(pw / ref_s) / (wall / args.virtual_s):.1%}")
    tw = thesis_load(ref_s)
    print(f"reference, bare MCU with benchmarks/thesis_load.py ({ref_s:g} s): {ref_s / tw:.1f}x real time; "
          f"full run / thesis load speed = {rtf / (ref_s / tw):.2f}")
    if args.no_profile:
        return 0
    ps = load_scenario(args.scenario, duration_s=args.profile_s)
    totals, top = profile_by_package(ps, args.plant)
    print_profile(totals, top, f"{args.profile_s:g} virtual s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
