"""Behaviour check for plant speed work: the plant of a git revision and the working tree's must
give the same floats, bit for bit.

    .venv/bin/python benchmarks/check_plant_identical.py REV [--duration S] [--only NAME,...]
                                                             [--no-csv] [--work DIR]

REV's tree is extracted with `git archive` (cached, as check_identical.py does) and the same
fingerprints (tests/plant/fingerprints.py, the plant's public API only) are computed in a
subprocess in each tree (so the two plants never share a process):
- trajectories: every scenario of plant/scenarios and of firmware_emu/scenarios (the working
  tree's files, flown by both), at 20 and 50 ms steps, to its own duration (--duration caps it);
  the thrust is the scenario's schedule plus an offset that changes every 5 steps, truth() is
  asked at two steps in three, and the thrust is set again to the same value every 11 steps, so
  the plant runs both with and without a truth between its steps. Hashed: every step's state and
  every truth's fields, packed as IEEE doubles (so -0.0 and 0.0 differ);
- the derivative (make_derivative) with its aux outputs on 3000 random states per scenario and
  per variant of the switches the scenarios leave alone (every aero term off in turn, the
  "thesis" and "none" tethers, the air-relative added mass, no ground contact), as Python floats
  and as numpy float64 (what solve_ivp passes);
- `python -m plant simulate --csv` for every scenario file, at the default step and at
  `--step 0.02 --rate 50`: the CSV bytes.
Prints one line per fingerprint and exits 0 when all are identical, 1 otherwise.
Not a benchmark and not a test: it reads no wall clock except to say how long it took.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)

from check_identical import revision_tree       # noqa: E402

VARIANTS = (
    ("", ()),
    ("+no-coupling", ("airship.aero.added_mass_coupling=false",)),
    ("+no-hull", ("airship.aero.hull_viscous=false",)),
    ("+no-fins", ("airship.aero.fins=false",)),
    ("+no-axial-drag", ("airship.aero.axial_drag=false",)),
    ("+no-side-force", ("airship.aero.side_force=false",)),
    ("+no-lift", ("airship.aero.opposing_lift=false",)),
    ("+no-drag", ("airship.aero.axial_drag=false", "airship.aero.side_force=false",
                  "airship.aero.opposing_lift=false")),
    ("+thesis-tether", ('tether.model="thesis"',)),
    ("+no-tether", ('tether.model="none"',)),
    ("+air-coupling", ('airship.added_mass_velocity="air"',)),
    ("+no-ground", ("airship.ground_contact=false", "initial.on_ground=false")),
)

# tests/plant/fingerprints.py (public API only), run in each tree on a list of jobs
FINGERPRINTS = os.path.join(ROOT, "tests", "plant", "fingerprints.py")
RUN_JOBS = r"""
import json, sys
exec(compile(open(sys.argv[1]).read(), sys.argv[1], "exec"))
out = {}
for label, kind, args in json.loads(sys.argv[2]):
    out[label] = trajectory_hash(*args) if kind == "fly" else derivative_hash(*args)
print(json.dumps(out))
"""


def scenario_files() -> list[tuple[str, str]]:
    out = []
    for pkg in ("plant", "firmware_emu"):
        d = os.path.join(ROOT, pkg, "scenarios")
        out += [(f"{pkg}:{f[:-5]}", os.path.join(d, f)) for f in sorted(os.listdir(d)) if f.endswith(".toml")]
    return out


def fingerprints(tree: str, jobs: list, n_workers: int = 2) -> dict:
    env = dict(os.environ, PYTHONPATH=tree, PYTHONHASHSEED="0")
    chunks = [jobs[i::n_workers] for i in range(n_workers)]
    procs = [subprocess.Popen([sys.executable, "-c", RUN_JOBS, FINGERPRINTS, json.dumps(c)], cwd=tree, env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for c in chunks if c]
    out = {}
    for p in procs:
        stdout, stderr = p.communicate()
        if p.returncode != 0:
            raise SystemExit(f"check_plant_identical: the fingerprint run in {tree} failed:\n{stderr[-3000:]}")
        out.update(json.loads(stdout))
    return out


def csv_bytes(tree: str, path: str, extra: list[str], out_csv: str, duration) -> bytes:
    cmd = [sys.executable, "-m", "plant", "simulate", "--scenario", path, "--csv", out_csv, *extra]
    if duration is not None:
        cmd += ["--duration", str(duration)]
    env = dict(os.environ, PYTHONPATH=tree, PYTHONHASHSEED="0")
    p = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
    if p.returncode != 0:
        return f"exit {p.returncode}: {p.stderr.strip()}".encode()
    with open(out_csv, "rb") as fh:
        return fh.read()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("rev", help="the git revision to compare with")
    ap.add_argument("--duration", type=float, help="cap every trajectory at S virtual seconds")
    ap.add_argument("--only", help="comma-separated scenario names (e.g. thesis-sim1,checkout)")
    ap.add_argument("--no-csv", action="store_true", help="skip the `plant simulate --csv` runs")
    ap.add_argument("--work", default=os.path.join("/tmp", f"check_identical_{os.getuid()}_plant"))
    args = ap.parse_args(argv)
    if args.duration is not None and not args.duration > 0:
        print(f"check_plant_identical: --duration: must be > 0, got {args.duration:g}")
        return 2
    try:
        sha, ref_tree = revision_tree(args.rev, args.work)
    except subprocess.CalledProcessError as e:
        print(f"check_plant_identical: unknown revision {args.rev!r}: {e.stderr.strip()}")
        return 2
    files = scenario_files()
    if args.only:
        wanted = args.only.split(",")
        known = {name.split(":", 1)[1] for name, _ in files}
        unknown = [w for w in wanted if w not in known]
        if unknown:
            print(f"check_plant_identical: --only: unknown {', '.join(unknown)} (known: {', '.join(sorted(known))})")
            return 2
        files = [(n, p) for n, p in files if n.split(":", 1)[1] in wanted]
    t0 = time.monotonic()
    jobs = []
    for name, path in files:
        for step in (0.02, 0.05):
            jobs.append((f"{name} trajectory at {step * 1000:g} ms", "fly", (path, step, args.duration)))
        for label, overrides in VARIANTS:
            jobs.append((f"{name} derivative{label}", "derivative", (path, overrides)))
    results = {}
    for tree in (ref_tree, ROOT):
        results[tree] = fingerprints(tree, jobs)
    bad = 0
    lines = [(label, results[ref_tree][label] == results[ROOT][label]) for label, _, _ in jobs]
    if not args.no_csv:
        csv_dir = os.path.join(args.work, "csv")
        os.makedirs(csv_dir, exist_ok=True)
        for name, path in files:
            for extra in ([], ["--step", "0.02", "--rate", "50"]):
                a = csv_bytes(ref_tree, path, extra, os.path.join(csv_dir, "ref.csv"), args.duration)
                b = csv_bytes(ROOT, path, extra, os.path.join(csv_dir, "new.csv"), args.duration)
                lines.append((f"{name} plant simulate --csv {' '.join(extra)}".rstrip(), a == b))
    for label, same in lines:
        print(f"{label:70s} {'identical' if same else 'DIFFERENT'}")
        bad += not same
    print(f"{len(lines) - bad} of {len(lines)} identical to {args.rev} ({sha[:10]}); "
          f"{time.monotonic() - t0:.0f} s")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
