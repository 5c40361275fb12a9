"""A whole binary trace as numpy columns, for queries over millions of records.

    t = TraceArrays.load(path)
    t.cycle, t.kind, t.name_id, t.value      # one entry per record (name definitions removed)
    t.names[i]                               # the name of id i
    cycles, values = t.select("ISR_ENTER", "irq.T1")

The file is read once (np.fromfile: 16-byte rows) and checked with the rules reader.py applies
record by record, vectorised, with the same messages (file and byte offset): a partial record
at the end, a bad pad byte, an unknown kind, a name id used before its DEF or defined twice, a
name that is not UTF-8, a record stamped before the previous one. Only the name definitions are
walked one by one (a trace holds a few dozen). Memory: 16 bytes a record while loading, 15 after.
"""
from __future__ import annotations

import os

import numpy as np

from .reader import HEADER_BYTES, KIND_NAMES, TraceFormatError, read_header
from .tracer import KINDS, RECORD

__all__ = ["TraceArrays", "ROW"]

ROW = np.dtype([("cycle", "<u8"), ("kind", "u1"), ("pad", "u1"), ("id", "<u2"), ("value", "<u4")])
assert ROW.itemsize == RECORD.size


class TraceArrays:
    def __init__(self, path, fcy_hz, names, cycle, kind, name_id, value):
        self.path = path
        self.fcy_hz = fcy_hz
        self.names = names                    # id -> name (index 0 unused: None)
        self.ids = {n: i for i, n in enumerate(names) if n is not None}
        self.cycle = cycle                    # int64
        self.kind = kind                      # uint8 (tracer.KINDS)
        self.name_id = name_id                # uint16
        self.value = value                    # uint32
        self._masks = {}

    def __len__(self):
        return len(self.cycle)

    @classmethod
    def load(cls, path) -> "TraceArrays":
        path = os.fspath(path)
        fcy = read_header(path)["fcy_hz"]
        raw = np.fromfile(path, dtype=np.uint8, offset=HEADER_BYTES)
        size = RECORD.size
        whole = len(raw) - len(raw) % size
        rows = raw[:whole].view(ROW)
        kind = rows["kind"]
        n = len(rows)
        # walk the name definitions: a DEF row is followed by its name's rows, which are skipped
        names = [None]
        def_row = {}
        is_name = np.zeros(n, dtype=bool)
        candidates = np.flatnonzero(kind == 0)
        pos = 0
        for r in candidates:
            if r < pos:
                continue          # a row of a name (its 9th byte happened to be 0)
            where = HEADER_BYTES + int(r) * size
            cycle, i, length = int(rows["cycle"][r]), int(rows["id"][r]), int(rows["value"][r])
            if rows["pad"][r]:
                raise TraceFormatError(f"{path}: corrupt record at byte {where} (pad byte {rows['pad'][r]:#04x}, not 0)")
            padded_rows = -(-length // size)
            if r + 1 + padded_rows > n:
                raise TraceFormatError(f"{path}: truncated: a partial name definition of "
                                       f"{len(raw) - int(r) * size} bytes at byte {where} (the file "
                                       f"ends mid-record; was the run stopped before stop_trace()?)")
            if cycle != 0 or i == 0:
                raise TraceFormatError(f"{path}: corrupt name definition at byte {where} (cycle {cycle}, id {i})")
            if i in def_row:
                raise TraceFormatError(f"{path}: name id {i} defined twice (second at byte {where})")
            body = raw[(r + 1) * size:(r + 1 + padded_rows) * size].tobytes()
            if body[length:].strip(b"\0"):
                raise TraceFormatError(f"{path}: corrupt name padding after byte {where}")
            try:
                name = body[:length].decode()
            except UnicodeDecodeError:
                raise TraceFormatError(f"{path}: name id {i} at byte {where} is not UTF-8") from None
            while len(names) <= i:
                names.append(None)
            names[i] = name
            def_row[i] = int(r)
            is_name[r:r + 1 + padded_rows] = True
            pos = r + 1 + padded_rows
        if whole != len(raw):
            base = HEADER_BYTES + whole
            raise TraceFormatError(f"{path}: truncated: a partial record of {len(raw) - whole} bytes at byte "
                                   f"{base} (the file ends mid-record; was the run stopped before stop_trace()?)")
        rec = np.flatnonzero(~is_name)
        body = rows[rec]
        offsets = HEADER_BYTES + rec.astype(np.int64) * size
        bad = np.flatnonzero(body["pad"])
        if len(bad):
            b = bad[0]
            raise TraceFormatError(f"{path}: corrupt record at byte {offsets[b]} (pad byte {body['pad'][b]:#04x}, not 0)")
        known = np.zeros(256, dtype=bool)
        known[list(KIND_NAMES)] = True
        bad = np.flatnonzero(~known[body["kind"]])
        if len(bad):
            b = bad[0]
            raise TraceFormatError(f"{path}: unknown record kind {body['kind'][b]} at byte {offsets[b]}")
        first_def = np.full(65536, np.iinfo(np.int64).max, dtype=np.int64)
        for i, r in def_row.items():
            first_def[i] = r
        bad = np.flatnonzero(first_def[body["id"]] > rec)
        if len(bad):
            b = bad[0]
            raise TraceFormatError(f"{path}: record at byte {offsets[b]} uses name id {body['id'][b]}, "
                                   f"which no DEF record before it defines")
        cycle = body["cycle"].astype(np.int64)
        if len(cycle) > 1:
            back = np.flatnonzero(cycle[1:] < cycle[:-1])
            if len(back):
                b = back[0] + 1
                raise TraceFormatError(f"{path}: record at byte {offsets[b]} is stamped cycle {cycle[b]}, "
                                       f"before the previous record's {cycle[b - 1]}")
        return cls(path, fcy, names, cycle, np.ascontiguousarray(body["kind"]),
                   np.ascontiguousarray(body["id"]), np.ascontiguousarray(body["value"]))

    # -- selections ------------------------------------------------------------------------------
    def mask(self, kind, name=None):
        """Boolean mask of the records of `kind` (a name from tracer.KINDS, or a tuple of them)
        and, if given, `name`."""
        key = (kind, name)
        m = self._masks.get(key)
        if m is None:
            kinds = (kind,) if isinstance(kind, str) else tuple(kind)
            m = np.isin(self.kind, [KINDS[k] for k in kinds])
            if name is not None:
                i = self.ids.get(name)
                m = m & (self.name_id == i) if i is not None else np.zeros(len(self), dtype=bool)
            self._masks[key] = m
        return m

    def select(self, kind, name=None):
        """(cycles, values) of the records of `kind` (and `name`), in file order."""
        m = self.mask(kind, name)
        return self.cycle[m], self.value[m]

    def names_of(self, kind, prefix=""):
        """The names that records of `kind` use, sorted."""
        used = np.unique(self.name_id[self.kind == KINDS[kind]])
        return sorted(n for n in (self.names[i] for i in used) if n.startswith(prefix))

    @property
    def last_cycle(self):
        return int(self.cycle[-1]) if len(self.cycle) else 0

    def seconds(self, cycles):
        return np.asarray(cycles, dtype=np.float64) / self.fcy_hz
