"""Speed of the MCU model against earlier git revisions of it, measured in one process.

Extracts firmware_emu/mcu at each REV (git archive) into a temporary package, builds the thesis
load (benchmarks/thesis_load.py, both telemetry variants) on each copy and on the working tree's,
and alternates runs of all of them, keeping the best CPU time of each (the machine is shared: a
ratio of runs made side by side is steadier than separate figures). Prints each one's real-time
factor and its speed relative to the first REV, and checks that all give the same statistics,
radio bytes and accumulated firmware readings (same behaviour).
Usage: python benchmarks/bench_mcu_vs_rev.py [REV[,REV...]] [virtual_seconds] [repeat]
       (default REV: 427f4bc, the model before the speed work of docs/mcu.md, Performance)
"""
import argparse
import io
import os
import subprocess
import sys
import tarfile
import tempfile
import time
import types

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)


def load_thesis(package):
    """thesis_load.py compiled against `package` instead of firmware_emu.mcu."""
    src = open(os.path.join(HERE, "thesis_load.py")).read()
    mod = types.ModuleType(f"thesis_load_{package}")
    exec(compile(src.replace("from firmware_emu.mcu import", f"from {package} import"), "thesis_load", "exec"),
         mod.__dict__)
    return mod


def extract(rev, into, package):
    data = subprocess.run(["git", "-C", ROOT, "archive", rev, "firmware_emu/mcu"], check=True,
                          capture_output=True).stdout
    tmp = os.path.join(into, package + "_tar")
    with tarfile.open(fileobj=io.BytesIO(data)) as tar:
        tar.extractall(tmp)
    os.rename(os.path.join(tmp, "firmware_emu", "mcu"), os.path.join(into, package))


def run(tl, tx, virtual_s):
    mcu, acc, radio = tl.build(tx=tx)
    mcu.power_on()
    t0 = time.process_time()
    mcu.run_for(virtual_s)
    cpu = time.process_time() - t0
    return cpu, (mcu.stats().to_dict(), dict(acc), radio.frames_sent, mcu.uart2.rx_overruns)


def _number(kind, minimum):
    def parse(text):
        try:
            v = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a {kind.__name__}, got {text!r}") from None
        if not minimum <= v < float("inf"):
            raise argparse.ArgumentTypeError(f"must be at least {minimum} and finite, got {text!r}")
        return v
    return parse


def main(argv=None):
    p = argparse.ArgumentParser(prog="benchmarks/bench_mcu_vs_rev.py",
                                description="Speed of firmware_emu/mcu against earlier git revisions of it.")
    p.add_argument("revs", nargs="?", default="427f4bc", help="REV[,REV...] (default 427f4bc)")
    p.add_argument("virtual_seconds", nargs="?", type=_number(float, 1e-3), default=5.0,
                   help="virtual seconds per run (default 5)")
    p.add_argument("repeat", nargs="?", type=_number(int, 1), default=5, help="alternated runs (default 5)")
    args = p.parse_args(argv)
    revs = [r for r in args.revs.split(",") if r]
    if not revs:
        p.error(f"no revision in {args.revs!r}")
    virtual_s, repeat = args.virtual_seconds, args.repeat
    with tempfile.TemporaryDirectory() as d:
        sys.path.insert(0, d)
        loads = {}
        for i, rev in enumerate(revs):
            try:
                extract(rev, d, f"mcu_at_rev{i}")
            except (subprocess.CalledProcessError, FileNotFoundError) as e:
                print(f"bench_mcu_vs_rev: cannot extract firmware_emu/mcu at {rev!r} with git ({e}); "
                      f"it needs the repository's history")
                return
            loads[rev] = load_thesis(f"mcu_at_rev{i}")
        loads["worktree"] = load_thesis("firmware_emu.mcu")
        print(f"thesis load, {virtual_s:g} virtual s, best CPU time of {repeat} alternated runs; "
              f"(speed relative to {revs[0]})")
        for tx in ("busy", "interrupt"):
            best, outcome = {}, {}
            for _ in range(repeat):
                for name, tl in loads.items():
                    cpu, out = run(tl, tx, virtual_s)
                    best[name] = min(best.get(name, cpu), cpu)
                    outcome[name] = out
            same = all(o == outcome[revs[0]] for o in outcome.values())
            cells = "  ".join(f"{name}: {virtual_s / b:.1f}x ({best[revs[0]] / b:.2f})" for name, b in best.items())
            print(f"tx={tx:9} {cells}   {'same results' if same else 'RESULTS DIFFER'}")


if __name__ == "__main__":
    main()
