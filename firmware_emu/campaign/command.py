"""`airship-emu faults [--scenario BASE] [--only TARGET,...] [--out DIR] [--jobs N]
[--matrix FILE.toml ...] [--duration S] [--seed N] [--set KEY=VALUE ...] [--quiet]`: the command
line's side of runner.run_campaign.

Exit status: 0 every row holds what it must; 1 a row does not (one line per row on stderr,
naming the row and the verdicts), or the fault-free reference flight failed; 2 a bad option or
matrix file (one line naming the field), before any flight; 130 Ctrl-C (the outputs are written
only at the end: an interrupted campaign leaves --out as it was).
"""
from __future__ import annotations

import math
import sys

__all__ = ["add_faults_parser", "faults_command"]


def add_faults_parser(sub) -> None:
    p = sub.add_parser("faults", help="the fault campaign: a flight per fault, judged (docs/faults.md)")
    p.add_argument("--scenario", default=None, metavar="BASE",
                   help="the base scenario, built-in or a file (default thesis-wind-3-30: station keeping)")
    p.add_argument("--only", metavar="TARGET,...", help="only the rows of these fault targets")
    p.add_argument("--out", default="out/faults", metavar="DIR",
                   help="faults.csv, faults.md and summary.json (default out/faults)")
    p.add_argument("--jobs", type=int, metavar="N", help="flights at once, each in its own process "
                   "(default: every core; 1: in this process)")
    p.add_argument("--matrix", action="append", metavar="FILE.toml",
                   help="a matrix file instead of the built-in matrix (may be repeated)")
    p.add_argument("--duration", type=float, metavar="S", help="virtual seconds per flight "
                   "(default: the base scenario's duration_s)")
    p.add_argument("--seed", type=int, help="seed (default: the base scenario's)")
    p.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                   help="override a value of the base scenario, as for run")
    p.add_argument("--quiet", action="store_true", help="print nothing but failures")


def faults_command(args) -> int:
    from ..bench.ends.board_assembly import GondolaBoard
    from ..sweep.engine import default_workers
    from .matrix import MatrixError, builtin_matrix_paths, load_matrix, select_targets
    from .runner import DEFAULT_BASE, CampaignFailure, run_campaign
    from plant.config.bounds import check_duration
    if args.jobs is not None and args.jobs < 1:
        raise MatrixError(f"--jobs: must be >= 1, got {args.jobs}")
    if args.duration is not None:
        check_duration("--duration", args.duration)     # > 0, at most a day (plant.config.bounds)
    rows = load_matrix(args.matrix if args.matrix else builtin_matrix_paths())
    rows = select_targets(rows, args.only, GondolaBoard.fault_targets)
    if not rows:
        raise MatrixError("the matrix has no rows")
    try:
        result = run_campaign(args.scenario or DEFAULT_BASE, rows, out_dir=args.out,
                              jobs=args.jobs or default_workers(), duration_s=args.duration,
                              seed=args.seed, overrides=args.set, quiet=args.quiet)
    except CampaignFailure as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:       # the flights in the pool are ended by the runner
        print(f"faults: interrupted; nothing written to {args.out}", file=sys.stderr)
        return 130
    if not args.quiet:
        from .report import markdown_table
        print(markdown_table(result.rows), end="")
    for name, verdicts in result.failed:
        print(f"faults: row {name}: {', '.join(verdicts)} did not hold", file=sys.stderr)
    return 1 if result.failed else 0
