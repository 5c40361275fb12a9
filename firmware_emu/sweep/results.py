"""The results table: DIR/results.csv and DIR/results.parquet, one row per finished (point, seed),
sorted by point then seed.

Columns, in order: `point` (the point's index in the grid or sample), one per axis named as
its key, one per linked key, `seed`, `status` ("ok" or "error"), `error` (the one-line
message, "" when ok), the metrics (metrics.py), `held` (the spec's criteria; empty for an
error row), then `wall_s` and `realtime_factor`. Only those last two depend on the machine and
the engine: the rest is the same, column for column, for the same spec however it was flown.

CSV: floats as Python's repr (round-trips exactly; "nan" where a figure does not exist), empty
for none, booleans as true/false. Parquet (pyarrow): typed columns (float64, int64, bool,
string), nulls for none.
"""
from __future__ import annotations

import csv
import io
import math
import os
import pathlib

from .metrics import INTEGER_METRICS, NUMERIC_METRICS, held
from .spec import SweepSpec

__all__ = ["columns", "table_rows", "write_csv", "write_table_csv", "write_parquet", "write_results", "WALL_COLUMNS",
           "CSV_FILE", "PARQUET_FILE", "read_csv"]

WALL_COLUMNS = ("wall_s", "realtime_factor")
CSV_FILE = "results.csv"
PARQUET_FILE = "results.parquet"


def columns(spec: SweepSpec) -> list[str]:
    return (["point"] + [a.key for a in spec.axes] + [k.key for k in spec.links]
            + ["seed", "status", "error"] + list(NUMERIC_METRICS) + ["held"] + list(WALL_COLUMNS))


def table_rows(spec: SweepSpec, flights, rows_by_key: dict) -> list[dict]:
    """The finished flights' rows, in the flights' order (point, seed), as column -> value."""
    out = []
    for f in flights:
        r = rows_by_key.get(f.key)
        if r is None:
            continue
        row = {"point": f.point.index, **f.point.values, "seed": f.seed, "status": r["status"],
               "error": r["error"]}
        m = r["metrics"]
        for name in NUMERIC_METRICS:
            row[name] = None if m is None else m[name]
        row["held"] = None if m is None else held(m, spec.criteria)
        row["wall_s"] = r["wall_s"]
        row["realtime_factor"] = r["realtime_factor"]
        out.append(row)
    return out


def _csv_value(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else repr(v)
    return str(v)


def write_csv(path, spec: SweepSpec, rows: list[dict]) -> None:
    write_table_csv(path, columns(spec), rows)


def write_table_csv(path, cols: list[str], rows: list[dict]) -> None:
    """`rows` (column -> value) as CSV in the table's formats, written whole (a temporary file
    renamed)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for r in rows:
        w.writerow([_csv_value(r[c]) for c in cols])
    _replace(path, buf.getvalue().encode("utf-8"))


def read_csv(path) -> tuple[list[str], list[list[str]]]:
    """The header and the rows as text (what the tests compare)."""
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def _arrow_type(spec: SweepSpec, col: str):
    import pyarrow as pa
    axes = {a.key: a for a in spec.axes}
    links = {k.key: k for k in spec.links}
    if col in links:
        link = links[col]
        a = axes[link.axis]
        if link.scale != 1.0 or link.offset != 0.0:
            return pa.float64()
        col = link.axis
    if col in axes:
        a = axes[col]
        return {"string": pa.string(), "bool": pa.bool_()}.get(
            a.kind, pa.float64() if a.is_float else pa.int64())
    if col in ("point", "seed") or col in INTEGER_METRICS:
        return pa.int64()
    if col in ("status", "error"):
        return pa.string()
    if col == "held":
        return pa.bool_()
    return pa.float64()


def write_parquet(path, spec: SweepSpec, rows: list[dict]) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq
    cols = columns(spec)
    schema = pa.schema([(c, _arrow_type(spec, c)) for c in cols])
    data = {c: [r[c] for r in rows] for c in cols}
    for c in cols:                  # an int-typed axis given floats that are whole (1.0): as int
        if pa.types.is_int64(schema.field(c).type):
            data[c] = [None if v is None else int(v) for v in data[c]]
    table = pa.table(data, schema=schema)
    tmp = pathlib.Path(str(path) + ".tmp")
    pq.write_table(table, tmp)
    os.replace(tmp, path)


def write_results(out_dir, spec: SweepSpec, rows: list[dict]) -> list[str]:
    out = pathlib.Path(out_dir)
    write_csv(out / CSV_FILE, spec, rows)
    write_parquet(out / PARQUET_FILE, spec, rows)
    return [CSV_FILE, PARQUET_FILE]


def _replace(path, data: bytes) -> None:
    tmp = pathlib.Path(str(path) + ".tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)
