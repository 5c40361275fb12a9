"""What each part of the closed loop costs per virtual second, against its share of a 55x loop.

    .venv/bin/python benchmarks/bench_loop_parts.py [--scenario NAME] [--from-s S] [--window-s S]
                                                    [--instructions [--jobs N]] [--budget-x X]

The loop (`thesis-wind-3-30` by default: both controllers on, the anemometer turning, GPS,
camera) is flown with every part's entry points wrapped by a meter that charges what runs
inside them to that part, exclusive of the parts it calls (the stack of parts; a device's
truth read is the truth feed's, the UART receiving the GPS's bytes is the MCU's). The parts:

  mcu + firmware    MCU.run_until and the UARTs' wire listeners: the emulated dsPIC and the
                    thesis's firmware on it (docs/mcu.md, docs/firmware.md)
  wires             firmware_emu/mcu/wire.py: puts (each frame checked and kept) and readers'
                    takes, whoever calls them
  bench loop        Bench.run's own loop: what no part below claims
  lockstep          Lockstep._on_step (the plant step event)
  plant             plant.Plant.set_thrust / advance_to / truth
  plant driver      InProcessPlant.step around the plant (contract_truth)
  truth feed        TruthFeed.push, truth_at and the field readers the devices use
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

Figures, per virtual second over the window [--from-s, --from-s + --window-s] (default 30-35 s:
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
  needs (see BUDGET_MS below and docs/closed-loop.md "Performance").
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

# What each part may cost per virtual second in a 55x loop (ms of CPU on a quiet machine; they
# sum to 18.0 of the 18.2 ms a 55x loop has): the MCU and firmware about half (issue 10: the MCU
# 3x cheaper, the firmware lighter), the plant at 1000x (issue 10 item 3), the ground station's
# core 11 %, the wires (firmware_emu/mcu/wire.py: every byte's check and every reader's take)
# 7 %, and the devices and the bench's own parts the rest, each by what it has to do.
BUDGET_MS = {
    "mcu + firmware": 10.0,
    "wires": 1.2,
    "bench loop": 0.1,
    "lockstep": 0.1,
    "plant": 1.0,
    "plant driver": 0.15,
    "truth feed": 0.5,
    "summary": 0.2,
    "gyro": 0.25,
    "accelerometer": 0.25,
    "wind vane": 0.15,
    "anemometer": 0.1,
    "compass": 0.1,
    "gps receiver": 0.2,
    "escs + motors": 0.2,
    "radio links": 0.25,
    "camera tracker": 0.35,
    "peer slot + lines": 0.25,
    "ground station": 2.0,
    "audit": 0.4,
    "gps monitor": 0.2,
    "taps": 0.1,
}
# instructions per CPU ms on a quiet machine (the lead's measurement of main at 7fd5f8b: 245 M
# instructions and about 40 ms per virtual second of this loop): the instruction budgets
INSTRUCTIONS_PER_MS = 245e6 / 40.0
LOOP_X = 55.0
ROOT_PART = "bench loop"


def entry_points():
    """(part, owner, attribute) of every metered entry point."""
    from firmware_emu.bench.kernel.audit import PacketAudit
    from firmware_emu.bench.kernel.bench import Bench
    from firmware_emu.bench.kernel.lockstep import Lockstep
    from firmware_emu.bench.ends.peers.ground_station import GroundStationPeer
    from firmware_emu.bench.ends.peers.slot import PeerSlot
    from firmware_emu.bench.ends.plant_driver import InProcessPlant
    from firmware_emu.bench.outputs.summary import ErrorStats
    from firmware_emu.bench.kernel.taps import Tap
    from firmware_emu.bench.kernel.truth_feed import TruthFeed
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
    from firmware_emu.mcu.wire import Wire, WireReader
    from plant import Plant
    table = [
        ("mcu + firmware", MCU, ("run_until",)),
        ("mcu + firmware", UART, ("_on_frames", "_on_frame", "_on_retract")),
        ("wires", Wire, ("put", "put_many", "send", "send_bytes", "retract")),
        ("wires", WireReader, ("take", "next_end")),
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

    def __init__(self, clock=time.thread_time_ns):
        self.clock = clock
        self.ns: dict[str, int] = defaultdict(int)
        self.crossings: dict[str, int] = defaultdict(int)     # calls into a part
        self.outgoing: dict[str, int] = defaultdict(int)      # calls from a part into others
        self.stack = [ROOT_PART]
        self.last = [clock()]
        self.on = [False]          # charging only inside the window
        self._saved = []

    def wrap(self, part, fn):
        clock, stack, ns, last, on = self.clock, self.stack, self.ns, self.last, self.on
        crossings, outgoing = self.crossings, self.outgoing

        def metered(*args):
            if not on[0]:
                return fn(*args)
            t = clock()
            caller = stack[-1]
            ns[caller] += t - last[0]
            last[0] = t
            stack.append(part)
            crossings[part] += 1
            outgoing[caller] += 1
            out = fn(*args)             # an exception ends the benchmark: no finally needed
            t = clock()
            ns[part] += t - last[0]
            last[0] = t
            stack.pop()
            return out
        return with_keywords(metered, fn)

    def install(self):
        points, truth_feed_cls = entry_points()
        for part, owner, name in points:
            fn = vars(owner)[name]
            self._saved.append((owner, name, fn))
            setattr(owner, name, self.wrap(part, fn))
        # the feed's readers (closures it hands to devices) are the feed's
        for name in ("component", "components"):
            make = vars(truth_feed_cls).get(name)
            if make is not None:
                self._saved.append((truth_feed_cls, name, make))
                setattr(truth_feed_cls, name, self._wrapped_maker(make))

    def _wrapped_maker(self, make):
        wrap = self.wrap
        return lambda feed, *args: wrap("truth feed", make(feed, *args))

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
# part (level 1, 3) go through these, each a C function that calls its argument and that the
# rig itself never calls (functools.partial would not do: the MCU schedules partials).
_CTX = contextvars.copy_context()
ENTER = (operator.call, _CTX.run)                                   # _operator_call, context_run
LEAVE = (staticmethod,                                             # sm_call
         lambda fn: functools.lru_cache(maxsize=0)(fn))            # uncached_lru_cache_wrapper
TOGGLE_FUNCTIONS = ("_operator_call", "context_run", "sm_call", "uncached_lru_cache_wrapper")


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
            deepest = 2 * len(enters)

            def metered(*args):
                k = level[0]
                if k & 1 or not on[0]:
                    return fn(*args)
                if k >= deepest:
                    too_deep[0] += 1
                    return fn(*args)
                level[0] = k + 1
                out = enters[k >> 1](fn, *args)
                level[0] = k
                return out
        else:
            leaves = tuple(make(fn) for make in LEAVE)
            deepest = 2 * len(leaves)

            def metered(*args):
                k = level[0]
                if not k & 1:
                    return fn(*args)
                if k >= deepest:
                    too_deep[0] += 1
                    return fn(*args)
                level[0] = k + 1
                out = leaves[k >> 1](*args)
                level[0] = k
                return out
        return with_keywords(metered, fn)


def with_keywords(metered, fn):
    """`metered` takes positional arguments only (cheaper); an entry point with keyword
    parameters (the GPS's _send_at(..., count=n)) gets a wrapper that passes them through."""
    import inspect
    try:
        params = inspect.signature(fn).parameters.values()
    except (TypeError, ValueError):
        params = ()
    if not any(p.default is not p.empty or p.kind is p.KEYWORD_ONLY for p in params):
        metered.__wrapped__ = fn
        return metered

    def metered_kw(*args, **kwargs):
        if not kwargs:
            return metered(*args)
        sig_bound = inspect.signature(fn).bind(*args, **kwargs)
        sig_bound.apply_defaults()
        return metered(*sig_bound.args)
    metered_kw.__wrapped__ = fn
    return metered_kw


def make_bench(scenario_name: str, duration_s: float):
    from firmware_emu.bench.kernel.bench import Bench
    from firmware_emu.bench.ends.peers.ground_station import GroundStationPeer
    from firmware_emu.bench.kernel.scenario import load_scenario
    scenario = load_scenario(scenario_name, duration_s=duration_s)
    return Bench(scenario, peer=GroundStationPeer(scenario))


def run_metered(scenario: str, from_s: float, window_s: float, meter: Meter | None,
                at_window=None, collect_all: bool = False):
    """Fly to from_s unmetered, call `at_window()` (the callgrind child: instrumentation on),
    then the window metered (`collect_all`: the whole window inside operator.call, for an
    unmetered callgrind count). Returns the window's CPU ns (this thread's)."""
    if meter is not None:
        meter.install()
    try:
        bench = make_bench(scenario, from_s + window_s)
        bench.run(from_s)
        if at_window is not None:
            at_window()
        if meter is not None:
            meter.start()
        t0 = time.thread_time_ns()
        if isinstance(meter, CallgrindMeter) and meter.target == ROOT_PART:
            meter.level[0] = 1
            operator.call(bench.run, from_s + window_s)
            meter.level[0] = 0
        elif collect_all:
            operator.call(bench.run, from_s + window_s)
        else:
            bench.run(from_s + window_s)
        cpu_ns = time.thread_time_ns() - t0
        if meter is not None:
            meter.stop()
        bench.close()
    finally:
        if meter is not None:
            meter.uninstall()
    return cpu_ns


def cpu_figures(scenario, from_s, window_s):
    """The window flown unmetered and metered: {"ms": CPU ms per virtual s by part (as metered),
    "in", "out": crossings per virtual s into and out of each part, "metered_ms", "plain_ms"}."""
    plain = run_metered(scenario, from_s, window_s, None)
    meter = Meter()
    metered = run_metered(scenario, from_s, window_s, meter)
    return {"ms": {p: meter.ns.get(p, 0) / 1e6 / window_s for p in BUDGET_MS},
            "in": {p: meter.crossings.get(p, 0) / window_s for p in BUDGET_MS},
            "out": {p: meter.outgoing.get(p, 0) / window_s for p in BUDGET_MS},
            "metered_ms": metered / 1e6 / window_s, "plain_ms": plain / 1e6 / window_s}


# -- the meter's own cost ------------------------------------------------------------------------
CALIBRATION_CALLS = 20000


def calibration_run(meter, which: str) -> int:
    """A synthetic pair of parts: "calib-a" calls "calib-b" (which does nothing) CALIBRATION_CALLS
    times through `meter` (None: unmetered). which: "metered", "loop" (the bare loop, calling
    nothing) or "loop+call" (the loop calling the function directly). Returns this thread's CPU ns."""
    n = CALIBRATION_CALLS

    def b(x):
        return x

    def a_call(x):
        for _ in range(n):
            b(x)

    def a_loop(x):
        for _ in range(n):
            pass
    if which == "metered":
        wb = meter.wrap("calib-b", b)

        def a(x):
            for _ in range(n):
                wb(x)
        fn = meter.wrap("calib-a", a)
        meter.start()
    else:
        fn = a_call if which == "loop+call" else a_loop
    t0 = time.thread_time_ns()
    if meter is None:
        operator.call(fn, 1)         # (a callgrind child collects this: see _callgrind_one)
    else:
        fn(1)
    t = time.thread_time_ns() - t0
    if meter is not None and not isinstance(meter, CallgrindMeter):
        meter.stop()
    return t


def meter_costs(metered_a: float, metered_b: float, loop: float, loop_call: float) -> tuple[float, float]:
    """(cost charged to the caller, cost charged to the callee) per crossing, from the
    calibration: the caller's share is what calib-a was charged beyond its bare loop; the
    callee's what calib-b was charged beyond the call itself."""
    n = CALIBRATION_CALLS
    return max(0.0, (metered_a - loop) / n), max(0.0, (metered_b - (loop_call - loop)) / n)


def without_meter(raw: dict, cross_in: dict, cross_out: dict, costs: tuple[float, float]) -> dict:
    """Each part's figure less the meter's cost of the crossings it was charged with."""
    c_out, c_in = costs
    return {p: max(0.0, v - c_in * cross_in[p] - c_out * cross_out[p]) for p, v in raw.items()}


def cpu_meter_costs() -> tuple[float, float]:
    """meter_costs for the CPU meter (ns per crossing), median of 5 calibrations."""
    runs = []
    for _ in range(5):
        m = Meter()
        calibration_run(m, "metered")
        runs.append(meter_costs(m.ns["calib-a"], m.ns["calib-b"], calibration_run(None, "loop"),
                                calibration_run(None, "loop+call")))
    return tuple(sorted(r[i] for r in runs)[2] for i in (0, 1))


# -- instructions (callgrind) -------------------------------------------------------------------
def _callgrind_one(job: tuple[str, str], scenario: str, from_s: float, window_s: float) -> int:
    """Instructions collected in one callgrind run of a child of this script. job: ("collect",
    PART) (that part's exclusive share of the window), ("collect", "-") (the whole window,
    unmetered) or ("calibrate", WHICH) (calibration_run). Valgrind runs the flight up to the
    window without instrumentation (several times faster); the child then waits while
    `callgrind_control -i on` turns it on."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    cmd = ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", "--instr-atstart=no",
           "--collect-atstart=no", *(f"--toggle-collect={f}" for f in TOGGLE_FUNCTIONS), sys.executable,
           os.path.abspath(__file__), "--scenario", scenario, "--from-s", repr(from_s),
           "--window-s", repr(window_s), f"--_{job[0]}", job[1]]
    p = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, cwd=root)
    line = p.stdout.readline()
    if line.strip() != "READY":
        p.kill()
        raise RuntimeError(f"callgrind {job}: the child said {line!r}; stderr ends:\n"
                           f"{p.stderr.read()[-2000:]}")
    subprocess.run(["callgrind_control", "--instr=on", str(p.pid)], check=True, capture_output=True,
                   timeout=600)
    _, err = p.communicate("go\n")
    for line in err.splitlines():
        if line.startswith("too deep:"):
            print(f"  callgrind {job}: {line}")
        if "Collected :" in line:
            return int(line.split("Collected :")[1].strip())
    raise RuntimeError(f"callgrind {job}: no 'Collected' line; stderr ends:\n{err[-2000:]}")


CALIBRATIONS = (("calibrate", "calib-a"), ("calibrate", "calib-b"), ("calibrate", "loop"),
                ("calibrate", "loop+call"))


def instruction_figures(scenario, from_s, window_s, jobs: int, parts=None):
    """(instructions per virtual s by part (`parts`: those only), unmetered total per virtual s,
    the meter's cost per crossing (to the caller, to the callee) in instructions)."""
    import concurrent.futures
    runs = [("collect", "-")] + [("collect", p) for p in (parts or BUDGET_MS)] + list(CALIBRATIONS)
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = {r: pool.submit(_callgrind_one, r, scenario, from_s, window_s) for r in runs}
        counts = {r: f.result() for r, f in futures.items()}
    total = counts[("collect", "-")]
    costs = meter_costs(*(counts[c] for c in CALIBRATIONS))
    return ({p: counts[("collect", p)] / window_s for p in (parts or BUDGET_MS)}, total / window_s,
            costs)


def _child(args) -> int:
    def at_window():
        print("READY", flush=True)
        sys.stdin.readline()
    if args._calibrate is not None:
        at_window()
        which = args._calibrate
        if which in ("calib-a", "calib-b"):
            calibration_run(CallgrindMeter(which), "metered")
        else:
            calibration_run(None, which)
    elif args._collect == "-":
        run_metered(args.scenario, args.from_s, args.window_s, None, at_window, collect_all=True)
    else:
        meter = CallgrindMeter(args._collect)
        run_metered(args.scenario, args.from_s, args.window_s, meter, at_window)
        if meter.too_deep[0]:
            print(f"too deep: {meter.too_deep[0]} calls of {args._collect} not separated", file=sys.stderr)
    return 0


# -- printing -----------------------------------------------------------------------------------
def print_table(ms, cross_in, instr):
    head = f"  {'part':18s} {'ms/s':>7s} {'budget':>7s} {'x':>6s} {'calls/s':>8s}"
    if instr is not None:
        head += f" {'Minstr/s':>9s} {'budget':>7s} {'x':>6s}"
    print(head)
    for part, b in BUDGET_MS.items():
        line = f"  {part:18s} {ms[part]:7.2f} {b:7.2f} {ms[part] / b:6.2f} {cross_in[part]:8.0f}"
        if instr is not None and part in instr:
            ib = b * INSTRUCTIONS_PER_MS
            line += f" {instr[part] / 1e6:9.2f} {ib / 1e6:7.2f} {instr[part] / ib:6.2f}"
        print(line)
    total_b = sum(BUDGET_MS.values())
    line = f"  {'all':18s} {sum(ms.values()):7.2f} {total_b:7.2f} {sum(ms.values()) / total_b:6.2f} {'':8s}"
    if instr is not None and len(instr) == len(BUDGET_MS):
        ib = total_b * INSTRUCTIONS_PER_MS
        line += f" {sum(instr.values()) / 1e6:9.2f} {ib / 1e6:7.2f} {sum(instr.values()) / ib:6.2f}"
    print(line)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenario", default="thesis-wind-3-30")
    ap.add_argument("--from-s", type=float, default=30.0)
    ap.add_argument("--window-s", type=float, default=5.0)
    ap.add_argument("--instructions", action="store_true",
                    help="also count instructions per part with callgrind (slow)")
    ap.add_argument("--jobs", type=int, default=2, help="callgrind runs at once (--instructions)")
    ap.add_argument("--parts", help="comma-separated parts to count instructions of (default: all)")
    ap.add_argument("--_collect", help=argparse.SUPPRESS)
    ap.add_argument("--_calibrate", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args._collect is not None or args._calibrate is not None:
        return _child(args)
    if not args.window_s > 0 or args.from_s < 0:
        print("error: --window-s must be > 0 and --from-s >= 0", file=sys.stderr)
        return 2
    parts = None
    if args.parts:
        parts = [p.strip() for p in args.parts.split(",")]
        unknown = [p for p in parts if p not in BUDGET_MS]
        if unknown:
            print(f"error: --parts: unknown part {unknown[0]!r} (parts: {', '.join(BUDGET_MS)})",
                  file=sys.stderr)
            return 2
    if args.instructions and shutil.which("valgrind") is None:
        print("--instructions: valgrind is not installed; CPU figures only")
        args.instructions = False
    print(f"== bench_loop_parts: {args.scenario}, virtual {args.from_s:g}..{args.from_s + args.window_s:g} s, "
          f"per virtual second; a {LOOP_X:g}x loop may spend {1000.0 / LOOP_X:.1f} ms in all")
    cpu = cpu_figures(args.scenario, args.from_s, args.window_s)
    c_out, c_in = costs_ns = cpu_meter_costs()
    ms = without_meter(cpu["ms"], cpu["in"], cpu["out"], (c_out / 1e6, c_in / 1e6))
    print(f"CPU (this thread): {cpu['plain_ms']:.1f} ms per virtual s unmetered "
          f"({1000.0 / cpu['plain_ms']:.1f}x real time), {cpu['metered_ms']:.1f} ms metered; the meter's "
          f"{sum(cpu['in'].values()):.0f} crossings/s cost {c_out:.0f} + {c_in:.0f} ns each (caller + callee, "
          f"calibrated), taken out of the parts: they sum to {sum(ms.values()):.1f} ms")
    instr = None
    if args.instructions:
        raw, total, costs = instruction_figures(args.scenario, args.from_s, args.window_s, args.jobs, parts)
        instr = without_meter(raw, cpu["in"], cpu["out"], costs)
        budget_all = 1000.0 / LOOP_X * INSTRUCTIONS_PER_MS
        print(f"instructions (callgrind): {total / 1e6:.1f} M per virtual s unmetered ({total / budget_all:.2f}x "
              f"a {LOOP_X:g}x loop's {budget_all / 1e6:.0f} M); the meter's crossings cost {costs[0]:.0f} + "
              f"{costs[1]:.0f} each (calibrated), taken out of the parts"
              + (f": they sum to {sum(instr.values()) / 1e6:.1f} M" if parts is None else ""))
    print(f"budgets: ms of CPU on a quiet machine; instructions at {INSTRUCTIONS_PER_MS / 1e6:.2f} M per ms")
    print_table(ms, cpu["in"], instr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
