"""A series drawn as a bounded min/max envelope: what the plots keep of a flight of any length.

`Envelope(n_values)` takes rows `add(t_s, v1, ..., vn)` in time order and keeps:

- up to `exact_rows` rows (default 4 x `max_buckets` = 16 384): every row, drawn point for point,
  exactly as the whole series would be (a short flight's plots do not change at all);
- past that, buckets of time: bucket k holds the rows with `origin_s + k * width_s <= t <
  origin_s + (k + 1) * width_s` (`bucket_of`), at most `max_buckets` (4096) of them. A row that
  would fall in bucket `max_buckets` doubles the width, which merges neighbouring pairs (2j and
  2j + 1 -> j), so the bound holds whatever the flight's length, and after any doubling at
  least max_buckets / 2 = 2048 buckets cover the time flown since the first row.

A bucket keeps, of its rows with every value finite, the first, the last, and for each value the
row of its minimum and the row of its maximum (the earliest of equal ones), each with its time:
drawn in time order the line passes through every extreme at the sample's own time, so steps and
one-sample spikes survive, and a bucket's drawn min and max are its rows' min and max. The rows
kept are rows of the series (nothing is interpolated), in the series' order.

Gaps (a row with a NaN value; matplotlib breaks a line there): a bucket reduces its finite rows
in three parts, before its first NaN row (the head), after its last (the tail) and between them
(the middle), and keeps its first and last NaN rows themselves. So a line is never drawn across a
gap that touches a bucket's edge; it can be drawn across a gap only inside one bucket's middle
(between two NaN rows of that bucket), less than half a pixel column wide.

The bound: 2048 buckets over the flight's span are more than twice the 800 pixel columns of
the widest figure (the ground station's, 8 in at 100 dpi; the truth plot's 12 in hold two
columns of axes; every axes is narrower than its figure), so each pixel column of a line's axes
is covered by at least two buckets. A part draws at most 2 + 2n rows (4 for one value): at most
16 384 points for a line with no gaps, as in the exact form.

How: rows are appended to float arrays (8 bytes a value and its time); once past exact_rows,
every `chunk_rows` new rows (default 2 x max_buckets = 8192) the whole store is reduced with
numpy to the rows its buckets keep. The rows a bucket keeps reduce to the same bucket again
(the same head, gaps, middle and tail), so reducing kept rows with new ones, or merging two
buckets when the width doubles, gives what one reduction of the whole series would: the result
does not depend on when the reductions ran. Memory: at most 4 x max_buckets + chunk_rows rows a
series with no gaps (24 576: under 0.4 MB for one value), whatever the flight's length.
"""
from __future__ import annotations

from array import array

import numpy as np

__all__ = ["Envelope", "MAX_BUCKETS"]

#: The most buckets an envelope keeps (at least half as many cover the span after a doubling).
MAX_BUCKETS = 4096


class Envelope:
    """The bounded envelope of one series of rows (t_s, v1..vn); see the module's text."""

    __slots__ = ("n_values", "max_buckets", "exact_rows", "chunk_rows", "origin_s", "width_s",
                 "_rows_reduced", "_t", "_cols", "_reduced_rows", "_room", "_put_t", "_puts")

    def __init__(self, n_values: int = 1, max_buckets: int | None = None,
                 exact_rows: int | None = None, chunk_rows: int | None = None):
        max_buckets = MAX_BUCKETS if max_buckets is None else max_buckets
        exact_rows = 4 * max_buckets if exact_rows is None else exact_rows
        chunk_rows = 2 * max_buckets if chunk_rows is None else chunk_rows
        if n_values < 1 or max_buckets < 2 or chunk_rows < 1 or exact_rows < 0:
            raise ValueError("an envelope needs at least one value, two buckets and one row a "
                             "chunk")
        self.n_values = n_values
        self.max_buckets = max_buckets
        self.exact_rows = exact_rows
        self.chunk_rows = chunk_rows
        self.origin_s: float | None = None     # set when the rows stop being kept exactly
        self.width_s: float | None = None      # None: exact (every row kept)
        self._t = array("d")
        self._cols = [array("d") for _ in range(n_values)]
        self._rows_reduced = 0                 # rows seen at the last reduction
        self._reduced_rows = 0                 # rows in the store after it
        self._room = self.exact_rows           # rows to add before the next reduction
        self._bind()

    def _bind(self) -> None:
        self._put_t = self._t.append
        self._puts = [c.append for c in self._cols]

    @property
    def rows_seen(self) -> int:
        return self._rows_reduced + len(self._t) - self._reduced_rows

    def __len__(self) -> int:
        return self.rows_seen

    @property
    def exact(self) -> bool:
        """True while every row is kept (the series is drawn point for point)."""
        return self.width_s is None

    @property
    def stored_rows(self) -> int:
        return len(self._t)

    def add(self, t_s: float, *values: float) -> None:
        """One row: its time, then n_values values (NaN for a missing one)."""
        self._put_t(t_s)
        for put, v in zip(self._puts, values):
            put(v)
        self._room -= 1
        if self._room < 0:
            self._reduce()

    def drawn(self) -> tuple[array, list[array]]:
        """The rows to draw: (times, one array per value), in the series' order. The arrays are
        the envelope's own (do not change them); rows may still be added afterwards."""
        if self.width_s is not None and len(self._t) > self._reduced_rows:
            self._reduce()
        return self._t, self._cols

    def bucket_of(self, t_s) -> np.ndarray:
        """The bucket of each time (past the exact form; a time before the origin: bucket 0).
        The envelope also puts a row whose time went back in the bucket of the row before."""
        x = (np.asarray(t_s, dtype=float) - self.origin_s) / self.width_s
        return np.floor(np.maximum(x, 0.0)).astype(np.int64)

    def _reduce(self) -> None:
        self._rows_reduced = self.rows_seen
        t = np.frombuffer(self._t, dtype=float) if len(self._t) else np.zeros(0)
        if self.width_s is None:
            self.origin_s = float(t[0])
            span_s = float(t.max()) - self.origin_s
            # the rows so far fill half the buckets (any width would do: doubling aligns them)
            self.width_s = span_s / (self.max_buckets // 2) if span_s > 0 else 1.0
        k = np.maximum.accumulate(self.bucket_of(t))   # a time that went back: the row before's
        while int(k[-1]) >= self.max_buckets:
            self.width_s *= 2.0
            k //= 2                     # floor(x / 2) == floor(floor(x) / 2): the same buckets
        cols = [np.frombuffer(c, dtype=float) for c in self._cols]
        keep = _kept_rows(k, cols)
        new_t = array("d", t[keep].tobytes())
        new_cols = [array("d", c[keep].tobytes()) for c in cols]
        del t, cols                     # the views of the old arrays, before they are replaced
        self._t, self._cols = new_t, new_cols
        self._bind()
        self._reduced_rows = len(self._t)
        self._room = self.chunk_rows


def _kept_rows(k: np.ndarray, cols: list[np.ndarray]) -> np.ndarray:
    """Indices (increasing) of the rows the buckets keep; k: each row's bucket, non-decreasing."""
    n = len(k)
    idx = np.arange(n)
    finite = np.ones(n, dtype=bool)
    for c in cols:
        finite &= ~np.isnan(c)
    keep = np.zeros(n, dtype=bool)
    gap = np.flatnonzero(~finite)
    # each bucket's first and last NaN row
    if len(gap):
        gk = k[gap]
        first_in_bucket = np.ones(len(gap), dtype=bool)
        first_in_bucket[1:] = gk[1:] != gk[:-1]
        last_in_bucket = np.ones(len(gap), dtype=bool)
        last_in_bucket[:-1] = gk[1:] != gk[:-1]
        keep[gap[first_in_bucket]] = True
        keep[gap[last_in_bucket]] = True
        # each row's part: 0 head (before its bucket's first NaN), 1 middle, 2 tail (after last)
        buckets = gk[first_in_bucket]
        gap_first = gap[first_in_bucket]
        gap_last = gap[last_in_bucket]
        pos = np.searchsorted(buckets, k)
        has_gap = (pos < len(buckets)) & (buckets[np.minimum(pos, len(buckets) - 1)] == k)
        pos = np.minimum(pos, len(buckets) - 1)
        part = np.zeros(n, dtype=np.int64)
        part[has_gap & (idx > gap_first[pos])] = 1
        part[has_gap & (idx > gap_last[pos])] = 2
    else:
        part = np.zeros(n, dtype=np.int64)
    f = np.flatnonzero(finite)
    if len(f):
        key = k[f] * 3 + part[f]        # finite rows of one (bucket, part) are contiguous in f
        starts = np.flatnonzero(np.concatenate(([True], key[1:] != key[:-1])))
        ends = np.concatenate((starts[1:], [len(f)]))
        keep[f[starts]] = True          # first of each part
        keep[f[ends - 1]] = True        # last
        seg = np.repeat(np.arange(len(starts)), ends - starts)
        for c in cols:
            v = c[f]
            for extreme in (np.minimum, np.maximum):
                e = extreme.reduceat(v, starts)
                hits = np.flatnonzero(v == e[seg])
                # the earliest row of each part that holds its extreme
                keep[f[hits[np.searchsorted(hits, starts)]]] = True
    return np.flatnonzero(keep)
