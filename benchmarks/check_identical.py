"""Behaviour check for speed work: the same runs on a git revision's tree and on the working
tree must give byte-identical taps and summary.json.

    .venv/bin/python benchmarks/check_identical.py REV [--seeds 1,2] [--duration S]
                                                       [--only NAME[,NAME...]] [--jobs N]
                                                       [--no-extras] [--work DIR]

For every built-in scenario (firmware_emu/scenarios) and every seed, `python -m firmware_emu run`
is run once in REV's tree (extracted with `git archive` into --work, cached there by the
revision's full hash, so a second check reruns only the working tree) and once in the working
tree, with all seven taps (radio-down, radio-down@gondola, radio-up, radio-up@ground, gps,
gps-tx, camera). Extras (unless --no-extras) add variants the built-in scenarios do not reach:
radio faults on both links, the held truth policy, the thesis's busy-waiting downlink, and an
artificially slow T1 (overruns), and a traced run (`--vcd`: the MCU's event trace, every flag,
ISR entry and exit, UART byte and ADC result with its cycle, is compared too, so a change of
timing that leaves the bytes alone is caught). Compared: every tap byte for byte, and
summary.json without `wall_s` and `real_time_factor` (and with the scenario file's path made
relative to its tree).

--duration S replaces every run's duration (quick checks while working; the default is each
scenario's own). Exit status 0 when everything is identical, 1 otherwise; the first difference
of each run is printed (a key path in summary.json, a byte offset in a tap).
Not a benchmark and not a test: it reads no wall clock except to say how long it took.
"""
from __future__ import annotations

import argparse
import concurrent.futures
import io
import json
import os
import subprocess
import sys
import tarfile
import time
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

STREAMS = ("radio-down", "radio-down@gondola", "radio-up", "radio-up@ground", "gps", "gps-tx",
           "camera")

# (label, scenario, overrides[, traced]): paths the built-in scenarios leave untouched
EXTRAS = (
    ("checkout+faults", "checkout", (
        'faults.events=[{at_s=2.0, until_s=9.0, target="radio-down", bit_error_rate=2e-3, '
        'drop_probability=0.01, burst_probability=0.002, burst_bits=12}, '
        '{at_s=4.0, until_s=12.0, target="radio-up", bit_error_rate=5e-3, drop_probability=0.02}, '
        '{at_s=14.0, until_s=14.5, target="radio-down", outage=true}]',)),
    ("checkout+held", "checkout", ("bench.truth=\"held\"",)),
    ("checkout+busy_wait", "checkout", ("gondola.downlink=\"busy_wait\"",)),
    ("checkout+slow_T1", "checkout", ("gondola.slow_routine=\"T1\"", "gondola.slow_routine_cycles=9000")),
    ("checkout+trace", "checkout", (), True),
)
TRACE_FILES = ("trace.vcd.mcutrace", "trace.vcd")


def git(*args) -> str:
    return subprocess.run(["git", "-C", ROOT, *args], check=True, capture_output=True,
                          text=True).stdout.strip()


def extract(rev_sha: str, work: str) -> str:
    tree = os.path.join(work, rev_sha, "tree")
    if os.path.isdir(tree):
        return tree
    data = subprocess.run(["git", "-C", ROOT, "archive", rev_sha], check=True,
                          capture_output=True).stdout
    tmp = tree + ".partial"
    with tarfile.open(fileobj=io.BytesIO(data)) as tar:
        tar.extractall(tmp)
    os.rename(tmp, tree)
    return tree


def revision_tree(rev: str, work: str) -> tuple[str, str]:
    """(rev's full hash, its tree extracted under work); both trees' imports checked.
    subprocess.CalledProcessError when git does not know rev."""
    sha = git("rev-parse", "--verify", rev + "^{commit}")
    os.makedirs(work, exist_ok=True)
    tree = extract(sha, work)
    check_imports_from(tree)
    check_imports_from(ROOT)
    return sha, tree


def check_imports_from(tree: str) -> None:
    """The runs must use `tree`'s packages, not the editable install's."""
    code = "import firmware_emu, plant, protocol; print(firmware_emu.__file__, plant.__file__, protocol.__file__)"
    out = subprocess.run([sys.executable, "-c", code], cwd=tree, env=dict(os.environ, PYTHONPATH=tree),
                         check=True, capture_output=True, text=True).stdout.split()
    wrong = [f for f in out if not os.path.realpath(f).startswith(os.path.realpath(tree) + os.sep)]
    if wrong:
        raise SystemExit(f"check_identical: {tree}: imports {wrong} from elsewhere")


def scenario_names(tree: str) -> list[str]:
    d = os.path.join(tree, "firmware_emu", "scenarios")
    return sorted(f[:-5] for f in os.listdir(d) if f.endswith(".toml"))


def run_one(tree: str, out: str, scenario: str, overrides, seed: int, duration,
            traced=False) -> str | None:
    """Runs `airship-emu run` in `tree` into `out`; returns an error text or None."""
    if os.path.exists(os.path.join(out, "done")):
        return None
    os.makedirs(out, exist_ok=True)
    cmd = [sys.executable, "-m", "firmware_emu", "run", "--scenario", scenario, "--seed", str(seed),
           "--out", out, "--quiet"]
    if duration is not None:
        cmd += ["--duration", str(duration)]
    for o in overrides:
        cmd += ["--set", o]
    for s in STREAMS:
        cmd += ["--tap", f"{s}={os.path.join(out, s.replace('@', '_at_') + '.bin')}"]
    if traced:
        cmd += ["--vcd", os.path.join(out, "trace.vcd")]
    env = dict(os.environ, PYTHONPATH=tree, PYTHONHASHSEED="0")
    p = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
    if p.returncode != 0:
        return f"exit {p.returncode}: {p.stderr.strip()[-2000:]}"
    open(os.path.join(out, "done"), "w").write(" ".join(cmd))
    return None


def normalised_summary(path: str, tree: str) -> dict:
    d = json.load(open(path))
    d.pop("wall_s", None)
    d.pop("real_time_factor", None)
    f = d.get("scenario", {}).get("file")
    if f:
        d["scenario"]["file"] = os.path.relpath(f, tree)
    return d


def first_difference(a, b, path="") -> str | None:
    if type(a) is not type(b):
        return f"{path or '.'}: {a!r} != {b!r}"
    if isinstance(a, dict):
        for k in list(a) + [k for k in b if k not in a]:
            if k not in a or k not in b:
                return f"{path}.{k}: only in {'reference' if k in a else 'working tree'}"
            d = first_difference(a[k], b[k], f"{path}.{k}")
            if d:
                return d
        if list(a) != list(b):
            return f"{path or '.'}: key order {list(a)} != {list(b)}"
        return None
    if isinstance(a, list):
        if len(a) != len(b):
            return f"{path}: length {len(a)} != {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            d = first_difference(x, y, f"{path}[{i}]")
            if d:
                return d
        return None
    return None if a == b else f"{path}: {a!r} != {b!r}"


def compare(ref_out: str, ref_tree: str, new_out: str, new_tree: str, traced=False) -> list[str]:
    problems = []
    files = [(f"tap {s}", s.replace("@", "_at_") + ".bin") for s in STREAMS]
    if traced:
        files += [(name, name) for name in TRACE_FILES]
    for label, name in files:
        x = open(os.path.join(ref_out, name), "rb").read()
        y = open(os.path.join(new_out, name), "rb").read()
        if x != y:
            at = next((i for i, (p, q) in enumerate(zip(x, y)) if p != q), min(len(x), len(y)))
            problems.append(f"{label}: {len(x)} vs {len(y)} bytes, first difference at byte {at}")
    a = normalised_summary(os.path.join(ref_out, "summary.json"), ref_tree)
    b = normalised_summary(os.path.join(new_out, "summary.json"), new_tree)
    d = first_difference(a, b)
    if d:
        problems.append(f"summary.json{d}")
    return problems


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("rev", help="the git revision to compare with (e.g. 0a3e610, HEAD)")
    ap.add_argument("--seeds", default="1,2", help="comma-separated seeds (default 1,2)")
    ap.add_argument("--duration", type=float, help="replace every run's duration (virtual s)")
    ap.add_argument("--only", help="comma-separated labels (scenario names or extras' labels)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--no-extras", action="store_true")
    # one work folder per checkout: two worktrees checking at once must not share run folders
    # (the reference trees are cached per revision inside it)
    tree_id = zlib.crc32(os.path.realpath(ROOT).encode())
    ap.add_argument("--work", default=os.path.join(
        "/tmp", f"check_identical_{os.getuid()}_{tree_id:08x}"),
        help="where reference trees and runs go (default: one folder per checkout under /tmp)")
    args = ap.parse_args(argv)

    try:
        sha, ref_tree = revision_tree(args.rev, args.work)
    except subprocess.CalledProcessError as e:
        print(f"check_identical: unknown revision {args.rev!r}: {e.stderr.strip()}")
        return 2
    runs = [(name, name, (), False) for name in scenario_names(ref_tree)]
    if not args.no_extras:
        runs += [e if len(e) == 4 else (*e, False) for e in EXTRAS]
    if args.only:
        wanted = args.only.split(",")
        unknown = [w for w in wanted if w not in {r[0] for r in runs}]
        if unknown:
            print(f"check_identical: --only: unknown {', '.join(unknown)} (known: "
                  f"{', '.join(r[0] for r in runs)})")
            return 2
        runs = [r for r in runs if r[0] in wanted]
    seeds = [int(s) for s in args.seeds.split(",")]
    dur = "own" if args.duration is None else f"{args.duration:g}s"
    new_root = os.path.join(args.work, "worktree")
    jobs = []
    for label, scenario, overrides, traced in runs:
        for seed in seeds:
            key = f"{label}-seed{seed}-{dur}"
            jobs.append((key, os.path.join(args.work, sha, key), ref_tree, scenario, overrides, seed, traced))
            jobs.append((key, os.path.join(new_root, key), ROOT, scenario, overrides, seed, traced))
    # the working tree is always rerun
    for key, out, tree, *_ in jobs:
        if tree == ROOT and os.path.exists(os.path.join(out, "done")):
            os.remove(os.path.join(out, "done"))
    t0 = time.monotonic()
    with concurrent.futures.ThreadPoolExecutor(max(1, args.jobs)) as ex:
        futs = {ex.submit(run_one, tree, out, scen, ov, seed, args.duration, traced): (key, tree)
                for key, out, tree, scen, ov, seed, traced in jobs}
        errors = {}
        for f in concurrent.futures.as_completed(futs):
            err = f.result()
            if err:
                errors[futs[f]] = err
    bad = 0
    for label, scenario, overrides, traced in runs:
        for seed in seeds:
            key = f"{label}-seed{seed}-{dur}"
            errs = [f"{'reference' if t != ROOT else 'working tree'} run failed: {e}"
                    for (k, t), e in errors.items() if k == key]
            problems = errs or compare(os.path.join(args.work, sha, key), ref_tree,
                                       os.path.join(new_root, key), ROOT, traced)
            status = "identical" if not problems else "DIFFERENT"
            print(f"{key:45s} {status}")
            for p in problems:
                print(f"    {p}")
            bad += bool(problems)
    print(f"{len(runs) * len(seeds) - bad} of {len(runs) * len(seeds)} identical to {args.rev} "
          f"({sha[:10]}); {time.monotonic() - t0:.0f} s")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
