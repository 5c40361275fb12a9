"""`airship-emu sweep SPEC.toml | --builtin NAME [--out DIR] [--workers N | --scheduler ADDRESS]
[--resume] [--quiet]`: the command line's side of runner.run_sweep.

Exit status: 0 every flight has a row (error rows included: they are results); 2 a bad spec or
argument, before any flight; 130 Ctrl-C (the finished rows are kept: --resume); 1 the engine
gave up (the scheduler went away), the finished rows kept.
"""
from __future__ import annotations

import sys

from .spec import SpecError, builtin_spec_path, builtin_specs, load_spec

__all__ = ["add_sweep_parser", "sweep_command"]


def add_sweep_parser(sub) -> None:
    p = sub.add_parser("sweep", help="many closed-loop flights over parameter axes (docs/sweeps.md)")
    p.add_argument("spec", nargs="?", metavar="SPEC.toml", help="the sweep's spec file")
    p.add_argument("--builtin", metavar="NAME", help="a built-in spec instead of a file "
                   f"({', '.join(builtin_specs())})")
    p.add_argument("--out", default="out/sweep", metavar="DIR", help="results.csv, results.parquet, spec.toml, "
                   "plots/ and the journal rows.jsonl (default out/sweep)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N", help="local worker processes (default: every core)")
    where.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                       help="a running Dask scheduler; its workers fly the points")
    p.add_argument("--resume", action="store_true", help="fly only the flights DIR has no row for")
    p.add_argument("--quiet", action="store_true", help="print nothing (no progress bar either)")


def sweep_command(args) -> int:
    from .engine import DaskEngine, EngineError, LocalEngine, default_workers
    from .runner import run_sweep
    if (args.spec is None) == (args.builtin is None):
        raise SpecError("sweep: give a SPEC.toml or --builtin NAME (one of them)")
    spec = load_spec(builtin_spec_path(args.builtin) if args.builtin else args.spec)
    if args.workers is not None and args.workers < 1:
        raise SpecError(f"--workers: must be >= 1, got {args.workers}")
    try:
        engine = (DaskEngine(args.scheduler) if args.scheduler
                  else LocalEngine(args.workers or default_workers()))
    except EngineError as e:
        raise SpecError(str(e)) from None
    try:
        result = run_sweep(spec, args.out, engine, resume=args.resume, quiet=args.quiet,
                           progress=True)
    finally:
        engine.close(cancel=True)
    if result.interrupted:
        return 130
    if result.failure is not None:
        print(f"error: {result.failure}", file=sys.stderr)
        return 1
    return 0
