"""Sorting more items than should be held in memory: sorted runs spilled to a temporary file,
then merged (the classic external merge sort).

    rows = ExternalSort(run_items=16384)
    rows.add(key, item)          # any number of times; keys unique and totally ordered
    for key, item in rows:       # once, in key order
        ...
    rows.close()

At most `run_items` items are in memory while adding, and one block of `BLOCK_ITEMS` per run
while merging (a run is pickled in blocks, so its reading back is chunked too). A sort that
never fills a run is done in memory and touches no file. The result is exactly `sorted()`'s
for unique keys (heapq.merge of sorted runs); control.csv gives each row the key (time, kind,
arrival index), which is what a stable sort by (time, kind) amounts to.
"""
from __future__ import annotations

import heapq
import pickle
import tempfile
from typing import Any, Iterator

__all__ = ["ExternalSort"]

BLOCK_ITEMS = 1024


class ExternalSort:
    def __init__(self, run_items: int = 16384):
        if run_items < 1:
            raise ValueError(f"run_items: expected >= 1, got {run_items!r}")
        self.run_items = run_items
        self._buffer: list[tuple[Any, Any]] = []
        self._file = None
        self._runs: list[tuple[int, int]] = []      # (file offset, blocks) of each spilled run
        self.count = 0

    def add(self, key: Any, item: Any) -> None:
        self._buffer.append((key, item))
        self.count += 1
        if len(self._buffer) >= self.run_items:
            self._spill()

    def _spill(self) -> None:
        buf = self._buffer
        buf.sort(key=_key)
        if self._file is None:
            self._file = tempfile.TemporaryFile(prefix="airship-sort-")
        f = self._file
        f.seek(0, 2)
        start, blocks = f.tell(), 0
        for i in range(0, len(buf), BLOCK_ITEMS):
            pickle.dump(buf[i:i + BLOCK_ITEMS], f, protocol=pickle.HIGHEST_PROTOCOL)
            blocks += 1
        self._runs.append((start, blocks))
        self._buffer = []

    def _read_run(self, start: int, blocks: int) -> Iterator[tuple[Any, Any]]:
        f = self._file
        offset = start
        for _ in range(blocks):
            f.seek(offset)
            block = pickle.load(f)
            offset = f.tell()        # the runs share one file: remember where this one is
            yield from block

    def __iter__(self) -> Iterator[tuple[Any, Any]]:
        if not self._runs:
            self._buffer.sort(key=_key)
            yield from self._buffer
            return
        if self._buffer:
            self._spill()
        yield from heapq.merge(*(self._read_run(s, n) for s, n in self._runs), key=_key)

    def close(self) -> None:
        self._buffer = []
        if self._file is not None:
            self._file.close()
            self._file = None


def _key(entry):
    return entry[0]
