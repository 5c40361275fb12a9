"""`airship-emu faults`: fly the fault-free reference and every row of the matrix on the base
scenario, judge each row against the reference, write the report.

    result = run_campaign("thesis-wind-3-30", rows, out_dir="out/faults", jobs=2)
    result.rows -> [judged row, ...]; result.failed -> [(row name, [verdicts]), ...]

Order of work: the base scenario and every row are checked first (the rows against the board
the base builds: its fault targets and their settings, the windows inside the flight), then
the flights, then the three files. With `jobs` > 1 the flights go to the sweep's local process
pool (firmware_emu/sweep/engine.py LocalEngine, one flight per worker process); with 1 they fly
in this process. Each flight is deterministic, so the report does not depend on either.
"""
from __future__ import annotations

import os
import pathlib
import sys
from dataclasses import dataclass, field

from ..bench.kernel.scenario import named_scenarios
from .flight import build_row_scenario, fly_row
from .matrix import FaultRow, MatrixError, check_rows_against_board
from .report import write_report
from .verdicts import (DETECTION_GRACE_S, FRAME_S, LAG_WINDOW_TAUS, PWM_SLACK, RECOVERY_HOLD_S, SLICE_S,
                       THRUST_TOLERANCE_N, judge, window_stats)

__all__ = ["run_campaign", "CampaignResult", "CampaignFailure", "DEFAULT_BASE", "base_for_workers"]

# station keeping: 3 m/s from 30 deg on the 20 m tether, both controllers holding the airship
# over the anchor and into the wind (thesis 5.3, fig 5.32-5.36; the scenario `make run` flies)
DEFAULT_BASE = "thesis-wind-3-30"


class CampaignFailure(Exception):
    """The campaign cannot judge its rows (the fault-free reference flight failed): exit 1."""


@dataclass
class CampaignResult:
    rows: list
    reference: dict
    files: list = field(default_factory=list)

    @property
    def failed(self) -> list[tuple[str, list[str]]]:
        return [(r["name"], r["failed"]) for r in self.rows if r["failed"]]


def base_for_workers(base: str) -> str:
    """A built-in name as it is; a file as its absolute path (the workers' directory may differ)."""
    if base in named_scenarios():
        return base
    return str(pathlib.Path(base).resolve())


def _check(base, overrides, duration_s, seed, rows: list[FaultRow]):
    """The base scenario as the flights will fly it, and every row against its board."""
    from ..bench import Bench
    from ..bench.outputs.run import configuration_errors
    with configuration_errors():
        scenario = build_row_scenario(base, overrides, duration_s, seed, None)
        if "groundstation" not in scenario.data or scenario.script:
            raise MatrixError(f"--scenario {base}: a campaign's base needs the ground station "
                              "([groundstation], no [[script]]): its answers are what is judged")
        bench = Bench(scenario)
    try:
        check_rows_against_board(rows, bench.board, scenario.duration_s)
    finally:
        bench.close()
    return scenario


def _fly_all(jobs: int, args: list[tuple], log) -> list[dict]:
    if jobs == 1:
        out = []
        for a in args:
            out.append(fly_row(*a))
            log(f"faults: {a[-1]['name'] if a[-1] else 'fault-free reference'} flown")
        return out
    from ..sweep.engine import LocalEngine, WorkerLost
    engine = LocalEngine(jobs)
    results: dict[int, dict] = {}
    try:
        pending: dict = {}
        todo = list(range(len(args)))
        while pending or todo:
            while todo and len(pending) < engine.capacity:
                i = todo.pop(0)
                pending[engine.submit(fly_row, *args[i], key=str(i))] = i
            for fut in engine.wait(list(pending), 0.5):
                i = pending.pop(fut)
                try:
                    results[i] = engine.outcome(fut)
                except WorkerLost as e:
                    if not e.final:
                        todo.append(i)      # flown again, alone (the engine's rule)
                        continue
                    row = args[i][-1]
                    results[i] = _lost(row, str(e))
                log(f"faults: {args[i][-1]['name'] if args[i][-1] else 'fault-free reference'} flown")
        engine.close()
    finally:
        engine.close(cancel=True)
    return [results[i] for i in range(len(args))]


def _lost(row, error: str) -> dict:
    import numpy as np
    empty = lambda *names: {n: np.zeros(0) for n in names}     # noqa: E731
    return {"row": None if row is None else row["name"], "survived": False, "error": error,
            "simulated_s": 0.0, "errors": empty("t_s", "heading_deg", "position_m"),
            "thrust": empty("t_s", "motor1_n", "motor2_n"),
            "applied": empty("t_s", "motor1_permille", "motor2_permille"),
            "accepted_motors_s": np.zeros(0), "sent_motors": np.zeros((0, 3)), "transitions": {}}


def run_campaign(base: str, rows: list[FaultRow], *, out_dir: str = "out/faults", jobs: int = 1,
                 duration_s: float | None = None, seed: int | None = None, overrides=(),
                 quiet: bool = True) -> CampaignResult:
    log = (lambda line: None) if quiet else (lambda line: print(line, file=sys.stderr, flush=True))
    if jobs < 1:
        raise MatrixError(f"--jobs: must be >= 1, got {jobs}")
    if os.path.exists(out_dir) and not os.path.isdir(out_dir):
        raise MatrixError(f"--out {out_dir}: not a directory")
    scenario = _check(base, overrides, duration_s, seed, rows)
    duration = scenario.duration_s
    where = base_for_workers(base)
    args = [(where, tuple(overrides), duration, scenario.seed, None)]
    args += [(where, tuple(overrides), duration, scenario.seed, r.to_dict()) for r in rows]
    log(f"faults: {len(rows)} rows and the fault-free reference, {duration:g} s each of "
        f"{scenario.name} (seed {scenario.seed}), {jobs} job{'s' if jobs != 1 else ''}")
    records = _fly_all(jobs, args, log)
    reference = records[0]
    if not reference["survived"]:
        raise CampaignFailure(f"the fault-free reference flight of {scenario.name} failed: {reference['error']}")
    judged = [judge(r.to_dict(), rec, reference) for r, rec in zip(rows, records[1:])]
    ref_err = reference["errors"]
    summary = {
        "base": {"scenario": scenario.name, "file": str(scenario.path) if scenario.path else None,
                 "duration_s": duration, "seed": scenario.seed, "overrides": list(overrides)},
        "reference": {"survived": reference["survived"],
                      "heading_deg": window_stats(ref_err["t_s"], ref_err["heading_deg"], 0.0, duration + 1),
                      "position_m": window_stats(ref_err["t_s"], ref_err["position_m"], 0.0, duration + 1),
                      "corrupt_acted_on": sum(a["accepted_corrupt"] for a in reference["trust"].values()),
                      "stated_bands": reference["stated_bands"]},
        "definitions": {
            "bands": "per row: each error's largest |value| in the fault-free flight from the "
                     "row's at_s to the end, at least the scenario's [summary] band",
            "recovery_hold_s": RECOVERY_HOLD_S, "thrust_tolerance_n": THRUST_TOLERANCE_N,
            "pwm_slack": PWM_SLACK, "lag_window_time_constants": LAG_WINDOW_TAUS,
            "stop_allowance": f"motor_timeout_ms + {FRAME_S:g} s (a PWM frame) + {SLICE_S:g} s (sampling)",
            "detected": f"every signal of detected_by in its fault state at a slice in "
                        f"[at_s, until_s + {DETECTION_GRACE_S:g} s]",
            "corrupt_acted_on": "the bench's audit, both radio directions: accepted packets never sent"},
        "rows": [{k: v for k, v in r.items()} for r in judged],
        "failed": [{"row": n, "verdicts": v} for n, v in
                   [(r["name"], r["failed"]) for r in judged if r["failed"]]],
    }
    heading = (f"Fault campaign on {scenario.name} ({duration:g} s, seed {scenario.seed}): "
               f"`airship-emu faults --scenario {base}"
               + (f" --duration {duration_s:g}" if duration_s is not None else "") + "`")
    files = write_report(out_dir, judged, summary, heading)
    log(f"faults: written to {out_dir}/: {', '.join(os.path.basename(f) for f in files)}")
    return CampaignResult(judged, reference, files)
