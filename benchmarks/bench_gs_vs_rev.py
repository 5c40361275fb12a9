"""The ground station's core against a git revision of it, in one process: CPU per virtual second.

    .venv/bin/python benchmarks/bench_gs_vs_rev.py [REV] [--virtual-s S] [--repeat N]
                                                  [--scenario NAME] [--no-record]

REV's `groundstation/` (default bfd6582, the core before it was split and made lazy) is
extracted with `git archive` and imported next to the working tree's (each package's modules
are kept apart by swapping `sys.modules`; both use the working tree's `protocol/`). The same
streams are then fed to a core of each, alternating, best CPU time of N:
- a recorded closed loop: the calls the bench's ground-station peer made on its core during a
  fast run of SCENARIO (default thesis-wind-3-30, both controllers, the vane source) -- every
  feed_radio / feed_camera / tick of the 10 ms slices and the operator's commands, with their
  times -- without and with logging to memory;
- bench_gs.py's synthetic stream (IMU 50 Hz, GPS 4 Hz, TRACK 50 Hz at their 115200-baud byte
  times) fed in the PeerSlot's 10 ms slices with a tick per slice, and one packet per feed.
Prints microseconds of CPU per virtual second for each and the ratio REV / working tree, and
checks that both cores sent the same bytes and counted the same packets (a speed-up must not
change behaviour; with a REV whose behaviour differs on purpose, the mismatch is printed).
The share of a 55x closed loop (issue 10's aim) is 1e6 / 55 = 18182 us per virtual second in all.
"""
from __future__ import annotations

import argparse
import io
import os
import subprocess
import sys
import tarfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
sys.path.insert(0, ROOT)

import bench_gs                                              # noqa: E402
from protocol import camera as camera_proto                  # noqa: E402
from protocol import link                                    # noqa: E402
from protocol.log import LogWriter                           # noqa: E402

RECORDED = ("feed_radio", "feed_camera", "tick", "set_heading_control", "set_position_control",
            "select_heading_source", "set_reference_point", "set_heading_reference",
            "set_position_reference", "align_with_camera_x_axis", "set_manual_motors",
            "stop_motors", "reset_pic", "reset_compass", "set_tether_length", "set_heading_ts",
            "note")


def extract_groundstation(rev: str, work: str) -> str:
    sha = subprocess.run(["git", "-C", ROOT, "rev-parse", "--verify", rev + "^{commit}"],
                         check=True, capture_output=True, text=True).stdout.strip()
    into = os.path.join(work, f"gs_{sha}")
    if not os.path.isdir(os.path.join(into, "groundstation")):
        data = subprocess.run(["git", "-C", ROOT, "archive", sha, "groundstation"], check=True,
                              capture_output=True).stdout
        with tarfile.open(fileobj=io.BytesIO(data)) as tar:
            tar.extractall(into + ".partial")
        os.rename(into + ".partial", into)
    return into


def load_groundstation(tree: str):
    """(GroundStation, GroundStationConfig) of the `groundstation` package under `tree`."""
    saved = {k: v for k, v in sys.modules.items() if k == "groundstation" or k.startswith("groundstation.")}
    for k in saved:
        del sys.modules[k]
    sys.path.insert(0, tree)
    try:
        from groundstation.config import GroundStationConfig
        from groundstation.core.station import GroundStation
        loaded = [k for k in sys.modules if k == "groundstation" or k.startswith("groundstation.")]
        assert os.path.realpath(sys.modules["groundstation"].__file__).startswith(os.path.realpath(tree))
    finally:
        sys.path.remove(tree)
        for k in loaded:
            del sys.modules[k]
        sys.modules.update(saved)
    return GroundStation, GroundStationConfig


class _Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def now_s(self) -> float:
        return self.t


class _Recorder:
    """Stands in for the peer's core: records the calls that change it, then makes them."""

    def __init__(self, core, calls: list) -> None:
        self._core = core
        self._calls = calls

    def __getattr__(self, name):
        value = getattr(self._core, name)
        if name in RECORDED:
            calls = self._calls

            def call(*args):
                calls.append((name, args))
                return value(*args)
            return call
        return value


def record(scenario_name: str, virtual_s: float) -> tuple[dict, list]:
    """The calls the bench's ground-station peer makes on its core in a fast run."""
    from firmware_emu.bench.kernel.bench import Bench
    from firmware_emu.bench.ends.peers.ground_station import GroundStationPeer
    from firmware_emu.bench.kernel.scenario import load_scenario
    scenario = load_scenario(scenario_name, duration_s=virtual_s)
    peer = GroundStationPeer(scenario)
    table = dict(scenario.section("groundstation"))
    if "tether_length_m" not in table and "length_m" in scenario.section("tether"):
        table["tether_length_m"] = scenario.section("tether")["length_m"]
    calls: list = []
    peer.core = _Recorder(peer.core, calls)
    bench = Bench(scenario, peer=peer)
    bench.run()
    bench.close()
    return table, calls


def replay(GroundStation, Config, table: dict, calls: list, log: bool):
    clock = _Clock()
    gs = GroundStation(Config.from_mapping(table), clock, LogWriter(io.BytesIO()) if log else None)
    methods = {name: getattr(gs, name) for name in RECORDED}
    out = bytearray()
    t0 = time.process_time()
    for name, args in calls:
        if name in ("feed_radio", "feed_camera"):
            clock.t = args[1]
            methods[name](*args)
        elif name == "tick":
            clock.t = args[0]
            out += methods[name](*args)
        else:
            try:
                methods[name](*args)
            except ValueError:
                pass
    cpu = time.process_time() - t0
    s = gs.snapshot()
    return cpu, (bytes(out), s.radio_counters.good, s.camera_counters.good, s.radio_counters.faulty)


def synthetic_calls(seconds: float, per_packet: bool) -> list:
    radio, cam = bench_gs.synthetic_streams(seconds)
    if per_packet:
        sizes = {0x49: link.IMU.frame_size, 0x47: link.GPS.frame_size,
                 0x54: camera_proto.TRACK.frame_size}
        events = bench_gs.merge(bench_gs.packets_of(radio, sizes), bench_gs.packets_of(cam, sizes))
    else:
        events = bench_gs.merge(bench_gs.chunk(radio, 0.01), bench_gs.chunk(cam, 0.01))
    calls = []
    for t, kind, data in events:
        calls.append(("feed_radio" if kind == 0 else "feed_camera", (data, t)))
        if per_packet or kind == 1:       # slices: radio, camera, then tick (firmware_emu PeerSlot)
            calls.append(("tick", (t,)))
    return calls


SYNTHETIC_TABLE = {"heading_on": True, "position_on": True, "heading_reference_deg": 0.0,
                   "tether_length_m": 20.0}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("rev", nargs="?", default="bfd6582")
    ap.add_argument("--virtual-s", type=float, default=120.0)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--scenario", default="thesis-wind-3-30")
    ap.add_argument("--no-record", action="store_true", help="synthetic streams only")
    ap.add_argument("--work", default=os.path.join("/tmp", f"bench_gs_vs_rev_{os.getuid()}"))
    args = ap.parse_args(argv)
    os.makedirs(args.work, exist_ok=True)
    try:
        old_tree = extract_groundstation(args.rev, args.work)
    except (subprocess.CalledProcessError, FileNotFoundError) as e:
        print(f"bench_gs_vs_rev: cannot extract groundstation/ at {args.rev!r} with git ({e})")
        return 0
    cores = {args.rev: load_groundstation(old_tree), "worktree": load_groundstation(ROOT)}
    streams = []
    if not args.no_record:
        t0 = time.perf_counter()
        table, calls = record(args.scenario, args.virtual_s)
        print(f"recorded {len(calls)} calls of {args.virtual_s:g} virtual s of {args.scenario} "
              f"in {time.perf_counter() - t0:.1f} s")
        streams += [(f"{args.scenario} (recorded), no log", table, calls, False),
                    (f"{args.scenario} (recorded), logging", table, calls, True)]
    streams += [("synthetic, 10 ms slices + tick, no log", SYNTHETIC_TABLE,
                 synthetic_calls(args.virtual_s, False), False),
                ("synthetic, one packet per feed + tick, no log", SYNTHETIC_TABLE,
                 synthetic_calls(args.virtual_s, True), False)]
    print(f"CPU per virtual second, best of {args.repeat}, alternating ({args.virtual_s:g} "
          f"virtual s each); a 55x loop allows 18182 us per virtual second in all")
    print(f"{'stream':52s} {args.rev + ' us/s':>12s} {'worktree us/s':>14s} {'ratio':>7s}")
    same = True
    for label, table, calls, log in streams:
        best = {}
        results = {}
        for _ in range(args.repeat):
            for name, (GS, Config) in cores.items():
                cpu, result = replay(GS, Config, table, calls, log)
                best[name] = min(best.get(name, cpu), cpu)
                results[name] = result
        old, new = best[args.rev], best["worktree"]
        print(f"{label:52s} {old / args.virtual_s * 1e6:12.0f} {new / args.virtual_s * 1e6:14.0f} "
              f"{old / new:7.2f}")
        a, b = results[args.rev], results["worktree"]
        if a != b:
            same = False
            print(f"    differs: uplink bytes {'same' if a[0] == b[0] else 'DIFFERENT'}, good "
                  f"radio {a[1]} vs {b[1]}, camera {a[2]} vs {b[2]}, faulty {a[3]} vs {b[3]}")
    print("same uplink bytes and counters" if same else "behaviour differs (see above)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
