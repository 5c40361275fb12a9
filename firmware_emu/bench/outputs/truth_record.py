"""The plant's truth beside the references in force, sampled for `out/truth.csv` and its plot.

A lockstep recorder (bench.lockstep.recorders) that keeps every `every`-th plant sample (the
default 5 of 20 ms: 10 Hz, enough for motions of seconds; 600 s make 6000 rows):

    t [s], north/east/down [m] (the centre of volume), heading [deg], heading_ref [deg],
    ref_north/ref_east [m], wind_from [deg], wind_speed [m/s] (the truth at the airship),
    motor1/motor2 thrust [N] (what the plant was given), tether_tension [N]

Empty cells where no reference is in force. Floats are written with repr, so they read back
bit for bit, as the ground station's CSV export does.

`TruthRecord(references, path=FILE)` streams each row to FILE as it is sampled and keeps none
(what `airship-emu run` does: memory flat in the flight's length); `close()` ends the file.
Without a path the rows are kept in `rows` (in-process tests of short flights).
`read_truth_rows(FILE)` reads such a file back, row by row, for the plot.
"""
from __future__ import annotations

import csv
import math
import os
from collections.abc import Iterator

from groundstation.flightlog.partial_file import finish_partial, partial_path

__all__ = ["TruthRecord", "TRUTH_HEADER", "read_truth_rows"]

TRUTH_HEADER = ("t [s]", "north [m]", "east [m]", "down [m]", "heading [deg]", "heading_ref [deg]",
                "ref_north [m]", "ref_east [m]", "wind_from [deg]", "wind_speed [m/s]",
                "motor1_thrust [N]", "motor2_thrust [N]", "tether_tension [N]")


def _cells(row) -> list[str]:
    return ["" if v is None else repr(float(v)) for v in row]


class TruthRecord:
    def __init__(self, references, every: int = 5, path: str | os.PathLike | None = None):
        if every < 1:
            raise ValueError(f"every: expected a whole number of plant steps >= 1, got {every!r}")
        self.references = references
        self.every = every
        self._k = 0
        self.rows: list[tuple] | None = None if path is not None else []
        self.path = None if path is None else os.fspath(path)
        self.count = 0          # rows sampled
        self._file = None
        self._writer = None
        if path is not None:
            self._file = open(partial_path(path), "w", newline="", encoding="utf-8")
            self._writer = csv.writer(self._file)
            self._writer.writerow(TRUTH_HEADER)

    def record(self, truth) -> None:
        k = self._k
        self._k = k + 1
        if k % self.every:
            return
        href, pref = self.references(truth.t_s)
        wx, wy = truth.wind_ned_mps[0], truth.wind_ned_mps[1]
        speed = math.hypot(wx, wy)
        wind_from = math.degrees(math.atan2(-wy, -wx)) % 360.0 if speed > 0 else None
        x, y, z = truth.position_ned_m
        m1, m2 = truth.thrust_n
        row = (truth.t_s, x, y, z, truth.heading_deg, href,
               None if pref is None else pref[0], None if pref is None else pref[1],
               wind_from, speed, m1, m2, truth.tether_tension_n)
        self.count += 1
        if self._writer is not None:
            self._writer.writerow(_cells(row))
        else:
            self.rows.append(row)

    def close(self) -> None:
        """End the streamed file and rename it into place (idempotent)."""
        if self._file is not None and not self._file.closed:
            self._file.close()
            finish_partial(self.path)

    def write_csv(self, path: str | os.PathLike) -> str:
        """The kept rows as truth.csv (a record without a path of its own)."""
        if self.rows is None:
            raise ValueError(f"truth rows were streamed to {self.path}, not kept")
        with open(partial_path(path), "w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(TRUTH_HEADER)
            for row in self.rows:
                w.writerow(_cells(row))
        return finish_partial(path)


def read_truth_rows(path: str | os.PathLike) -> Iterator[tuple[float, ...]]:
    """truth.csv's rows (TRUTH_HEADER order) as float tuples, an empty cell as NaN, one at a
    time (repr'd floats read back bit for bit). ValueError (before the first row) if the file
    is not a truth.csv."""
    nan = math.nan
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if header is None or tuple(header) != TRUTH_HEADER:
            raise ValueError(f"{os.fspath(path)}: not a truth.csv (header {header!r})")
        for row in reader:
            yield tuple(float(cell) if cell else nan for cell in row)
