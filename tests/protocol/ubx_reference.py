"""FROZEN REFERENCE: the UBX stream parser as it was before the speed-up (main at bfd6582).

Do not edit or "improve" this file. It is the oracle of tests/protocol/test_ubx_differential.py:
the optimised ``protocol.ubx.UbxParser`` must give the same frames, the same ``stats``, the same
``last_error`` and the same ``pending`` after every ``feed()`` and ``finish()`` as this copy, for
any byte stream and any chunking. It is today's code with its dependencies folded in, so that a
change to the production code cannot change the oracle with it:

- ``StreamParser`` (protocol/stream.py at bfd6582): buffering, the one-byte fast path, stats;
- ``UbxParser._scan`` (protocol/ubx.py at bfd6582): ``bytearray.find`` for the sync pair,
  Fletcher-8 as ``sum`` and ``sum(accumulate(...))``, decode through the layout;
- ``Layout.decode`` (protocol/layout.py at bfd6582): ``struct`` then ``dict(zip(...))``, rebuilt
  here from the fields' wire types rather than called, for the same reason.

Only data is shared with production: the message table (``protocol.ubx_messages``) and the
frame type (``protocol.ubx.UbxFrame``), so that frames compare equal type for type.
"""
from __future__ import annotations

import struct
from itertools import accumulate
from typing import Any

from protocol.layout import WIRE_TYPES, Layout
from protocol.ubx import UbxFrame
from protocol.ubx_messages import BY_KEY, CLASS_ID_NAMES

__all__ = ["ReferenceStreamParser", "ReferenceUbxParser", "MAX_PAYLOAD", "SYNC"]

SYNC = b"\xb5\x62"
MAX_PAYLOAD = 1024     # the length bound at bfd6582


_STRUCTS: dict[str, struct.Struct] = {}     # layout name -> its struct, built on first use


def _reference_decode(layout: Layout, payload: bytes) -> dict[str, Any]:
    # layout.py's Layout.decode at bfd6582, with its struct rebuilt from the field list.
    fields = layout.fields
    s = _STRUCTS.get(layout.name)
    if s is None:
        s = _STRUCTS[layout.name] = struct.Struct("<" + "".join(
            (str(f.count) if f.count > 1 else "") + WIRE_TYPES[f.type][0] for f in fields))
    values = s.unpack(payload)
    if not any(f.count > 1 for f in fields):
        return dict(zip(layout.names, values))
    out: dict[str, Any] = {}
    i = 0
    for f in fields:
        if f.count > 1:
            out[f.name] = values[i:i + f.count]
            i += f.count
        else:
            out[f.name] = values[i]
            i += 1
    return out


class ReferenceStreamParser:
    """protocol/stream.py's StreamParser at bfd6582."""

    COUNTERS: tuple[str, ...] = ("checksum_errors", "length_errors")

    def __init__(self) -> None:
        self._buf = bytearray()
        self._need = 1
        self._base = 0
        self._counts: dict[str, int] = dict.fromkeys(
            ("frames", *self.COUNTERS, "truncated", "bytes_in", "bytes_skipped"), 0)
        self._messages: dict[str, int] = {}
        self.last_error: str | None = None

    def feed(self, data: bytes | bytearray | memoryview) -> list:
        buf = self._buf
        buf += data
        self._counts["bytes_in"] += len(data)
        if len(buf) < self._need:
            return []
        return self._scan(False)

    def finish(self) -> list:
        out = self._scan(True)
        if self._buf:
            self._counts["bytes_skipped"] += len(self._buf)
            self._base += len(self._buf)
            self._buf.clear()
        self._need = 1
        return out

    @property
    def stats(self) -> dict[str, Any]:
        out: dict[str, Any] = dict(self._counts)
        out["pending"] = len(self._buf)
        out["messages"] = dict(self._messages)
        return out

    def _scan(self, final: bool) -> list:  # pragma: no cover - abstract
        raise NotImplementedError


class ReferenceUbxParser(ReferenceStreamParser):
    """protocol/ubx.py's UbxParser at bfd6582."""

    COUNTERS = ("checksum_errors", "length_errors", "undecoded")

    def __init__(self, max_payload: int = MAX_PAYLOAD) -> None:
        super().__init__()
        if not 0 <= max_payload <= 0xFFFF:
            raise ValueError(f"max_payload = {max_payload} is outside 0..65535")
        self.max_payload = max_payload
        self._need = 2

    def _scan(self, final: bool) -> list[UbxFrame]:
        buf = self._buf
        n = len(buf)
        counts = self._counts
        messages = self._messages
        out: list[UbxFrame] = []
        pos = 0
        skipped = 0
        need = 2
        max_payload = self.max_payload
        while True:
            i = buf.find(SYNC, pos)
            if i < 0:
                keep = 1 if (not final and n > pos and buf[-1] == 0xB5) else 0
                skipped += n - keep - pos
                pos = n - keep
                break
            skipped += i - pos
            if n - i < 8:
                if final:
                    counts["truncated"] += 1
                    skipped += 1
                    pos = i + 1
                    continue
                pos, need = i, 8
                break
            length = buf[i + 4] | buf[i + 5] << 8
            if length > max_payload:
                counts["length_errors"] += 1
                self.last_error = f"UBX length {length} at offset {self._base + i} exceeds {max_payload}"
                skipped += 1
                pos = i + 1
                continue
            end = i + 8 + length
            if end > n:
                if final:
                    counts["truncated"] += 1
                    skipped += 1
                    pos = i + 1
                    continue
                pos, need = i, 8 + length
                break
            body = buf[i + 2:end - 2]
            if (sum(body) & 0xFF) != buf[end - 2] or (sum(accumulate(body)) & 0xFF) != buf[end - 1]:
                counts["checksum_errors"] += 1
                self.last_error = f"UBX checksum error at offset {self._base + i}"
                skipped += 1
                pos = i + 1
                continue
            raw = bytes(buf[i:end])
            payload = raw[6:-2]
            cls, mid = raw[2], raw[3]
            m = BY_KEY.get((cls, mid, length))
            if m is not None:
                frame = UbxFrame(cls, mid, payload, m.name, _reference_decode(m.layout, payload),
                                 self._base + i, raw)
            else:
                counts["undecoded"] += 1
                name = CLASS_ID_NAMES.get((cls, mid)) or f"UBX-{cls:02X}-{mid:02X}"
                frame = UbxFrame(cls, mid, payload, name, None, self._base + i, raw)
            out.append(frame)
            messages[frame.name] = messages.get(frame.name, 0) + 1
            pos = end
        if out:
            counts["frames"] += len(out)
        counts["bytes_skipped"] += skipped
        if pos:
            del buf[:pos]
            self._base += pos
        self._need = need
        return out
