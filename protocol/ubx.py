"""UBX framing (u-blox protocol spec, "UBX Packet Structure"), typed encode/decode, streaming parser.

``B5 62 | class | id | length (U2, payload bytes) | payload | CK_A CK_B`` with Fletcher-8 over
class .. payload. See docs/protocol.md section "UBX".
"""
from __future__ import annotations

import struct
from typing import Any, Mapping, NamedTuple

from .fletcher import fletcher8, fletcher8_u2
from .layout import Layout
from .stream import StreamParser
from .ubx_messages import BY_KEY, BY_NAME, CLASS_ID_NAMES, UBX_MESSAGES, UbxMessage

__all__ = [
    "SYNC", "MAX_PAYLOAD", "UbxFrame", "UbxParser", "encode_frame", "encode", "decode",
    "decode_payload", "message", "layout_for", "UBX_MESSAGES",
]

SYNC = b"\xb5\x62"
#: The parser's bound on the length field: longer is "impossible" (a length error). The longest
#: message an ANTARIS 4 / u-blox 5 receiver sends in this rig is NAV-SOL (52 bytes); the longest
#: in the receivers' whole catalogue (RXM-RAW/NAV-SVINFO with 16 channels) is under 400 bytes.
MAX_PAYLOAD = 1024


class UbxFrame(NamedTuple):
    """One checked UBX frame. ``fields`` is None when no layout matches (class, id, length)."""

    msg_class: int
    msg_id: int
    payload: bytes
    name: str
    fields: dict[str, Any] | None
    offset: int   # stream offset of the B5 sync byte
    raw: bytes    # the whole frame, sync to CK_B


def message(name: str) -> UbxMessage:
    """The table entry for ``name`` (``"NAV-POSLLH"``, ``"CFG-MSG-POLL"``, ...)."""
    try:
        return BY_NAME[name]
    except KeyError:
        raise ValueError(f"unknown UBX message {name!r} (known: {', '.join(BY_NAME)})") from None


def encode_frame(msg_class: int, msg_id: int, payload: bytes = b"") -> bytes:
    """Frame a payload: sync, class, id, length, payload, Fletcher-8."""
    for label, v in (("msg_class", msg_class), ("msg_id", msg_id)):
        if not isinstance(v, int) or not 0 <= v <= 0xFF:
            raise ValueError(f"UBX {label} = {v!r} is outside 0..255")
    n = len(payload)
    if n > 0xFFFF:
        raise ValueError(f"UBX payload of {n} bytes does not fit the 16-bit length field")
    body = bytes((msg_class, msg_id, n & 0xFF, n >> 8)) + bytes(payload)
    return SYNC + body + bytes(fletcher8(body))


def encode(name: str, fields: Mapping[str, Any] | None = None, /, **kw: Any) -> bytes:
    """A whole frame of message ``name`` from its fields (reserved fields default to 0)."""
    m = message(name)
    return encode_frame(m.msg_class, m.msg_id, m.layout.encode(fields, **kw))


def decode_payload(name: str, payload: bytes) -> dict[str, Any]:
    layout = message(name).layout
    if len(payload) != layout.size:
        raise ValueError(f"{name}: payload is {len(payload)} bytes, expected {layout.size}")
    return layout.decode(payload)


def decode(frame: bytes) -> UbxFrame:
    """Check and decode exactly one whole frame; ``ValueError`` says what is wrong with it."""
    frame = bytes(frame)
    if len(frame) < 8:
        raise ValueError(f"UBX frame of {len(frame)} bytes is shorter than the 8-byte minimum")
    if frame[:2] != SYNC:
        raise ValueError(f"UBX frame starts {frame[:2].hex(' ')}, expected b5 62")
    n = frame[4] | frame[5] << 8
    if len(frame) != n + 8:
        raise ValueError(f"UBX length field says {n} payload bytes but the frame holds {len(frame) - 8}")
    ck = fletcher8(frame[2:-2])
    if ck != (frame[-2], frame[-1]):
        raise ValueError(f"UBX checksum {frame[-2]:02x} {frame[-1]:02x} is wrong, "
                         f"expected {ck[0]:02x} {ck[1]:02x}")
    return _frame(frame, 0)


def _frame(raw: bytes, offset: int) -> UbxFrame:
    cls, mid, payload = raw[2], raw[3], raw[6:-2]
    m = BY_KEY.get((cls, mid, len(payload)))
    if m is not None:
        return UbxFrame(cls, mid, payload, m.name, m.layout.decode(payload), offset, raw)
    name = CLASS_ID_NAMES.get((cls, mid)) or f"UBX-{cls:02X}-{mid:02X}"
    return UbxFrame(cls, mid, payload, name, None, offset, raw)


# The parser's table. Key: the 4 bytes after the sync (class, id, length U2) read as one
# little-endian U4, ``class | id << 8 | length << 16``; value: (class, id, name, decode). One
# struct call reads the header, one lookup finds the message.
_BY_HEADER: dict[int, tuple[int, int, str, Any]] = {
    m.msg_class | m.msg_id << 8 | m.layout.size << 16: (m.msg_class, m.msg_id, m.name, m.layout.decode)
    for m in UBX_MESSAGES}
_U4 = struct.Struct("<I").unpack_from     # the header key
_U2 = struct.Struct("<H").unpack_from     # CK_A + 256 CK_B, as fletcher8_u2 gives it
# UbxFrame(...) runs the NamedTuple's Python-level __new__; tuple.__new__ builds the same object.
_new_tuple = tuple.__new__


def layout_for(frame: UbxFrame) -> Layout | None:
    m = BY_KEY.get((frame.msg_class, frame.msg_id, len(frame.payload)))
    return m.layout if m else None


class UbxParser(StreamParser):
    """Sans-IO UBX stream parser: ``feed(bytes) -> list[UbxFrame]``, ``finish()``, ``stats``.

    Counters: ``checksum_errors``; ``length_errors`` (length field > ``max_payload``);
    ``truncated`` (a frame cut off by ``finish()``); ``undecoded`` (valid frames with no layout,
    still delivered with ``fields = None``).
    """

    COUNTERS = ("checksum_errors", "length_errors", "undecoded")

    def __init__(self, max_payload: int = MAX_PAYLOAD) -> None:
        super().__init__()
        if not 0 <= max_payload <= 0xFFFF:
            raise ValueError(f"max_payload = {max_payload} is outside 0..65535")
        self.max_payload = max_payload
        self._need = 2

    def _scan(self, final: bool) -> list[UbxFrame]:
        # One pass over the buffer, for one byte from the UART ISR as for 4 KiB from a port: the
        # sync pair by bytes.find; each candidate checked in section 3's order (length bound,
        # complete, Fletcher-8), the first failure discarding its first byte only. Fed byte by
        # byte, three scans run per frame (at 2, 8 and 8 + length bytes): only the last, which
        # checks a checksum, copies the buffer to bytes (``data``), from which a frame's ``raw``
        # and ``payload`` are sliced in one copy each; the counters are touched only when they
        # change.
        buf = self._buf
        n = len(buf)
        data = None
        out: list[UbxFrame] = []
        pos = skipped = 0
        need = 2
        while True:
            i = buf.find(SYNC, pos)
            if i < 0:
                # A trailing B5 may be the first half of a sync: keep it for the next feed.
                keep = 1 if (not final and n > pos and buf[-1] == 0xB5) else 0
                skipped += n - keep - pos
                pos = n - keep
                break
            skipped += i - pos
            if n - i < 8:                      # not even a header and a checksum yet
                if final:
                    self._counts["truncated"] += 1
                    skipped += 1
                    pos = i + 1
                    continue
                pos, need = i, 8
                break
            header = _U4(buf, i + 2)[0]          # class | id << 8 | length << 16
            length = header >> 16
            if length > self.max_payload:
                self._counts["length_errors"] += 1
                self.last_error = (f"UBX length {length} at offset {self._base + i} "
                                   f"exceeds {self.max_payload}")
                skipped += 1
                pos = i + 1
                continue
            end = i + 8 + length
            if end > n:
                if final:
                    self._counts["truncated"] += 1
                    skipped += 1
                    pos = i + 1
                    continue
                pos, need = i, 8 + length
                break
            if data is None:
                data = bytes(buf)
            tail = end - 2                     # CK_A CK_B
            if fletcher8_u2(data[i + 2:tail]) != _U2(data, tail)[0]:
                self._counts["checksum_errors"] += 1
                self.last_error = f"UBX checksum error at offset {self._base + i}"
                skipped += 1
                pos = i + 1
                continue
            raw = data[i:end]
            payload = data[i + 6:tail]
            known = _BY_HEADER.get(header)
            if known is not None:
                cls, mid, name, decode = known
                fields = decode(payload)
            else:
                self._counts["undecoded"] += 1
                cls, mid = header & 0xFF, header >> 8 & 0xFF
                name = CLASS_ID_NAMES.get((cls, mid)) or f"UBX-{cls:02X}-{mid:02X}"
                fields = None
            out.append(_new_tuple(UbxFrame, (cls, mid, payload, name, fields, self._base + i, raw)))
            try:
                self._messages[name] += 1
            except KeyError:
                self._messages[name] = 1
            pos = end
        if out:
            self._counts["frames"] += len(out)
        if skipped:
            self._counts["bytes_skipped"] += skipped
        if pos:
            del buf[:pos]
            self._base += pos
        self._need = need
        return out
