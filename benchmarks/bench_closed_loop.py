"""Real-time factor of the full closed loop (gondola: MCU + firmware + devices + radio + camera;
plant in lockstep; the ground station's core as the in-process peer with both controllers) in
fast mode, and where the time goes.

    .venv/bin/python benchmarks/bench_closed_loop.py [VIRTUAL_S] [--scenario NAME]
                                                     [--profile-s S] [--no-profile] [--log]

Default: 600 virtual seconds of `thesis-wind-3-30` (fig 5.32-5.36: both controllers on, the
anemometer turning, GPS, camera). Figures printed:
- the real-time factor of the full loop (virtual s / wall s), without and with the flight log;
- in the same process, three references: the same scenario with the scripted peer in the
  ground station's place (the gondola + plant alone: the peer's own cost is the difference),
  the plant alone, and benchmarks/thesis_load.py (issue 3's synthetic firmware on the bare MCU).
  Ratios against them are steadier than the raw figures on this shared 2-core machine;
- a cProfile of a shorter run (default 60 s), own time summed by package: mcu, firmware,
  devices, bench, plant, protocol, groundstation, other (builtins and the standard library
  charged to the package that called them).
Wall-clock figures vary by tens of percent with the other engineers' load: compare ratios.
"""
from __future__ import annotations

import argparse
import io
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from profile_packages import print_profile, profile_run        # noqa: E402
from bench_gondola import plant_alone, thesis_load          # noqa: E402

from firmware_emu.bench.kernel.bench import Bench                 # noqa: E402
from firmware_emu.bench.ends.peers.ground_station import GroundStationPeer  # noqa: E402
from firmware_emu.bench.ends.peers.scripted import ScriptedPeer  # noqa: E402
from firmware_emu.bench.kernel.scenario import load_scenario      # noqa: E402
from protocol.log import LogWriter                          # noqa: E402


def make_bench(scenario, peer_kind: str, log: bool):
    if peer_kind == "groundstation":
        peer = GroundStationPeer(scenario, log=LogWriter(io.BytesIO()) if log else None)
    else:
        peer = ScriptedPeer([])
    return Bench(scenario, peer=peer)


def timed(scenario, peer_kind="groundstation", log=False):
    b = make_bench(scenario, peer_kind, log)
    t0 = time.perf_counter()
    b.run()
    wall = time.perf_counter() - t0
    s = b.summary(wall)
    b.close()
    return wall, s


def profile_by_package(scenario, log=False):
    return profile_run(make_bench(scenario, "groundstation", log))


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("virtual_s", nargs="?", type=float, default=600.0)
    ap.add_argument("--scenario", default="thesis-wind-3-30")
    ap.add_argument("--profile-s", type=float, default=60.0)
    ap.add_argument("--no-profile", action="store_true")
    ap.add_argument("--log", action="store_true", help="profile with the flight log (to memory)")
    args = ap.parse_args(argv)

    scenario = load_scenario(args.scenario, duration_s=args.virtual_s)
    print(f"== bench_closed_loop: {args.scenario}, {args.virtual_s:g} virtual s, fast mode, one core")
    wall, s = timed(scenario)
    rtf = args.virtual_s / wall
    gs = s["links"]["radio-down"]["peer"]
    print(f"full closed loop (gondola + plant + camera + ground station core): {wall:.1f} s wall -> "
          f"{rtf:.1f}x real time (aim 50x); {gs['good']} packets to the station, "
          f"{s['links']['camera']['peer']['good']} camera fixes, "
          f"{s['peer']['sent'].get('MOTORS', 0)} MOTORS sent")
    ref_s = min(args.virtual_s, 120.0)
    ref = load_scenario(args.scenario, duration_s=ref_s)
    lw, _ = timed(ref, log=True)
    nw, _ = timed(ref)
    print(f"with the flight log written (to memory, {ref_s:g} s): {ref_s / lw:.1f}x vs {ref_s / nw:.1f}x "
          f"without: the log costs {lw / nw - 1:+.1%}")
    sw, _ = timed(ref, "scripted")
    print(f"reference, the scripted peer in the station's place ({ref_s:g} s): {ref_s / sw:.1f}x; "
          f"the ground station's core costs {nw / sw - 1:+.1%} of the gondola + plant's time")
    pw = plant_alone(ref, 0.02)
    print(f"reference, plant alone ({ref_s:g} s at 0.02 s steps): {ref_s / pw:.0f}x real time; "
          f"its share of the loop ~ {pw / nw:.1%}")
    tw = thesis_load(ref_s)
    print(f"reference, bare MCU with benchmarks/thesis_load.py ({ref_s:g} s): {ref_s / tw:.1f}x real time; "
          f"closed loop / thesis load speed = {(ref_s / nw) / (ref_s / tw):.2f}")
    if args.no_profile:
        return 0
    totals, top = profile_by_package(load_scenario(args.scenario, duration_s=args.profile_s), args.log)
    print_profile(totals, top, f"{args.profile_s:g} virtual s{' with the log' if args.log else ''}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
