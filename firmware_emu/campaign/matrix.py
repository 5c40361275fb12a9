"""A fault campaign's matrix: TOML files of `[[row]]`s, each one fault switched on mid-flight
and off again (docs/faults.md "Fault campaign").

    [[row]]
    name = "radio-down-outage"     # unique over every file loaded
    target = "radio-down"          # a fault target of the board (firmware_emu/bench/ends/board_assembly.py)
    at_s = 20.0                    # switched on
    until_s = 30.0                 # switched off (required: the campaign measures the recovery)
    settings = { outage = true }   # the target's settings, as in [[faults.events]]
    detected_by = ["gs:radio"]     # signals (firmware_emu/bench/ends/peers/station_watch.py)
    must_hold = ["survived", "motors_safe", "no_corrupt_acted_on", "detected", "recovered"]

The built-in matrix is every `matrix*.toml` beside this file, in name order. Everything here is
checked before any flight; the board's targets and settings by the board itself
(`check_rows_against_board`, the checks `[[faults.events]]` gets). Each problem is one
MatrixError line naming the file, the row and the field (exit 2).
"""
from __future__ import annotations

import pathlib
import tomllib
from dataclasses import dataclass, field

from plant.config import ScenarioError

from ..bench.ends.peers.station_watch import signal_problem
from ..bench.kernel.faults import check_time_s

__all__ = ["FaultRow", "MatrixError", "VERDICTS", "load_matrix", "parse_matrix", "builtin_matrix_paths",
           "check_rows_against_board", "select_targets"]

ROW_KEYS = ("name", "target", "at_s", "until_s", "settings", "detected_by", "must_hold")
REQUIRED = ("name", "target", "at_s", "until_s")
# the verdicts a row may require (verdicts.py computes each for every row)
VERDICTS = ("survived", "motors_safe", "no_corrupt_acted_on", "detected", "recovered")


class MatrixError(ScenarioError):
    """A bad matrix file or option: one line naming the field (the command line's exit 2)."""


@dataclass(frozen=True)
class FaultRow:
    name: str
    target: str
    at_s: float
    until_s: float
    settings: dict = field(default_factory=dict)
    detected_by: tuple[str, ...] = ()
    must_hold: tuple[str, ...] = ()
    source: str = ""                     # "FILE row[i]", for messages

    def fault_event(self) -> dict:
        """The `[[faults.events]]` entry this row adds to the base scenario."""
        return {"at_s": self.at_s, "until_s": self.until_s, "target": self.target, **self.settings}

    def to_dict(self) -> dict:
        return {"name": self.name, "target": self.target, "at_s": self.at_s, "until_s": self.until_s,
                "settings": dict(self.settings), "detected_by": list(self.detected_by),
                "must_hold": list(self.must_hold)}


def builtin_matrix_paths() -> list[pathlib.Path]:
    return sorted(pathlib.Path(__file__).parent.glob("matrix*.toml"))


def _strings(label: str, v, allowed=None) -> tuple[str, ...]:
    if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
        raise MatrixError(f"{label}: expected a list of strings, got {v!r}")
    for i, x in enumerate(v):
        if allowed is not None and x not in allowed:
            raise MatrixError(f"{label}[{i}]: unknown verdict {x!r} (known: {', '.join(allowed)})")
    if len(set(v)) != len(v):
        raise MatrixError(f"{label}: lists an entry twice ({v!r})")
    return tuple(v)


def parse_matrix(data: dict, source: str) -> list[FaultRow]:
    """The rows of one parsed matrix file (`source`: its name, for messages)."""
    for key in data:
        if key != "row":
            raise MatrixError(f"{source}: {key}: unknown key (a matrix holds [[row]] tables only)")
    rows = data.get("row", [])
    if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
        raise MatrixError(f"{source}: row: expected an array of tables ([[row]])")
    out = []
    for i, r in enumerate(rows):
        where = f"{source} row[{i}]"
        for key in r:
            if key not in ROW_KEYS:
                raise MatrixError(f"{where}.{key}: unknown key (known: {', '.join(ROW_KEYS)})")
        if "name" not in r:
            raise MatrixError(f"{where}.name: missing")
        name = r["name"]
        if not isinstance(name, str) or not name or any(c.isspace() or c in ",|" for c in name):
            raise MatrixError(f"{where}.name: expected a non-empty name without spaces, commas or "
                              f"'|', got {name!r}")
        where = f"{source} row[{i}] ({name})"
        for key in REQUIRED:
            if key not in r:
                raise MatrixError(f"{where}.{key}: missing")
        if not isinstance(r["target"], str):
            raise MatrixError(f"{where}.target: expected the name of a fault target, got {r['target']!r}")
        at_s = check_time_s(f"{where}.at_s", r["at_s"], MatrixError)
        until_s = check_time_s(f"{where}.until_s", r["until_s"], MatrixError)
        if until_s <= at_s:
            raise MatrixError(f"{where}.until_s: must be after at_s ({at_s:g}), got {until_s:g}")
        settings = r.get("settings", {})
        if not isinstance(settings, dict):
            raise MatrixError(f"{where}.settings: expected a table, got {settings!r}")
        for key in settings:
            if key in ("at_s", "until_s", "target"):
                raise MatrixError(f"{where}.settings.{key}: is the row's own key, not a setting")
        detected_by = _strings(f"{where}.detected_by", r.get("detected_by", []))
        for j, s in enumerate(detected_by):
            problem = signal_problem(s)
            if problem is not None:
                raise MatrixError(f"{where}.detected_by[{j}]: {problem}")
        must_hold = _strings(f"{where}.must_hold", r.get("must_hold", list(VERDICTS)), VERDICTS)
        if "detected" in must_hold and not detected_by:
            raise MatrixError(f"{where}.must_hold: requires \"detected\" but detected_by names no signal")
        out.append(FaultRow(name, r["target"], at_s, until_s, dict(settings), detected_by, must_hold,
                            where))
    return out


def load_matrix(paths) -> list[FaultRow]:
    """Every row of the files, in order; names unique across them."""
    rows: list[FaultRow] = []
    seen: dict[str, str] = {}
    for path in paths:
        path = pathlib.Path(path)
        label = f"--matrix {path}" if path.parent != pathlib.Path(__file__).parent else path.name
        try:
            raw = path.read_bytes()
        except OSError as e:
            raise MatrixError(f"{label}: {e.strerror or e}") from None
        try:
            data = tomllib.loads(raw.decode("utf-8"))
        except UnicodeDecodeError:
            raise MatrixError(f"{label}: not a UTF-8 text file") from None
        except tomllib.TOMLDecodeError as e:
            raise MatrixError(f"{label}: not valid TOML ({e})") from None
        for row in parse_matrix(data, label):
            if row.name in seen:
                raise MatrixError(f"{row.source}.name: {row.name!r} is also the name of {seen[row.name]}")
            seen[row.name] = row.source
            rows.append(row)
    return rows


def check_rows_against_board(rows: list[FaultRow], board, duration_s: float) -> None:
    """Each row's target is one of the board's, with settings it accepts (the board's own check,
    as for [[faults.events]]), and its window ends inside the flight."""
    targets = tuple(board.fault_targets)
    for row in rows:
        if row.target not in targets:
            raise MatrixError(f"{row.source}.target: unknown target {row.target!r} (this board's "
                              f"targets: {', '.join(targets)})")
        try:
            board.check_fault(row.target, row.settings, f"{row.source}.settings")
        except ValueError as e:
            raise MatrixError(str(e)) from None
        if row.until_s >= duration_s:
            raise MatrixError(f"{row.source}.until_s: {row.until_s:g} s is not inside the flight of "
                              f"{duration_s:g} s (give a longer --duration, or an earlier until_s)")


def select_targets(rows: list[FaultRow], only: str | None, targets) -> list[FaultRow]:
    """`--only TARGET,...`: the rows of those targets (each must be one of the board's)."""
    if only is None:
        return rows
    wanted = [t.strip() for t in only.split(",")]
    for t in wanted:
        if t not in targets:
            raise MatrixError(f"--only: unknown target {t!r} (this board's targets: {', '.join(targets)})")
    picked = [r for r in rows if r.target in wanted]
    if not picked:
        raise MatrixError(f"--only {only}: the matrix has no row for {'these targets' if len(wanted) > 1 else 'this target'}")
    return picked
