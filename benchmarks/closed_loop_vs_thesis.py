"""The closed-loop scenarios against the thesis's chapter 5: the figures of docs/closed-loop.md's
comparison table, measured by flying each built-in scenario in full (its own duration and seed) in
one process with the ground station's core (tests/e2e/closed_loop_rig.py's `fly`). Printed, not
asserted (tests/e2e/test_closed_loop.py asserts them on shortened runs).

    .venv/bin/python benchmarks/closed_loop_vs_thesis.py [--rev REV] [--only NAME,...]

--rev REV flies REV's tree instead (extracted with `git archive` as check_identical.py does, this
script run there). Besides the truth, the compass heading as the ground station received it, read
every 200 ms (4.1.5: what the thesis's heading plots show), gives the rate fig 5.41 is read from; and the table 5.1 pulse
through the rig (thesis-yaw-pulse-rig) gives the turn through the real motors' model.
"""
from __future__ import annotations

import argparse
import math
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def wrap(a: float) -> float:
    return (a + 180.0) % 360.0 - 180.0


def fly_with_compass(name: str, duration_s: float | None = None, overrides=()):
    """fly() with the compass headings the core accepted: (flight, [(t_s, heading_deg)])."""
    from tests.e2e.closed_loop_rig import fly
    compass = []

    def on_packet(port, packet, t_s):
        if packet.name == "IMU":
            c = packet.fields.get("compass_tenths_deg")
            if c is not None and c <= 3599:
                compass.append((t_s, c / 10.0))

    return fly(name, duration_s, overrides, on_packet=on_packet), compass


def first(series, pred, after=0.0):
    for t, v in series:
        if t >= after and pred(v):
            return t
    return None


def settled_from(series, band):
    """The first time after which |v| stays within band to the end (None if it ends outside)."""
    last_out = None
    for t, v in series:
        if abs(v) > band:
            last_out = t
    if series and abs(series[-1][1]) > band:
        return None
    return 0.0 if last_out is None else next(t for t, _ in series if t > last_out)


def rms(xs):
    return math.sqrt(sum(x * x for x in xs) / len(xs)) if xs else float("nan")


def rates(series, every_s=0.0):
    """|d heading / dt| between consecutive samples at least every_s apart, deg/s."""
    kept = []
    for t, h in series:
        if not kept or t >= kept[-1][0] + every_s - 1e-9:
            kept.append((t, h))
    return [abs(wrap(b[1] - a[1])) / (b[0] - a[0]) for a, b in zip(kept, kept[1:]) if b[0] > a[0]]


def heading_step(name, switch_s=2.0):
    f, compass = fly_with_compass(name)
    err = f.heading_error()
    reached = first(err, lambda e: abs(e) < 2.0)
    over = -min(e for _, e in err)
    late = [e for t, e in err if t >= 50.0]
    within5 = settled_from(err, 5.0)
    within2 = settled_from(err, 2.0)
    turning = [r for r in f.rows if 4.0 <= r[0] <= 14.0]
    ratio = sum(-r[11] for r in turning) / max(sum(r[10] for r in turning), 1e-9)
    truth_rates = rates([(r[0], r[4]) for r in f.rows])
    print(f"{name}: reaches 2 deg {reached - switch_s:.1f} s after switch-on; overshoot {over:.1f} deg; "
          f"from 50 s |error| {min(map(abs, late)):.2f}..{max(map(abs, late)):.2f} deg; within 5 deg from "
          f"{within5 - switch_s if within5 is not None else float('nan'):.1f} s, within 2 deg from "
          f"{within2 - switch_s if within2 is not None else float('nan'):.1f} s after switch-on; final "
          f"{err[-1][1]:+.2f} deg; reverse/forward thrust {ratio:.3f}; peak yaw rate {max(truth_rates):.1f} deg/s")


def position_step(name="thesis-position-step-1m"):
    f, _ = fly_with_compass(name)
    dist = f.distance_from_reference()
    reached = first(dist, lambda d: d < 0.2, after=10.0)
    heading = max(abs(e) for t, e in f.heading_error() if t >= 2.0)
    swing = lambda a, b: max(d for t, d in dist if a <= t < b)     # noqa: E731
    print(f"{name}: within 0.2 m {reached - 10.0:.1f} s after the step; max distance 40-60 s "
          f"{swing(40, 60):.3f} m, 60-120 s {swing(60, 120):.3f} m; heading within {heading:.2f} deg")


def wind_case(name, duration_s=None):
    f, compass = fly_with_compass(name, duration_s)
    off = f.heading_minus_wind()
    dist = f.distance_from_reference()
    ref = [e for _, e in f.heading_error()]
    late = [d for t, d in dist if t >= 100.0]
    w05 = settled_from(dist, 0.5)
    truth_rates = rates([(r[0], r[4]) for r in f.rows])
    compass_rates = rates(compass, 0.2)          # the compass is read every 200 ms (4.1.5)
    speeds = [r[9] for r in f.rows]
    print(f"{name}: nose vs reference max {max(map(abs, ref)):.2f} deg, vs the real wind rms "
          f"{rms([e for _, e in off]):.2f} max {max(abs(e) for _, e in off):.1f} deg; position early max "
          f"{max(d for t, d in dist if t < 40.0):.2f} m, rms {rms([d for _, d in dist]):.2f} m, max "
          f"{max(d for _, d in dist):.2f} m, rms after 100 s {rms(late):.2f} m, within 0.5 m from "
          f"{w05 if w05 is not None else float('nan'):.0f} s; yaw rate max {max(truth_rates):.1f} deg/s "
          f"(truth, 10 Hz), {max(compass_rates):.1f} deg/s (compass, 5 Hz; p99 "
          f"{sorted(compass_rates)[int(0.99 * len(compass_rates))]:.1f}); wind {min(speeds):.2f}-{max(speeds):.2f} m/s")


def yaw_pulses():
    """Table 5.1 through the rig: thesis-yaw-pulse-rig's operator commands, pulses of 6, 11, 20 s."""
    from firmware_emu.bench import load_scenario
    try:
        load_scenario("thesis-yaw-pulse-rig", [])
    except Exception:
        print("thesis-yaw-pulse-rig: not in this tree")
        return
    got = []
    for length in (6.0, 11.0, 20.0):
        h = [r[4] for r in fly_pulse(length).rows]
        got.append(sum(wrap(b - a) for a, b in zip(h, h[1:])))
    print("table 5.1 through the rig (6, 11, 20 s; thesis 34, 50, 100 deg): "
          + ", ".join(f"{g:.1f}" for g in got))


def fly_pulse(length_s: float, overrides=()):
    """thesis-yaw-pulse-rig with its `stop` moved to length_s after the `motors` command."""
    from tests.e2e.closed_loop_rig import fly

    def edit(scenario):
        actions = scenario.data["operator"]
        for action in actions:
            if action["command"] == "stop":
                action["at_s"] = actions[0]["at_s"] + length_s

    return fly("thesis-yaw-pulse-rig", None, overrides, edit=edit)


CASES = {
    "thesis-heading-step-50": lambda: heading_step("thesis-heading-step-50"),
    "thesis-heading-step-120": lambda: heading_step("thesis-heading-step-120"),
    "thesis-position-step-1m": position_step,
    "thesis-wind-3-30": lambda: wind_case("thesis-wind-3-30"),
    "thesis-varied-wind": lambda: wind_case("thesis-varied-wind"),
    "gusty-0-4": lambda: wind_case("gusty-0-4"),
    "thesis-yaw-pulse-rig": yaw_pulses,
}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rev")
    ap.add_argument("--only", help="comma-separated scenario names")
    args = ap.parse_args()
    if args.rev:
        sys.path.insert(0, HERE)
        from check_identical import revision_tree
        sha, tree = revision_tree(args.rev, os.path.join("/tmp", f"check_identical_{os.getuid()}_closed_loop"))
        rig = os.path.join(tree, "tests", "e2e", "closed_loop_rig.py")
        with open(rig) as f:
            older = "on_packet" not in f.read()
        if older:                      # a rig from before fly() took a packet listener: this tree's
            shutil.copy(os.path.join(ROOT, "tests", "e2e", "closed_loop_rig.py"), rig)
        print(f"the tree of {args.rev} ({sha[:12]})")
        cmd = [sys.executable, os.path.abspath(__file__)] + ([f"--only={args.only}"] if args.only else [])
        return subprocess.run(cmd, cwd=tree, env=dict(os.environ, PYTHONPATH=tree)).returncode
    sys.path.insert(0, os.getcwd())
    names = args.only.split(",") if args.only else list(CASES)
    for name in names:
        CASES[name]()
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
