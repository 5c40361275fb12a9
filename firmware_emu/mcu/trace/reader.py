"""Read a binary trace back: records in cycle order, names resolved; and its text form.

The reader checks what the writer guarantees (tracer.py) and raises one TraceFormatError, naming
the byte offset, for a file that breaks it: a short header or bad magic, a trailing partial
record or name, an unknown kind, a non-zero pad byte, a name id used before its DEF or defined
twice, a name that is not UTF-8, a record stamped before the one in front of it. A truncated or
corrupt file is therefore refused rather than read as a shorter or different run. (A changed
value byte in an otherwise well-formed record cannot be seen: the format has no checksum.)
"""
import struct
from typing import NamedTuple

from .tracer import KINDS, MAGIC, RECORD

KIND_NAMES = {v: k for k, v in KINDS.items()}
HEADER_BYTES = len(MAGIC) + 4
# RECORD with its pad byte exposed, so a corrupt pad is seen rather than skipped
_CHECKED = struct.Struct("<QBBHI")
assert _CHECKED.size == RECORD.size


class TraceFormatError(ValueError):
    """The file is not a complete, well-formed MCU trace."""


class TraceRecord(NamedTuple):
    cycle: int
    kind: str
    name: str
    value: int


def read_header(path):
    with open(path, "rb") as f:
        head = f.read(HEADER_BYTES)
    if head[:len(MAGIC)] != MAGIC:
        raise TraceFormatError(f"{path}: not an MCU trace (bad magic)")
    if len(head) < HEADER_BYTES:
        raise TraceFormatError(f"{path}: truncated header ({len(head)} of {HEADER_BYTES} bytes)")
    fcy = struct.unpack("<I", head[len(MAGIC):])[0]
    if fcy == 0:
        raise TraceFormatError(f"{path}: header gives Fcy = 0 Hz")
    return {"fcy_hz": fcy}


def read_trace(path, chunk_records=4096):
    """Yield TraceRecord in file order (= cycle order), reading in bounded chunks; raise
    TraceFormatError where the file stops being a well-formed trace."""
    read_header(path)
    names = {}
    size = RECORD.size
    last_cycle = 0
    with open(path, "rb") as f:
        f.seek(HEADER_BYTES)
        base = HEADER_BYTES          # file offset of buf[0]
        buf = b""
        while True:
            chunk = f.read(size * chunk_records)
            if not chunk:
                break
            buf += chunk
            pos = 0
            n = len(buf)
            while pos + size <= n:
                cycle, kind, pad, i, value = _CHECKED.unpack_from(buf, pos)
                where = base + pos
                if pad:
                    raise TraceFormatError(f"{path}: corrupt record at byte {where} (pad byte {pad:#04x}, not 0)")
                if kind == 0:
                    padded = value + (-value % 16)
                    if pos + size + padded > n:
                        break   # the name continues in the next chunk
                    if cycle != 0 or i == 0:
                        raise TraceFormatError(f"{path}: corrupt name definition at byte {where} "
                                               f"(cycle {cycle}, id {i})")
                    if i in names:
                        raise TraceFormatError(f"{path}: name id {i} defined twice (second at byte {where})")
                    raw = buf[pos + size: pos + size + value]
                    if buf[pos + size + value: pos + size + padded].strip(b"\0"):
                        raise TraceFormatError(f"{path}: corrupt name padding after byte {where}")
                    try:
                        names[i] = raw.decode()
                    except UnicodeDecodeError:
                        raise TraceFormatError(f"{path}: name id {i} at byte {where} is not UTF-8") from None
                    pos += size + padded
                    continue
                kname = KIND_NAMES.get(kind)
                if kname is None:
                    raise TraceFormatError(f"{path}: unknown record kind {kind} at byte {where}")
                name = names.get(i)
                if name is None:
                    raise TraceFormatError(f"{path}: record at byte {where} uses name id {i}, "
                                           f"which no DEF record before it defines")
                if cycle < last_cycle:
                    raise TraceFormatError(f"{path}: record at byte {where} is stamped cycle {cycle}, "
                                           f"before the previous record's {last_cycle}")
                last_cycle = cycle
                pos += size
                yield TraceRecord(cycle, kname, name, value)
            buf = buf[pos:]
            base += pos
    if buf:
        what = "name definition" if len(buf) >= size and buf[8] == 0 else "record"
        raise TraceFormatError(f"{path}: truncated: a partial {what} of {len(buf)} bytes at byte {base} "
                               f"(the file ends mid-record; was the run stopped before stop_trace()?)")


def trace_text(path):
    """One line per record: `cycle KIND name value` (the golden-file format)."""
    for r in read_trace(path):
        yield f"{r.cycle} {r.kind} {r.name} {r.value}"
