"""The ground station's binary flight log: a file header, then CRC-checked records.

File:   ``"ASHLOG" | version (U2) = 1``                                          (8 bytes)
Record: ``SYNC E7 4C | length N (U2) | stream (U1) | t_us (U8) | N raw bytes | CRC-32 (U4)``
CRC-32 (crcmod ``crc-32``: the zlib/Ethernet CRC) over SYNC .. raw; all integers little-endian.

The writer flushes after every record, so a crash loses at most the record being written. The
reader returns every intact record of a log cut off anywhere or damaged in the middle: a record
that fails its CRC discards one byte and the scan resumes at the next SYNC. Byte-level
specification: docs/protocol.md "Flight log".
"""
from __future__ import annotations

import io
import os
import struct
from typing import Any, BinaryIO, Iterator, NamedTuple

import crcmod.predefined

from .control_record import decode_control, encode_control
from .stream import StreamParser

__all__ = [
    "MAGIC", "VERSION", "FILE_HEADER", "SYNC", "STREAMS", "STREAM_IDS", "MAX_DATA", "LogRecord",
    "LogWriter", "LogParser", "LogReader", "read_log", "crc32", "encode_record",
]

MAGIC = b"ASHLOG"
VERSION = 1
FILE_HEADER = MAGIC + struct.pack("<H", VERSION)
#: Record sync. Neither byte is 0xA5/0xB5/0x62 (the radio and UBX syncs that fill the raw data)
#: nor 0x00/0xFF (zero fields, erased or unwritten storage).
SYNC = b"\xe7\x4c"
_HEAD = struct.Struct("<2sHBQ")   # sync, length, stream, t_us
HEAD_SIZE = _HEAD.size            # 13
CRC_SIZE = 4
#: Longest raw data per record. The length field could say 65535; a bound keeps a false SYNC in
#: damaged data from making a live reader wait for 64 KiB before it resynchronises.
MAX_DATA = 16384
STREAMS = {1: "radio-down", 2: "radio-up", 3: "camera", 4: "control", 5: "note"}
STREAM_IDS = {name: sid for sid, name in STREAMS.items()}
_U4 = struct.Struct("<I")

crc32 = crcmod.predefined.mkCrcFun("crc-32")


class LogRecord(NamedTuple):
    stream_id: int
    t_us: int
    data: bytes
    offset: int         # file offset of the record's SYNC

    @property
    def stream(self) -> str:
        return STREAMS.get(self.stream_id, f"stream-{self.stream_id}")

    @property
    def size(self) -> int:
        return HEAD_SIZE + len(self.data) + CRC_SIZE

    @property
    def raw(self) -> bytes:
        """The record's bytes as they are in the file (rebuilt: identical, the CRC matched)."""
        return encode_record(self.stream_id, self.t_us, self.data)


def _stream_id(stream: int | str) -> int:
    if isinstance(stream, str):
        try:
            return STREAM_IDS[stream]
        except KeyError:
            raise ValueError(f"stream {stream!r}: expected one of {', '.join(STREAM_IDS)} "
                             f"or an id 1..255") from None
    if isinstance(stream, bool) or not isinstance(stream, int) or not 1 <= stream <= 255:
        raise ValueError(f"stream id {stream!r} is outside 1..255")
    return stream


def encode_record(stream: int | str, t_us: int, data: bytes) -> bytes:
    """One record's bytes; ``data`` holds at most ``MAX_DATA`` bytes."""
    sid = _stream_id(stream)
    if isinstance(t_us, bool) or not isinstance(t_us, int) or not 0 <= t_us <= 0xFFFF_FFFF_FFFF_FFFF:
        raise ValueError(f"record t_us = {t_us!r} is outside 0..2**64-1")
    data = bytes(data)
    if len(data) > MAX_DATA:
        raise ValueError(f"record data of {len(data)} bytes exceeds {MAX_DATA}")
    head = _HEAD.pack(SYNC, len(data), sid, t_us) + data
    return head + _U4.pack(crc32(head))


class LogWriter:
    """Append records to a log file; flushes after each so a crash loses at most one record.

    ``LogWriter(path)`` creates the file with its header, or appends to an existing log after
    checking its header. ``LogWriter(fileobj)`` writes the header if the object is at offset 0.
    ``fsync=True`` also survives power loss, at the cost of a disk sync per record.
    """

    def __init__(self, target: str | os.PathLike | BinaryIO, *, fsync: bool = False) -> None:
        self._fsync = fsync
        if isinstance(target, (str, os.PathLike)):
            path = os.fspath(target)
            size = os.path.getsize(path) if os.path.exists(path) else 0
            if size:
                with open(path, "rb") as f:
                    head = f.read(len(FILE_HEADER))
                if head != FILE_HEADER:
                    raise ValueError(f"{path}: not a version-{VERSION} flight log "
                                     f"(header {head.hex(' ')}); refusing to append")
            self._file: BinaryIO = open(path, "ab")
            self._owned = True
            if not size:
                self._put(FILE_HEADER)
        else:
            self._file = target
            self._owned = False
            try:
                at_start = target.tell() == 0
            except (OSError, AttributeError, io.UnsupportedOperation):
                at_start = True
            if at_start:
                self._put(FILE_HEADER)

    def _put(self, data: bytes) -> None:
        self._file.write(data)
        self._file.flush()
        if self._fsync:
            os.fsync(self._file.fileno())

    def write(self, stream: int | str, t_us: int, data: bytes) -> None:
        """Log raw bytes; more than ``MAX_DATA`` bytes become several records with the same time."""
        data = bytes(data)
        if not data:
            self._put(encode_record(stream, t_us, b""))
        for start in range(0, len(data), MAX_DATA):
            self._put(encode_record(stream, t_us, data[start:start + MAX_DATA]))

    def note(self, t_us: int, text: str) -> None:
        """A UTF-8 note (stream 5): operator actions, configuration, events."""
        if not isinstance(text, str):
            raise ValueError(f"note text must be a str, got {type(text).__name__}")
        data = text.encode("utf-8")
        if len(data) > MAX_DATA:
            raise ValueError(f"note of {len(data)} UTF-8 bytes exceeds {MAX_DATA} (one record)")
        self.write(5, t_us, data)

    def control(self, t_us: int, fields: dict[str, Any] | None = None, /, **kw: Any) -> None:
        """A controller-state record (stream 4), fields as ``protocol.control_record.CONTROL``."""
        self.write(4, t_us, encode_control(fields, **kw))

    def close(self) -> None:
        if self._owned and not self._file.closed:
            self._file.close()

    def __enter__(self) -> "LogWriter":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class LogParser(StreamParser):
    """Sans-IO log reader core: ``feed(bytes) -> list[LogRecord]``, ``finish()``, ``stats``.

    Extra stats: ``header`` ("ok", "bad", "unsupported-version", "truncated" when the stream
    ends inside it, "missing" until 8 bytes arrived), ``version``, ``header_bytes``, ``gaps``
    (every ``(offset, length)`` byte range after the header that lies in no record: damage in
    the middle as soon as the record after it arrives, the tail after ``finish()``), and
    ``tail_bytes`` after ``finish()``: the bytes after the last good record (a record cut off by
    a crash, or damage at the end).
    Invariant: ``bytes_in == header_bytes + bytes in records + bytes_skipped + pending``.
    """

    COUNTERS = ("checksum_errors", "length_errors")

    def __init__(self) -> None:
        super().__init__()
        self._need = len(FILE_HEADER)
        self._header = "missing"
        self._version: int | None = None
        self._header_bytes = 0
        self._last_end = 0       # stream offset just after the last good record (or header)
        self._tail: int | None = None
        self._gaps: list[tuple[int, int]] = []

    @property
    def stats(self) -> dict[str, Any]:
        out = super().stats
        out.update(header=self._header, version=self._version, header_bytes=self._header_bytes,
                   gaps=list(self._gaps), tail_bytes=self._tail)
        return out

    def finish(self) -> list[LogRecord]:
        out = super().finish()
        self._tail = self._base - self._last_end
        if self._tail:
            self._gaps.append((self._last_end, self._tail))
        return out

    def _scan(self, final: bool) -> list[LogRecord]:
        buf = self._buf
        pos = 0
        if self._header == "missing" and buf:
            if len(buf) < len(FILE_HEADER) and not final:
                self._need = len(FILE_HEADER)
                return []
            if len(buf) < len(FILE_HEADER) and FILE_HEADER.startswith(buf):
                # final, and the file ends inside its own header
                self._header = "truncated"
                pos = self._header_bytes = self._last_end = len(buf)
            elif buf[:len(MAGIC)] == MAGIC and len(buf) >= len(FILE_HEADER):
                self._version = buf[6] | buf[7] << 8
                self._header = "ok" if self._version == VERSION else "unsupported-version"
                if self._version != VERSION:
                    self.last_error = f"log version {self._version}, this reader knows {VERSION}"
                pos = self._header_bytes = len(FILE_HEADER)
                self._last_end = pos
            else:
                self._header = "bad"
                self.last_error = f"no log header (file starts {bytes(buf[:8]).hex(' ')})"
        n = len(buf)
        counts = self._counts
        messages = self._messages
        out: list[LogRecord] = []
        skipped = 0
        need = 2
        minimum = HEAD_SIZE + CRC_SIZE
        while True:
            i = buf.find(SYNC, pos)
            if i < 0:
                keep = 1 if (not final and n > pos and buf[-1] == SYNC[0]) else 0
                skipped += n - keep - pos
                pos = n - keep
                break
            skipped += i - pos
            if n - i < minimum:
                if final:
                    counts["truncated"] += 1
                    skipped += 1
                    pos = i + 1
                    continue
                pos, need = i, minimum
                break
            length = buf[i + 2] | buf[i + 3] << 8
            if length > MAX_DATA:
                counts["length_errors"] += 1
                self.last_error = f"record length {length} at offset {self._base + i} exceeds {MAX_DATA}"
                skipped += 1
                pos = i + 1
                continue
            end = i + minimum + length
            if end > n:
                if final:
                    counts["truncated"] += 1
                    skipped += 1
                    pos = i + 1
                    continue
                pos, need = i, minimum + length
                break
            if crc32(buf[i:end - 4]) != _U4.unpack_from(buf, end - 4)[0]:
                counts["checksum_errors"] += 1
                self.last_error = f"record CRC error at offset {self._base + i}"
                skipped += 1
                pos = i + 1
                continue
            _, _, sid, t_us = _HEAD.unpack_from(buf, i)
            at = self._base + i
            if at > self._last_end:          # bytes between the last record and this one
                self._gaps.append((self._last_end, at - self._last_end))
            rec = LogRecord(sid, t_us, bytes(buf[i + HEAD_SIZE:end - 4]), at)
            out.append(rec)
            name = rec.stream
            messages[name] = messages.get(name, 0) + 1
            pos = end
            self._last_end = self._base + end
        if out:
            counts["frames"] += len(out)
        counts["bytes_skipped"] += skipped
        if pos:
            del buf[:pos]
            self._base += pos
        self._need = need
        return out


class LogReader:
    """Iterate over the intact records of a log file (or bytes); then read ``report``.

    ``report`` (after iteration): the parser's stats, among them ``gaps``, a list of
    ``(offset, length)`` byte ranges that belong to no record (damage in the middle, or the
    cut-off tail), and ``tail_bytes``.
    """

    CHUNK = 1 << 16

    def __init__(self, source: str | os.PathLike | bytes | bytearray | BinaryIO) -> None:
        self._source = source
        self.report: dict[str, Any] | None = None

    def _chunks(self) -> Iterator[bytes]:
        src = self._source
        if isinstance(src, (bytes, bytearray, memoryview)):
            yield bytes(src)
            return
        if isinstance(src, (str, os.PathLike)):
            with open(src, "rb") as f:
                yield from iter(lambda: f.read(self.CHUNK), b"")
            return
        yield from iter(lambda: src.read(self.CHUNK), b"")

    def __iter__(self) -> Iterator[LogRecord]:
        parser = LogParser()
        for chunk in self._chunks():
            yield from parser.feed(chunk)
        yield from parser.finish()
        self.report = parser.stats


def read_log(source: str | os.PathLike | bytes | BinaryIO) -> tuple[list[LogRecord], dict[str, Any]]:
    """All intact records and the reader's report (see :class:`LogReader`)."""
    reader = LogReader(source)
    records = list(reader)
    assert reader.report is not None
    return records, reader.report


def decode_record(record: LogRecord) -> dict[str, Any] | str | None:
    """The decoded content of a control (dict) or note (str) record, else None (raw bytes)."""
    if record.stream_id == 4:
        return decode_control(record.data)
    if record.stream_id == 5:
        return record.data.decode("utf-8", errors="replace")
    return None
