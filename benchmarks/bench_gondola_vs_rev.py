"""Speed of the whole gondola run (bench_gondola's fast run) against git revisions of the tree.

    .venv/bin/python benchmarks/bench_gondola_vs_rev.py [REV[,REV...]] [--virtual-s S]
                                                        [--repeat N] [--scenario NAME]

Each REV's whole tree is extracted with `git archive` (cached in /tmp, as check_identical.py
does) and the same run (default: 60 virtual s of `checkout`, the scripted peer, the plant
in-process) is timed in a fresh subprocess per run, alternating REVs and the working tree, N
times; the best CPU time of each is kept (the machine is shared: runs made side by side, best of
N, are steadier than separate figures). Prints each one's real-time factor per CPU second and
its speed relative to the first REV, and checks that every run reported the same summary.json
(minus the wall-clock keys): the speed-up must not change behaviour.
Default REV: 0a3e610 (the tree before the loop-performance work of docs/gondola.md).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)

from check_identical import extract, git           # noqa: E402

TIMED = r"""
import json, sys, time
from firmware_emu.bench import Bench, load_scenario   # the package's names: every revision has them
b = Bench(load_scenario(sys.argv[1], duration_s=float(sys.argv[2])))
t0 = time.process_time()
b.run()
cpu = time.process_time() - t0
s = b.summary(None)
b.close()
s.pop("wall_s"); s.pop("real_time_factor"); s["scenario"].pop("file")
print(json.dumps({"cpu_s": cpu, "summary": s}))
"""


def timed_run(tree: str, scenario: str, virtual_s: float) -> tuple[float, dict]:
    env = dict(os.environ, PYTHONPATH=tree, PYTHONHASHSEED="0")
    p = subprocess.run([sys.executable, "-c", TIMED, scenario, str(virtual_s)], cwd=tree, env=env,
                       capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"bench_gondola_vs_rev: the run in {tree} failed:\n{p.stderr[-3000:]}")
    out = json.loads(p.stdout.strip().splitlines()[-1])
    return out["cpu_s"], out["summary"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("revs", nargs="?", default="0a3e610")
    ap.add_argument("--virtual-s", type=float, default=60.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--scenario", default="checkout")
    ap.add_argument("--work", default=os.path.join("/tmp", f"check_identical_{os.getuid()}"))
    args = ap.parse_args(argv)
    trees = {}
    for rev in args.revs.split(","):
        try:
            sha = git("rev-parse", "--verify", rev + "^{commit}")
            os.makedirs(args.work, exist_ok=True)
            trees[rev] = extract(sha, args.work)
        except (subprocess.CalledProcessError, FileNotFoundError) as e:
            print(f"bench_gondola_vs_rev: cannot extract the tree at {rev!r} with git ({e}); "
                  f"it needs the repository's history")
            return 0
    trees["worktree"] = ROOT
    best: dict[str, float] = {}
    summaries: dict[str, dict] = {}
    for _ in range(args.repeat):
        for name, tree in trees.items():
            cpu, summary = timed_run(tree, args.scenario, args.virtual_s)
            best[name] = min(best.get(name, cpu), cpu)
            summaries[name] = summary
    first = next(iter(trees))
    print(f"{args.scenario}, {args.virtual_s:g} virtual s, best CPU time of {args.repeat} alternated "
          f"runs (speed relative to {first}):")
    for name, cpu in best.items():
        print(f"  {name:12s} {args.virtual_s / cpu:6.1f}x real time  ({best[first] / cpu:.2f})")
    same = all(s == summaries[first] for s in summaries.values())
    print("same summary.json in every run" if same else "SUMMARIES DIFFER between revisions")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
