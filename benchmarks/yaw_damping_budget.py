"""Where the yaw damping comes from: each term's share of table 5.1's three pulses and of
thesis-sim1's settling (fig 2.8), as plant/damping_budget.py measures them; printed, not asserted
(tests/plant/test_yaw_damping.py asserts the targets).

    .venv/bin/python benchmarks/yaw_damping_budget.py [--rev REV] [--set section.key=value ...]
                                                      [--no-variants]

--rev REV measures REV's plant instead (its tree extracted with `git archive`, as check_identical.py
does, with this tree's plant/damping_budget.py and plant/scenarios/thesis-yaw-pulse.toml copied in;
only the terms REV has are listed). --set applies overrides to every flight (e.g. the closed-loop
scenarios' old `airship.yaw_damping_nm_s_per_rad=15`). The variants fly the same with a term
changed: the propellers on, the tether at the gondola or at a bridle's confluence, the hull's
rotational added mass off, the residual N_r off.
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

VARIANTS = (
    ("defaults", []),
    ("N_r = 0 (the physical terms alone)", ["airship.yaw_damping_nm_s_per_rad=0"]),
    ("propellers on", ["airship.aero.propellers=true"]),
    ("tether at the gondola (0, 0, 1)", ["tether.attachment_body_m=[0.0, 0.0, 1.0]"]),
    ("tether at a bridle's confluence (1, 0, 1.5)", ["tether.attachment_body_m=[1.0, 0.0, 1.5]"]),
    ("no rotational added mass of the hull (k' = 0)", ["airship.inertia_factors=[0.0758, 0.8684, 0.0]"]),
)


def report(overrides: list[str], variants: bool) -> None:
    from plant.config import ScenarioError, load_scenario, plant_from_scenario
    from plant.damping_budget import PULSE_SCENARIO, TABLE_5_1, pulse_budget, sim1_budget
    rows = VARIANTS if variants else VARIANTS[:1]
    for label, extra in rows:
        over = overrides + extra
        try:
            plant_from_scenario(load_scenario(PULSE_SCENARIO, over))
        except (ScenarioError, ValueError) as e:
            print(f"\n{label}: not in this plant ({e})")
            continue
        print(f"\n== {label} {' '.join(over)}")
        budgets = [pulse_budget(length, over) for length, _ in TABLE_5_1]
        print("table 5.1 (pulse through the motors' lag, 120 s):   " + "   ".join(
            f"{b['length_s']:.0f} s: {b['turned_deg']:6.1f} deg (thesis {t:.0f}, {b['turned_deg'] / t - 1:+.0%})"
            for b, (_, t) in zip(budgets, TABLE_5_1)))
        print("  peak yaw rate deg/s: " + "  ".join(f"{b['peak_rate_deg_s']:.2f}" for b in budgets)
              + "   rate at 120 s: " + "  ".join(f"{b['final_rate_deg_s']:.3f}" for b in budgets))
        print("  share of the motors' angular impulse (" + ", ".join(f"{b['applied_nms']:.2f}" for b in budgets)
              + " N m s):")
        for term in budgets[0]["share"]:
            print(f"    {term:46s} " + "  ".join(f"{b['share'][term]:7.1%}" for b in budgets))
        print(f"    {'sum':46s} " + "  ".join(f"{sum(b['share'].values()):7.1%}" for b in budgets))
        s = sim1_budget(over)
        print("fig 2.8 (thesis-sim1, 600 s): largest |yaw error| per fifth " +
              ", ".join(f"{f:.1f}" for f in s["fifths_max_deg"]) +
              f" deg; last fifth {s['last_fifth_max_deg']:.2f} deg, mean {s['last_fifth_mean_deg']:+.2f}")
        print("  work on the yaw motion from 20 s (J; negative takes energy out):")
        removed = -sum(w for w in s["work_j"].values() if w < 0)
        for term, w in s["work_j"].items():
            share = f"{-w / removed:6.1%} of what is taken out" if w < 0 and removed else ""
            print(f"    {term:46s} {w:8.2f}  {share}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rev", help="measure this git revision's plant")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--no-variants", action="store_true")
    args = ap.parse_args()
    if args.rev:
        sys.path.insert(0, HERE)
        from check_identical import revision_tree
        sha, tree = revision_tree(args.rev, os.path.join("/tmp", f"check_identical_{os.getuid()}_budget"))
        for rel in ("plant/damping_budget.py", "plant/scenarios/thesis-yaw-pulse.toml"):
            if not os.path.exists(os.path.join(tree, rel)):
                shutil.copy(os.path.join(ROOT, rel), os.path.join(tree, rel))
        print(f"the plant of {args.rev} ({sha[:12]})")
        cmd = [sys.executable, os.path.abspath(__file__)] + [f"--set={s}" for s in args.set]
        if args.no_variants:
            cmd.append("--no-variants")
        return subprocess.run(cmd, cwd=tree, env=dict(os.environ, PYTHONPATH=tree)).returncode
    report(args.set, not args.no_variants)
    return 0


if __name__ == "__main__":
    sys.exit(main())
