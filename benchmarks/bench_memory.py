"""Peak memory of `airship-emu run` against the flight's length: is it flat?

    .venv/bin/python benchmarks/bench_memory.py [--durations 60,600,3600] [--scenario NAME]
                                                [--rev REV] [--no-plots] [--work DIR]

Each run is `python -m firmware_emu run --scenario NAME --duration S --out TMP --quiet` in a
child process of its own (so nothing of one run is left in the next), and its peak resident set
is the kernel's (os.wait4's ru_maxrss: the most the process ever held, the outputs' writing and
the plots included). With --rev, the same runs are made on REV's tree too (extracted with
`git archive`, cached in --work as check_identical.py does), alternating with the working tree.
Prints one row per duration: peak RSS in MB per tree, wall seconds, and each tree's peak against
its run at the first duration. The default 3600 s take several minutes a tree; --no-plots
leaves the PNG files (matplotlib) out.
Printed, never asserted (a benchmark: docs/closed-loop.md "Memory").
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)

from check_identical import extract, git           # noqa: E402


def peak_rss_mb(tree: str, scenario: str, duration_s: float, plots: bool) -> tuple[float, float]:
    """(peak RSS in MB, wall s) of one run in `tree`, in a child process."""
    out = tempfile.mkdtemp(prefix="bench_memory_")
    cmd = [sys.executable, "-m", "firmware_emu", "run", "--scenario", scenario,
           "--duration", str(duration_s), "--out", out, "--quiet"]
    if not plots:
        cmd.append("--no-plots")
    env = dict(os.environ, PYTHONPATH=tree, PYTHONHASHSEED="0")
    try:
        with tempfile.TemporaryFile() as err:
            t0 = time.monotonic()
            p = subprocess.Popen(cmd, cwd=tree, env=env, stdout=subprocess.DEVNULL, stderr=err)
            _, status, usage = os.wait4(p.pid, 0)
            wall_s = time.monotonic() - t0
            p.returncode = code = os.waitstatus_to_exitcode(status)
            if code != 0:
                err.seek(0)
                raise SystemExit(f"bench_memory: the run in {tree} failed (exit {code}):\n"
                                 f"{err.read().decode(errors='replace')[-3000:]}")
        return usage.ru_maxrss / 1024.0, wall_s       # Linux: ru_maxrss in KiB
    finally:
        shutil.rmtree(out, ignore_errors=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--durations", default="60,600,3600",
                    help="virtual seconds, comma-separated (default 60,600,3600)")
    ap.add_argument("--scenario", default="thesis-wind-3-30")
    ap.add_argument("--rev", help="a git revision to measure beside the working tree")
    ap.add_argument("--no-plots", action="store_true", help="runs without the PNG plots")
    ap.add_argument("--work", default=os.path.join("/tmp", f"check_identical_{os.getuid()}"))
    args = ap.parse_args(argv)
    try:
        durations = [float(d) for d in args.durations.split(",")]
    except ValueError:
        print(f"error: --durations: expected seconds separated by commas, got {args.durations!r}",
              file=sys.stderr)
        return 2
    if not durations or any(not d > 0 for d in durations):
        print(f"error: --durations: every duration must be > 0, got {args.durations!r}",
              file=sys.stderr)
        return 2
    trees = {}
    if args.rev:
        try:
            sha = git("rev-parse", "--verify", args.rev + "^{commit}")
            os.makedirs(args.work, exist_ok=True)
            trees[args.rev] = extract(sha, args.work)
        except (subprocess.CalledProcessError, FileNotFoundError) as e:
            print(f"error: --rev {args.rev}: cannot extract its tree with git ({e})",
                  file=sys.stderr)
            return 2
    trees["worktree"] = ROOT
    plots = "without plots" if args.no_plots else "with plots"
    print(f"peak RSS of `airship-emu run --scenario {args.scenario}` ({plots}), one child "
          f"process per run")
    head = f"{'virtual s':>10s}" + "".join(f"  {name[:12]:>12s} MB  {'wall s':>7s}  {'vs first':>8s}"
                                           for name in trees)
    print(head)
    first: dict[str, float] = {}
    for d in durations:
        cells = f"{d:10.0f}"
        for name, tree in trees.items():
            mb, wall_s = peak_rss_mb(tree, args.scenario, d, not args.no_plots)
            first.setdefault(name, mb)
            cells += f"  {mb:15.1f}  {wall_s:7.1f}  {mb / first[name]:7.2f}x"
        print(cells, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
