"""What each part of the closed loop costs per virtual second, against its share of a 55x loop.

    .venv/bin/python benchmarks/bench_loop_parts.py [--scenario NAME] [--from-s S] [--window-s S]
                                                    [--instructions [--jobs N]] [--budget-x X]

The loop (`thesis-wind-3-30` by default: both controllers on, the anemometer turning, GPS,
camera) is flown with every part's entry points wrapped by a meter that charges what runs
inside them to that part, exclusive of the parts it calls (the stack of parts; a device's
truth read is the truth feed's, the UART receiving the GPS's bytes is the MCU's). The parts:

  mcu + firmware    MCU.run_until and the UARTs' wire listeners: the emulated dsPIC and the
                    thesis's firmware on it (docs/mcu.md, docs/firmware.md)
  bench loop        Bench.run's own loop: what no part below claims
  lockstep          Lockstep._on_step (the plant step event)
  plant             plant.Plant.set_thrust / advance_to / truth
  plant driver      InProcessPlant.step around the plant (contract_truth)
  truth feed        TruthFeed.push, truth_at and the one-field readers the devices use
  summary           ErrorStats.record (the summary's per-step statistics)
  gyro, accelerometer, wind vane   their ADC channels' volts functions
  anemometer        its 20 ms sampling event (the edges it hands IC1)
  compass           the HMC6352's I2C slave calls and measurements
  gps receiver      epochs, encoding, its UART line in and out
  escs + motors     PWM and relay listeners, input checks, thrust for the plant
  radio links       both RadioLinks: relaying, faults
  camera tracker    the 50 Hz exposures: projection, TRACK encoding, its line
  peer slot + lines PeerSlot.service: the ground peer's line ends (take, send)
  ground station    GroundStationPeer.feed_radio / feed_camera / tick (groundstation's core)
  audit             PacketAudit.delivered (the trust audit)
  gps monitor       Bench._drain: the bench's own UBX parse of the GPS line
  taps              Tap.flush (none unless --tap)

Figures, per virtual second over the window [--from-s, --from-s + --window-s] (default 30-40 s:
after the GPS fix, the controllers running):
- CPU ms per part (the meter's clock, time.perf_counter_ns; the meter's own cost is printed and
  charged to no part; on a loaded machine these scale with the load, the shares do not);
- with --instructions (valgrind's callgrind, when installed): instructions per part, one
  callgrind run per part in which collection is on exactly while that part is the innermost
  (callgrind --toggle-collect on operator.call, the C function the meter enters a measured part
  through), plus one unmetered run of the whole window. Instruction counts repeat to < 1 % on
  any load. Slow: 20 runs of the scenario under callgrind (about 1-2 minutes each here);
- the budget: a 55x loop may spend 1/55 s = 18.2 ms per virtual second in all; each part's
  budget is that total shared out as the parts' shares of an ideal loop: the MCU + firmware half
  of it (as the issue plans, a third of today's 20 ms), and the rest in proportion to what each
  needs (see BUDGET_SHARE below and docs/closed-loop.md "Performance").
"""
from __future__ import annotations

import argparse
import contextvars
import functools
import operator
import os
import shutil
import subprocess
import sys
import time
from collections import defaultdict

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# what a part may cost in a 55x loop, as a share of its 18.2 ms per virtual second (sums to 1)
BUDGET_SHARE = {
    "mcu + firmware": 0.55,
    "bench loop": 0.01,
    "lockstep": 0.01,
    "plant": 0.10,
    "plant driver": 0.01,
    "truth feed": 0.03,
    "summary": 0.01,
    "gyro": 0.01,
    "accelerometer": 0.015,
    "wind vane": 0.01,
    "anemometer": 0.005,
    "compass": 0.005,
    "gps receiver": 0.02,
    "escs + motors": 0.01,
    "radio links": 0.01,
    "camera tracker": 0.02,
    "peer slot + lines": 0.01,
    "ground station": 0.12,
    "audit": 0.015,
    "gps monitor": 0.005,
    "taps": 0.005,
}
LOOP_X = 55.0
ROOT_PART = "bench loop"


def entry_points():
    """(part, owner, attribute) of every metered entry point."""
    from firmware_emu.bench.audit import PacketAudit
    from firmware_emu.bench.bench import Bench
    from firmware_emu.bench.lockstep import Lockstep
    from firmware_emu.bench.peers.ground_station import GroundStationPeer
    from firmware_emu.bench.peers.slot import PeerSlot
    from firmware_emu.bench.plant_driver import InProcessPlant
    from firmware_emu.bench.summary import ErrorStats
    from firmware_emu.bench.taps import Tap
    from firmware_emu.bench.truth_feed import TruthFeed
    from firmware_emu.devices.accelerometer import Accelerometer
    from firmware_emu.devices.anemometer import Anemometer
    from firmware_emu.devices.camera_tracker import CameraTracker
    from firmware_emu.devices.esc import ESC
    from firmware_emu.devices.gps.receiver import UbloxReceiver
    from firmware_emu.devices.gyro import Gyro
    from firmware_emu.devices.hmc6352 import HMC6352
    from firmware_emu.devices.radio import RadioLink
    from firmware_emu.devices.wind_vane import WindVane
    from firmware_emu.mcu import MCU
    from firmware_emu.mcu.peripherals.uart import UART
    from plant import Plant
    table = [
        ("mcu + firmware", MCU, ("run_until",)),
        ("mcu + firmware", UART, ("_on_frames", "_on_frame", "_on_retract")),
        ("lockstep", Lockstep, ("_on_step", "start")),
        ("plant", Plant, ("set_thrust", "advance_to", "truth")),
        ("plant driver", InProcessPlant, ("step",)),
        ("truth feed", TruthFeed, ("push", "_truth_at")),
        ("summary", ErrorStats, ("record",)),
        ("gyro", Gyro, ("rate_volts", "temperature_volts")),
        ("accelerometer", Accelerometer, ("x_volts", "y_volts")),
        ("wind vane", WindVane, ("volts",)),
        ("anemometer", Anemometer, ("_sample",)),
        ("compass", HMC6352, ("i2c_address", "i2c_write", "i2c_read", "i2c_master_ack", "i2c_stop",
                              "i2c_stretch_cycles", "_measure")),
        ("gps receiver", UbloxReceiver, ("_epoch", "_send_at", "_on_rx_frame", "_rx_byte",
                                         "_on_rx_retract")),
        ("escs + motors", ESC, ("_on_pwm", "_on_relay", "_check", "thrust_n", "speed")),
        ("radio links", RadioLink, ("flush", "_announced", "_announced_one", "_before_retract",
                                    "_on_retract")),
        ("camera tracker", CameraTracker, ("_exposure",)),
        ("peer slot + lines", PeerSlot, ("service",)),
        ("ground station", GroundStationPeer, ("feed_radio", "feed_camera", "tick")),
        ("audit", PacketAudit, ("delivered",)),
        ("gps monitor", Bench, ("_drain",)),
        ("taps", Tap, ("flush",)),
    ]
    out = []
    for part, owner, names in table:
        for name in names:
            if name in vars(owner):
                out.append((part, owner, name))
    return out, TruthFeed


class Meter:
    """Charges time to the innermost part (exclusive accounting) with one clock read per
    crossing. `install()` wraps every entry point's class attribute; `uninstall()` restores."""

    def __init__(self, clock=time.perf_counter_ns):
        self.clock = clock
        self.ns: dict[str, int] = defaultdict(int)
        self.crossings: dict[str, int] = defaultdict(int)
        self.stack = [ROOT_PART]
        self.last = [clock()]
        self.on = [False]          # charging only inside the window
        self._saved = []

    def wrap(self, part, fn):
        clock, stack, ns, last, on, crossings = (self.clock, self.stack, self.ns, self.last, self.on,
                                                 self.crossings)

        def metered(*args, **kwargs):
            if not on[0]:
                return fn(*args, **kwargs)
            t = clock()
            ns[stack[-1]] += t - last[0]
            last[0] = t
            stack.append(part)
            crossings[part] += 1
            try:
                return fn(*args, **kwargs)
            finally:
                t = clock()
                ns[part] += t - last[0]
                last[0] = t
                stack.pop()
        metered.__wrapped__ = fn
        return metered

    def install(self):
        points, truth_feed_cls = entry_points()
        for part, owner, name in points:
            fn = vars(owner)[name]
            self._saved.append((owner, name, fn))
            setattr(owner, name, self.wrap(part, fn))
        component = vars(truth_feed_cls)["component"]
        self._saved.append((truth_feed_cls, "component", component))
        wrap = self.wrap
        setattr(truth_feed_cls, "component",
                lambda feed, field, index=None: wrap("truth feed", component(feed, field, index)))

    def uninstall(self):
        for owner, name, fn in reversed(self._saved):
            setattr(owner, name, fn)
        self._saved.clear()

    def start(self):
        self.last[0] = self.clock()
        self.on[0] = True

    def stop(self):
        t = self.clock()
        self.ns[self.stack[-1]] += t - self.last[0]
        self.on[0] = False


# Callgrind toggles collection when a --toggle-collect function is entered while it is not
# already on the stack (and when that outermost call returns), so nesting needs a different C
# function at each level: entering the measured part (level 0, 2) and leaving it for another
# part (level 1, 3) go through these, each a C function that calls its argument.
_CTX = contextvars.copy_context()
ENTER = (operator.call, _CTX.run)                                   # _operator_call, context_run
LEAVE = (lambda fn: functools.partial(fn),                         # partial_vectorcall
         lambda fn: functools.lru_cache(maxsize=0)(fn))            # uncached_lru_cache_wrapper
TOGGLE_FUNCTIONS = ("_operator_call", "context_run", "partial_vectorcall",
                    "uncached_lru_cache_wrapper")


class CallgrindMeter(Meter):
    """Collection on exactly while `target` is the innermost part: entering the target from
    another part, and leaving it for another part, goes through one of the C functions above
    (callgrind --toggle-collect on each). Deeper than two such levels, calls go direct (counted
    in `too_deep`)."""

    def __init__(self, target: str):
        super().__init__()
        self.target = target
        self.level = [0]            # toggling calls active: odd = collecting
        self.too_deep = [0]

    def wrap(self, part, fn):
        level, on, too_deep = self.level, self.on, self.too_deep
        if part == self.target:
            enters = ENTER

            def metered(*args, **kwargs):
                k = level[0]
                if k & 1 or not on[0]:
                    return fn(*args, **kwargs)
                if k >= 2 * len(enters):
                    too_deep[0] += 1
                    return fn(*args, **kwargs)
                level[0] = k + 1
                try:
                    return enters[k >> 1](fn, *args, **kwargs)
                finally:
                    level[0] = k
        else:
            leaves = tuple(make(fn) for make in LEAVE)

            def metered(*args, **kwargs):
                k = level[0]
                if not k & 1:
                    return fn(*args, **kwargs)
                if k >= 2 * len(leaves):
                    too_deep[0] += 1
                    return fn(*args, **kwargs)
                level[0] = k + 1
                try:
                    return leaves[k >> 1](*args, **kwargs)
                finally:
                    level[0] = k
        metered.__wrapped__ = fn
        return metered


def make_bench(scenario_name: str, duration_s: float):
    from firmware_emu.bench.bench import Bench
    from firmware_emu.bench.peers.ground_station import GroundStationPeer
    from firmware_emu.bench.scenario import load_scenario
    scenario = load_scenario(scenario_name, duration_s=duration_s)
    return Bench(scenario, peer=GroundStationPeer(scenario))


def run_metered(scenario: str, from_s: float, window_s: float, meter: Meter | None,
                at_window=None, collect_all: bool = False):
    """Fly to from_s unmetered, call `at_window()` (the callgrind child: instrumentation on),
    then the window metered (`collect_all`: the whole window inside operator.call, for an
    unmetered callgrind count). Returns the window's wall ns."""
    if meter is not None:
        meter.install()
    try:
        bench = make_bench(scenario, from_s + window_s)
        bench.run(from_s)
        if at_window is not None:
            at_window()
        if meter is not None:
            meter.start()
        t0 = time.perf_counter_ns()
        if isinstance(meter, CallgrindMeter) and meter.target == ROOT_PART:
            meter.level[0] = 1
            operator.call(bench.run, from_s + window_s)
            meter.level[0] = 0
        elif collect_all:
            operator.call(bench.run, from_s + window_s)
        else:
            bench.run(from_s + window_s)
        wall = time.perf_counter_ns() - t0
        if meter is not None:
            meter.stop()
        bench.close()
    finally:
        if meter is not None:
            meter.uninstall()
    return wall


def cpu_figures(scenario, from_s, window_s):
    """(ms per virtual s by part, crossings per virtual s by part, metered wall ms/s,
    unmetered wall ms/s)."""
    plain = run_metered(scenario, from_s, window_s, None)
    meter = Meter()
    metered = run_metered(scenario, from_s, window_s, meter)
    ms = {p: meter.ns.get(p, 0) / 1e6 / window_s for p in BUDGET_SHARE}
    per_s = {p: meter.crossings.get(p, 0) / window_s for p in BUDGET_SHARE}
    return ms, per_s, metered / 1e6 / window_s, plain / 1e6 / window_s


# -- instructions (callgrind) -------------------------------------------------------------------
def _callgrind_one(target: str | None, scenario: str, from_s: float, window_s: float) -> int:
    """Instructions collected in one callgrind run: `target`'s exclusive share of the window,
    or (None) the whole unmetered window. Valgrind runs the flight up to the window without
    instrumentation (several times faster); the child then waits while `callgrind_control -i on`
    turns it on."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    cmd = ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", "--instr-atstart=no",
           "--collect-atstart=no", *(f"--toggle-collect={f}" for f in TOGGLE_FUNCTIONS), sys.executable,
           os.path.abspath(__file__), "--scenario", scenario, "--from-s", repr(from_s),
           "--window-s", repr(window_s), "--_collect", target if target is not None else "-"]
    p = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, cwd=root)
    line = p.stdout.readline()
    if line.strip() != "READY":
        p.kill()
        raise RuntimeError(f"callgrind ({target}): the child said {line!r}; stderr ends:\n"
                           f"{p.stderr.read()[-2000:]}")
    subprocess.run(["callgrind_control", "--instr=on", str(p.pid)], check=True, capture_output=True,
                   timeout=600)
    _, err = p.communicate("go\n")
    for line in err.splitlines():
        if line.startswith("too deep:"):
            print(f"  callgrind ({target}): {line}")
        if "Collected :" in line:
            return int(line.split("Collected :")[1].strip())
    raise RuntimeError(f"callgrind ({target}): no 'Collected' line; stderr ends:\n{err[-2000:]}")


def instruction_figures(scenario, from_s, window_s, jobs: int):
    """(instructions per virtual s by part, unmetered total per virtual s)."""
    import concurrent.futures
    targets = [None] + list(BUDGET_SHARE)
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = {t: pool.submit(_callgrind_one, t, scenario, from_s, window_s) for t in targets}
        counts = {t: f.result() for t, f in futures.items()}
    total = counts.pop(None)
    return {p: c / window_s for p, c in counts.items()}, total / window_s


def _collect_child(args) -> int:
    def at_window():
        print("READY", flush=True)
        sys.stdin.readline()
    if args._collect == "-":
        run_metered(args.scenario, args.from_s, args.window_s, None, at_window, collect_all=True)
    else:
        meter = CallgrindMeter(args._collect)
        run_metered(args.scenario, args.from_s, args.window_s, meter, at_window)
        if meter.too_deep[0]:
            print(f"too deep: {meter.too_deep[0]} calls of {args._collect} not separated", file=sys.stderr)
    return 0


# -- printing -----------------------------------------------------------------------------------
def print_table(ms, per_s, instr, budget_ms, instr_budget):
    has_i = instr is not None
    head = f"  {'part':18s} {'ms/s':>7s} {'budget':>7s} {'x':>5s} {'calls/s':>8s}"
    if has_i:
        head += f" {'Minstr/s':>9s} {'budget':>7s} {'x':>5s}"
    print(head)
    for part in BUDGET_SHARE:
        b = budget_ms[part]
        line = f"  {part:18s} {ms[part]:7.2f} {b:7.2f} {ms[part] / b:5.1f} {per_s[part]:8.0f}"
        if has_i:
            ib = instr_budget[part]
            line += f" {instr[part] / 1e6:9.2f} {ib / 1e6:7.2f} {instr[part] / ib:5.1f}"
        print(line)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenario", default="thesis-wind-3-30")
    ap.add_argument("--from-s", type=float, default=30.0)
    ap.add_argument("--window-s", type=float, default=10.0)
    ap.add_argument("--instructions", action="store_true",
                    help="also count instructions per part with callgrind (slow)")
    ap.add_argument("--jobs", type=int, default=2, help="callgrind runs at once (--instructions)")
    ap.add_argument("--_collect", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args._collect is not None:
        return _collect_child(args)
    if not args.window_s > 0 or args.from_s < 0:
        print("error: --window-s must be > 0 and --from-s >= 0", file=sys.stderr)
        return 2
    budget_total_ms = 1000.0 / LOOP_X
    print(f"== bench_loop_parts: {args.scenario}, virtual {args.from_s:g}..{args.from_s + args.window_s:g} s, "
          f"per virtual second; a {LOOP_X:g}x loop may spend {budget_total_ms:.1f} ms in all")
    ms, per_s, metered_ms, plain_ms = cpu_figures(args.scenario, args.from_s, args.window_s)
    parts_ms = sum(ms.values())
    budget_ms = {p: s * budget_total_ms for p, s in BUDGET_SHARE.items()}
    instr = instr_budget = None
    total_instr = None
    if args.instructions:
        if shutil.which("valgrind") is None:
            print("--instructions: valgrind is not installed; CPU figures only")
        else:
            instr, total_instr = instruction_figures(args.scenario, args.from_s, args.window_s, args.jobs)
            # the instruction budget: today's instructions per CPU ms, times each part's budget
            per_ms = total_instr / plain_ms
            instr_budget = {p: b * per_ms for p, b in budget_ms.items()}
    print(f"CPU: unmetered {plain_ms:.1f} ms per virtual s ({1000.0 / plain_ms:.1f}x real time); "
          f"metered {metered_ms:.1f} ms, of which the parts {parts_ms:.1f} ms and the meter "
          f"{metered_ms - parts_ms:.1f} ms ({sum(per_s.values()):.0f} crossings/s)")
    if total_instr is not None:
        print(f"instructions: {total_instr / 1e6:.1f} M per virtual s unmetered; the parts sum to "
              f"{sum(instr.values()) / 1e6:.1f} M (metered: each part's calls through the meter "
              f"are in it); budgets at {total_instr / plain_ms / 1e6:.2f} M instructions per CPU ms")
    print_table(ms, per_s, instr, budget_ms, instr_budget)
    return 0


if __name__ == "__main__":
    sys.exit(main())
