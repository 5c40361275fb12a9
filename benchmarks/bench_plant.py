"""Plant speed: the real-time factor at the rig's 20 ms step and at the default 50 ms, against a git
revision's plant in the same process; then steps per second against scipy's solve_ivp at the same
accuracy, and where the time goes (cProfile).

    .venv/bin/python benchmarks/bench_plant.py [--rev REV] [--scenario NAME] [--duration S]
                                               [--repeat N] [--no-solve-ivp]

--rev (default bfd6582, the plant before its speed work; "none" to skip): REV's plant/ is extracted
with `git archive` (cached, as check_identical.py does) and imported in this process beside the
working tree's (each under its own sys.modules while it is built and run), and the two fly the
same scenario alternately, `--repeat` times (default 5); the best CPU time of each is kept and
their ratio printed, with a check that both ended in the same state. Three loops, each `--duration`
virtual seconds (default 120):
- "rig": what the bench does every step: set the thrust, advance one step, ask for the truth
  (bench_closed_loop.py's "plant alone"; the thrust constant, as there);
- "rig, thrust moving": the same with a thrust that changes every step (the motors' lag in a
  closed loop): the truth's derivative cannot be reused as the next step's k1;
- "steps only": advance_to one step at a time, no truth.
Default scenario: thesis-wind-3-30 (a rig scenario, firmware_emu/scenarios; a plant scenario name
or a TOML file works too).

Figures are CPU time on a shared machine: noisy; the ratio of runs made side by side is the
steadier number, and the state check says the two plants computed the same floats.
"""
from __future__ import annotations

import argparse
import contextlib
import cProfile
import io
import os
import pstats
import subprocess
import sys
import time
import tomllib

import numpy as np
from scipy.integrate import solve_ivp

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)

from check_identical import revision_tree                    # noqa: E402
from plant.dynamics.equations import make_derivative         # noqa: E402
from plant.plant import DEFAULT_STEP_S                       # noqa: E402
from plant.simulate import prepare                           # noqa: E402


def scenario_file(name: str) -> str | None:
    for path in (name, os.path.join(ROOT, "plant", "scenarios", f"{name}.toml"),
                 os.path.join(ROOT, "firmware_emu", "scenarios", f"{name}.toml")):
        if os.path.isfile(path):
            return path
    return None


# --- a revision's plant in this process ---
def _ours(name: str) -> bool:
    return name == "plant" or name.startswith("plant.")


@contextlib.contextmanager
def plant_modules(modules: dict):
    """sys.modules holding `modules` as the plant package while inside (the working tree's
    plant put back after): a revision's code that imports, or reads type hints, finds its own."""
    saved = {k: v for k, v in sys.modules.items() if _ours(k)}
    for k in saved:
        del sys.modules[k]
    sys.modules.update(modules)
    try:
        yield
    finally:
        for k in [k for k in sys.modules if _ours(k)]:
            del sys.modules[k]
        sys.modules.update(saved)


def import_plant(tree: str) -> dict:
    """The plant package of `tree`, imported apart from the working tree's: its modules."""
    sys.path.insert(0, tree)
    try:
        with plant_modules({}):
            import plant.config     # noqa: F401  (what the runs use)
            import plant.plant      # noqa: F401
            return {k: v for k, v in sys.modules.items() if _ours(k)}
    finally:
        sys.path.remove(tree)


def make_loop(modules: dict, data: dict, seed, step_s: float, loop: str):
    """run(k0, k1): steps k0 + 1 .. k1 of one loop (see the module's doc) with `modules`' plant;
    and the plant."""
    with plant_modules(modules):
        setup = modules["plant.config"].plant_from_scenario(data, seed)
        p = modules["plant.plant"].Plant(setup.params, setup.wind, setup.initial, step_s=step_s)
    set_thrust, advance_to, truth = p.set_thrust, p.advance_to, p.truth
    set_thrust(0.5, 0.5)

    def rig(k0, k1):
        for k in range(k0 + 1, k1 + 1):
            set_thrust(0.5, 0.5)
            advance_to(k * step_s)
            truth()

    def rig_moving(k0, k1):
        for k in range(k0 + 1, k1 + 1):
            set_thrust(0.5 + 1e-4 * (k % 7), 0.5)
            advance_to(k * step_s)
            truth()

    def steps_only(k0, k1):
        for k in range(k0 + 1, k1 + 1):
            advance_to(k * step_s)

    return {"rig": rig, "rig, thrust moving": rig_moving, "steps only": steps_only}[loop], p


def race(plants: dict, data: dict, seed, step_s: float, duration_s: float, loop: str, chunk_s: float = 1.0):
    """CPU seconds of each plant over the loop, run side by side: a chunk of `chunk_s` virtual
    seconds of one, then of the other, so that both see the same load; and their final states."""
    runs = {label: make_loop(m, data, seed, step_s, loop) for label, m in plants.items()}
    cpu = dict.fromkeys(runs, 0.0)
    n = round(duration_s / step_s)
    per = max(1, round(chunk_s / step_s))
    for k0 in range(0, n, per):
        k1 = min(n, k0 + per)
        for label, (run, _) in runs.items():
            t0 = time.process_time()
            run(k0, k1)
            cpu[label] += time.process_time() - t0
    return cpu, {label: p.state for label, (_, p) in runs.items()}


def compare_with_rev(rev: str, path: str, duration_s: float, repeat: int) -> None:
    try:
        _, tree = revision_tree(rev, os.path.join("/tmp", f"check_identical_{os.getuid()}_plant"))
    except (subprocess.CalledProcessError, FileNotFoundError) as e:
        print(f"bench_plant: cannot extract the tree at {rev!r} with git ({e}); it needs the "
              f"repository's history")
        return
    with open(path, "rb") as fh:
        data = tomllib.load(fh)
    seed = data.get("seed", 1)
    plants = {rev: import_plant(tree), "worktree": import_plant(ROOT)}
    name = os.path.basename(path)[:-5]
    print(f"plant of {rev} against the working tree's, {name}: {repeat} x {duration_s:g} virtual s "
          f"each, run side by side a virtual second at a time; CPU time summed")
    for step_s in (0.02, DEFAULT_STEP_S):
        for loop in ("rig", "rig, thrust moving", "steps only"):
            total = dict.fromkeys(plants, 0.0)
            same = True
            for _ in range(repeat):
                cpu, state = race(plants, data, seed, step_s, duration_s, loop)
                for label in plants:
                    total[label] += cpu[label]
                same &= state[rev] == state["worktree"]
            virtual = repeat * duration_s
            print(f"  {step_s * 1000:3.0f} ms, {loop:19s} {rev}: {virtual / total[rev]:6.0f}x   "
                  f"worktree: {virtual / total['worktree']:6.0f}x   ratio {total[rev] / total['worktree']:.2f}   "
                  f"{'same state' if same else 'STATES DIFFER'}")


# --- against solve_ivp ---
def rk4_run(scenario, duration, step_s):
    run = prepare(scenario, duration, step_s=step_s)
    p = run.plant
    p.set_thrust(*run.thrust.at(0.0))
    n = round(duration / step_s)
    t0 = time.perf_counter()
    out = []
    for k in range(1, int(duration) + 1):
        p.advance_to(k)
        out.append(p.state)
    wall = time.perf_counter() - t0
    return np.array(out), wall, n


def ivp_run(scenario, duration, method, rtol, atol):
    run = prepare(scenario, duration)
    p = run.plant
    f = make_derivative(p.params)
    t1, t2 = run.thrust.at(0.0)
    wind = p.wind
    t0 = time.perf_counter()
    sol = solve_ivp(lambda t, y: f(y, t1, t2, *wind.velocity_ned(t, -y[2])), (0.0, duration),
                    np.array(p.state), method=method, rtol=rtol, atol=atol,
                    t_eval=np.arange(1, int(duration) + 1, dtype=float))
    return sol.y.T, time.perf_counter() - t0, sol.nfev


def pos_err(a, b):
    return float(np.max(np.linalg.norm(a[:, :3] - b[:, :3], axis=1)))


def against_solve_ivp(sc: str, dur: float) -> None:
    ref, ref_wall, ref_nfev = ivp_run(sc, dur, "DOP853", 1e-11, 1e-11)
    print(f"scenario {sc}, {dur:g} s simulated; reference DOP853 rtol=atol=1e-11: {ref_wall:.2f} s, {ref_nfev} evaluations")

    for step in (0.02, DEFAULT_STEP_S, 0.1):
        states, wall, n = rk4_run(sc, dur, step)
        tag = " (default)" if step == DEFAULT_STEP_S else ""
        print(f"RK4 step {step*1000:.0f} ms{tag}: {n / wall:,.0f} steps/s, real-time factor {dur / wall:,.0f}x, "
              f"max position error vs reference {pos_err(states, ref):.2e} m")
    states, rk_wall, _ = rk4_run(sc, dur, DEFAULT_STEP_S)
    target = pos_err(states, ref)

    # solve_ivp at the same accuracy: the loosest tolerance whose error is no larger than RK4's
    for method in ("RK45", "DOP853", "LSODA"):
        chosen = None
        for tol in (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10):
            y, wall, nfev = ivp_run(sc, dur, method, tol, tol)
            err = pos_err(y, ref)
            if err <= max(target, 1e-12):
                chosen = (tol, wall, nfev, err)
                break
        if chosen:
            tol, wall, nfev, err = chosen
            print(f"solve_ivp {method} at the same accuracy (rtol=atol={tol:g}, error {err:.1e} m): "
                  f"{wall:.3f} s, {nfev} evaluations; RK4 is {wall / rk_wall:.1f}x faster")
        else:
            print(f"solve_ivp {method}: did not reach {target:.1e} m down to rtol 1e-10")
    _, wall, nfev = ivp_run(sc, dur, "DOP853", 1e-9, 1e-9)
    print(f"solve_ivp DOP853 at rtol=atol=1e-9 (the accuracy check): {wall:.3f} s, {nfev} evaluations; "
          f"RK4 at {DEFAULT_STEP_S * 1000:.0f} ms is {wall / rk_wall:.1f}x faster")

    pr = cProfile.Profile()
    pr.enable()
    rk4_run(sc, dur, DEFAULT_STEP_S)
    pr.disable()
    s = io.StringIO()
    pstats.Stats(pr, stream=s).sort_stats("tottime").print_stats(10)
    print("where the time goes (cProfile, by own time; cProfile's overhead inflates call-heavy code):")
    for line in s.getvalue().splitlines():
        if line.strip() and ("{" in line or "/" in line or "ncalls" in line or "<" in line):
            print("  " + line.strip()[:150])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rev", default="bfd6582", help='the revision to compare with ("none": skip)')
    ap.add_argument("--scenario", default="thesis-wind-3-30")
    ap.add_argument("--duration", type=float, default=120.0, help="virtual s of each timed run")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--no-solve-ivp", action="store_true", help="skip the solve_ivp comparison")
    ap.add_argument("--ivp-scenario", default="thesis-sim2-2.5", help="scenario of the solve_ivp part")
    ap.add_argument("--ivp-duration", type=float, default=300.0)
    args = ap.parse_args(argv)
    for flag, v in (("--duration", args.duration), ("--ivp-duration", args.ivp_duration)):
        if not v > 0:
            print(f"bench_plant: {flag}: must be > 0, got {v:g}")
            return 2
    if args.repeat < 1:
        print(f"bench_plant: --repeat: must be at least 1, got {args.repeat}")
        return 2
    path = scenario_file(args.scenario)
    if path is None:
        print(f"bench_plant: --scenario: no scenario {args.scenario!r} (a name of plant/scenarios or "
              f"firmware_emu/scenarios, or a file)")
        return 2
    if args.rev != "none":
        compare_with_rev(args.rev, path, args.duration, args.repeat)
    if not args.no_solve_ivp:
        against_solve_ivp(args.ivp_scenario, args.ivp_duration)
    return 0


if __name__ == "__main__":
    sys.exit(main())
