"""`airship-emu sweep`: fly every (point, seed) of a spec on an engine, keep each finished row,
write the table and the plots.

    result = run_sweep(spec, "out/sweep", LocalEngine(2))          # or DaskEngine(address)

Order of work: every point and every check first (check_against_scenario: a bad spec is one
line before any flight), then DIR/spec.toml and DIR/scenario.toml (the spec as run, and the
scenario's bytes it was run with: `airship-emu sweep DIR/spec.toml --out DIR --resume` goes
on from DIR alone), then the flights. Each finished flight is a line of DIR/rows.jsonl at
once (journal.py); results.csv and results.parquet are written at the end from the journal's
rows of this spec's flights, also after Ctrl-C or a lost scheduler; plots/ once every flight
has a row.

The runner keeps `engine.capacity` flights in flight and collects them as they finish; which
worker flies what, and in which order they finish, changes nothing in the table (the rows are
sorted by point and seed; each flight is deterministic).
"""
from __future__ import annotations

import collections
import pathlib
import signal
import sys
import time
from dataclasses import dataclass, field

from .flight import fly as fly_flight
from .flight import one_line
from .engine import EngineError, WorkerLost
from .journal import Journal
from .points import flights_of, points_of
from .results import table_rows, write_results
from .spec import SpecError, SweepSpec, check_against_scenario

__all__ = ["run_sweep", "SweepResult", "SPEC_FILE", "SCENARIO_FILE", "prepare_out_dir"]

SPEC_FILE = "spec.toml"
SCENARIO_FILE = "scenario.toml"
POLL_S = 0.5            # how often the runner looks up from waiting (progress bar, Ctrl-C)


@dataclass
class SweepResult:
    out_dir: pathlib.Path
    flights: int                    # in the spec (distinct ones)
    already: int                    # found in the journal (--resume)
    flown: int                      # finished in this run
    errors: int                     # error rows among all finished
    interrupted: bool = False
    failure: str | None = None      # the engine gave up (EngineError)
    files: list = field(default_factory=list)
    timings: list = field(default_factory=list)   # (submitted, collected, wall_s, cpu_s) per flight flown

    @property
    def missing(self) -> int:
        return self.flights - self.already - self.flown

    @property
    def complete(self) -> bool:
        return self.missing == 0


def prepare_out_dir(out_dir, resume: bool) -> Journal:
    """The journal to write to; refuses to start over a sweep already in DIR without --resume
    (nothing is lost by a forgotten flag)."""
    journal = Journal(out_dir)
    if journal.exists() and not resume:
        raise SpecError(f"--out {out_dir}: holds a sweep already ({journal.path.name}); give "
                        "--resume to fly only what is missing, or another directory")
    p = pathlib.Path(out_dir)
    if p.exists() and not p.is_dir():
        raise SpecError(f"--out {out_dir}: not a directory")
    return journal


def run_sweep(spec: SweepSpec, out_dir, engine, *, resume: bool = False, quiet: bool = True,
              progress: bool = False, plots: bool = True, fly=fly_flight, on_row=None,
              log=None) -> SweepResult:
    """Fly what is missing of `spec` into `out_dir` on `engine`. The caller closes the engine;
    the runner closes it first (cancelling what is in flight) only when it stops early.
    `plots=False` skips plots/ (the tests' sweeps).

    `fly` (the flight function, importable by the workers) and `on_row(row)` (called in the
    runner as each row is kept) are for tests and benchmarks; `log(line)` gets the start and end
    lines (stderr by default unless `quiet`)."""
    if log is None:
        log = (lambda line: None) if quiet else (lambda line: print(line, file=sys.stderr, flush=True))
    points = points_of(spec)
    flights = flights_of(spec, points)
    # two sampled points can coincide (list axes only): the same flight, flown once
    unique = list({f.key: f for f in flights}.values())
    check_against_scenario(spec, points[0].values)
    journal = prepare_out_dir(out_dir, resume)
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / SCENARIO_FILE).write_bytes(spec.scenario_bytes)
    (out / SPEC_FILE).write_text(spec.as_toml(SCENARIO_FILE), encoding="utf-8")
    keys = {f.key for f in unique}
    rows = {k: r for k, r in journal.load().items() if k in keys} if resume else {}
    todo = collections.deque(f for f in unique if f.key not in rows)
    result = SweepResult(out, len(unique), len(rows), 0, 0)
    errors = sum(r["status"] == "error" for r in rows.values())
    log(f"sweep: {len(points)} points x {len(spec.seeds)} seeds = {len(unique)} flights of "
        f"{spec.duration_s:g} s" + (f" ({len(rows)} in {out} already)" if rows else "")
        + f", on {engine.describe()}")
    bar = _progress_bar(len(todo), progress and not quiet)
    in_flight: dict = {}
    text, name = spec.scenario_text, spec.scenario_name
    try:
        while todo or in_flight:
            while todo and len(in_flight) < engine.capacity:
                f = todo.popleft()
                fut = engine.submit(fly, text, name, f.point.values, spec.duration_s, f.seed, key=f.key)
                in_flight[fut] = (f, time.perf_counter())
            for fut in engine.wait(list(in_flight), POLL_S):
                f, submitted = in_flight.pop(fut)
                try:
                    outcome = fly_outcome = engine.outcome(fut)
                except WorkerLost as e:
                    if not e.final:
                        todo.appendleft(f)          # flown again, first
                        continue
                    outcome = {"status": "error", "error": str(e), "metrics": None,
                               "wall_s": None, "cpu_s": None, "realtime_factor": None}
                    fly_outcome = None
                row = {"key": f.key, "point": f.point.index, "seed": f.seed, "values": f.point.values,
                       **outcome}
                journal.append(row)
                rows[f.key] = row
                result.flown += 1
                if fly_outcome is not None:
                    result.timings.append((submitted, time.perf_counter(), outcome["wall_s"],
                                           outcome.get("cpu_s")))
                errors += row["status"] == "error"
                if bar is not None:
                    bar.update(1)
                    bar.set_postfix_str(f"{errors} errors", refresh=False)
                if on_row is not None:
                    on_row(row)
    except KeyboardInterrupt:
        result.interrupted = True
    except EngineError as e:
        result.failure = str(e)
    finally:
        previous = _hold_sigint()          # the files are written whole, a second Ctrl-C or not
        try:
            if bar is not None:
                bar.close()
            if in_flight or result.interrupted or result.failure is not None:
                try:                    # the flights still running: ended, flown again on --resume
                    engine.close(cancel=True)
                except Exception as e:  # noqa: BLE001 - a failing shutdown must not lose the rows
                    log(f"sweep: closing the engine: {one_line(e)}")
            journal.close()
            table = table_rows(spec, flights, rows)
            result.errors = sum(r["status"] == "error" for r in table)
            result.files = write_results(out, spec, table)
            if spec.least is not None:
                from .least import write_least
                result.files.append(write_least(out, spec, table))
            if result.complete and plots:
                from .plots import write_plots
                result.files += [f"plots/{p}" for p in write_plots(out / "plots", spec, table)]
        finally:
            _restore_sigint(previous)
    done = result.already + result.flown
    end = (f"sweep: {done} of {result.flights} flights in {out}/ ({result.errors} error rows)")
    if result.interrupted:
        end += f"; interrupted: {result.missing} not flown, --resume flies them"
    elif result.failure:
        end += f"; stopped: {result.failure}; --resume flies the {result.missing} not flown"
    log(end)
    return result


def _progress_bar(total: int, on: bool):
    """tqdm on stderr, on a terminal only (rate and time left)."""
    if not on or not sys.stderr.isatty():
        return None
    from tqdm import tqdm
    return tqdm(total=total, unit="flight", file=sys.stderr, dynamic_ncols=True, smoothing=0.1)


def _hold_sigint():
    try:
        return signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:              # not the main thread: nothing to hold
        return None


def _restore_sigint(previous) -> None:
    if previous is not None:
        signal.signal(signal.SIGINT, previous)
