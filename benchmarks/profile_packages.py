"""Where a bench run's time goes, by package: cProfile self-times summed per package of ours.

A builtin or library function's self-time is charged to the packages of its callers, in
proportion to the time each caller spent in it, so "protocol" includes the struct unpacking it
asked for. Shared by bench_gondola.py and bench_closed_loop.py (not a benchmark itself).
"""
from __future__ import annotations

import cProfile
import pstats

PACKAGES = (("firmware_emu/mcu/", "mcu"), ("firmware_emu/firmware/", "firmware"),
            ("firmware_emu/devices/", "devices"), ("firmware_emu/bench/", "bench"),
            ("/plant/", "plant"), ("/protocol/", "protocol"), ("/groundstation/", "groundstation"))


def package_of(filename: str) -> str | None:
    f = filename.replace("\\", "/")
    for marker, name in PACKAGES:
        if marker in f:
            return name
    return None


def profile_run(bench) -> tuple[dict[str, float], list]:
    """Run `bench` (anything with run() and close()) under cProfile: (seconds by package, the
    15 functions of most self-time as pstats items)."""
    prof = cProfile.Profile()
    prof.enable()
    bench.run()
    prof.disable()
    bench.close()
    st = pstats.Stats(prof)
    totals: dict[str, float] = {}
    for func, (cc, nc, tt, ct, callers) in st.stats.items():
        pkg = package_of(func[0])
        if pkg is not None:
            totals[pkg] = totals.get(pkg, 0.0) + tt
            continue
        edge_total = sum(c[2] for c in callers.values()) or 1.0
        for caller, c in callers.items():
            cp = package_of(caller[0]) or "other"
            totals[cp] = totals.get(cp, 0.0) + tt * c[2] / edge_total
        if not callers:
            totals["other"] = totals.get("other", 0.0) + tt
    top = sorted(st.stats.items(), key=lambda kv: -kv[1][2])[:15]
    return totals, top


def print_profile(totals: dict[str, float], top: list, what: str) -> None:
    """Print profile_run's result: `what` names the profiled run (e.g. "60 virtual s")."""
    import os
    whole = sum(totals.values()) or 1.0
    width = max(map(len, totals), default=5) + 2
    print(f"where the time goes (cProfile of {what}; own time, builtins charged to their callers; "
          f"profiling inflates the total):")
    for pkg, t in sorted(totals.items(), key=lambda kv: -kv[1]):
        print(f"  {pkg:{width}s} {t:7.2f} s  {t / whole:6.1%}")
    print("top functions by own time:")
    for func, (cc, nc, tt, ct, _) in top:
        name = os.path.relpath(func[0]) if func[0].startswith("/") else func[0]
        print(f"  {tt:6.2f} s {nc:9d} calls  {name}:{func[1]}({func[2]})")
