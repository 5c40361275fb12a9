"""The sweep's journal, DIR/rows.jsonl: one JSON line per finished flight, appended and flushed
as each arrives, so that Ctrl-C, a lost worker or a dead machine keeps every finished row, and
`--resume` flies only the flights whose key (points.flight_key) is not in it yet.

A line: {"key", "point", "seed", "values": {key: value}, "status", "error", "metrics",
"wall_s", "realtime_factor"}. A torn last line (the process killed mid-write) is ignored; the
flight it held is flown again.
"""
from __future__ import annotations

import json
import os
import pathlib

__all__ = ["Journal", "JOURNAL"]

JOURNAL = "rows.jsonl"


class Journal:
    def __init__(self, out_dir: str | os.PathLike):
        self.path = pathlib.Path(out_dir) / JOURNAL
        self._file = None

    def exists(self) -> bool:
        return self.path.exists()

    def load(self) -> dict:
        """key -> row, of every whole line (a later line for the same key wins)."""
        rows = {}
        if not self.path.exists():
            return rows
        with open(self.path, "rb") as f:
            for line in f:
                try:
                    row = json.loads(line)
                except ValueError:          # a torn line: that flight is flown again
                    continue
                if isinstance(row, dict) and "key" in row:
                    rows[row["key"]] = row
        return rows

    def append(self, row: dict) -> None:
        if self._file is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._file = open(self.path, "a", encoding="utf-8")
            # a torn last line from a killed run would swallow this one: start on a new line
            if self._file.tell() > 0:
                with open(self.path, "rb") as f:
                    f.seek(-1, os.SEEK_END)
                    if f.read(1) != b"\n":
                        self._file.write("\n")
        self._file.write(json.dumps(row) + "\n")
        self._file.flush()

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None
