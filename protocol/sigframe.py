"""Signature-framed packets, the ground link's and the camera's framing (thesis 4.2.1).

``SIG0 SIG1 | payload (fixed length per SIG1) | CK_A CK_B | STOP``: SIG0 = 0xA5, SIG1 names the
packet, Fletcher-8 over SIG0 .. payload, STOP = 0x0A. See docs/protocol.md "Packet framing".
"""
from __future__ import annotations

from typing import Any, Iterable, Mapping, NamedTuple

from .fletcher import fletcher8, fletcher8_u2
from .layout import Layout
from .stream import StreamParser

__all__ = ["SIG0", "STOP", "OVERHEAD", "Packet", "PacketType", "PacketTable", "SignatureParser",
           "frame"]

SIG0 = 0xA5
#: The stop byte. 0x0A: not the sync byte, not 0x00/0xFF (what idle, broken or padded lines and
#: zero fields produce most), and ASCII LF, so a raw capture in a terminal or `xxd` breaks into one
#: packet per line.
STOP = 0x0A
OVERHEAD = 5  # SIG0 SIG1 CK_A CK_B STOP


class PacketType(NamedTuple):
    name: str
    signature: int        # SIG1
    layout: Layout
    doc: str = ""

    @property
    def frame_size(self) -> int:
        return self.layout.size + OVERHEAD


class Packet(NamedTuple):
    """One checked packet with its decoded fields."""

    name: str
    signature: int        # SIG1
    fields: dict[str, Any]
    payload: bytes
    offset: int           # stream offset of SIG0
    raw: bytes            # SIG0 .. STOP


class PacketTable:
    """The packets one line carries: SIG1 -> type. Encodes, decodes and makes parsers."""

    def __init__(self, name: str, types: Iterable[PacketType]) -> None:
        self.name = name
        self.types: tuple[PacketType, ...] = tuple(types)
        self.by_name = {t.name: t for t in self.types}
        self.by_signature = {t.signature: t for t in self.types}
        if len(self.by_signature) != len(self.types) or len(self.by_name) != len(self.types):
            raise ValueError(f"packet table {name}: duplicate signature or name")
        for t in self.types:
            if t.signature in (SIG0, STOP):
                raise ValueError(f"{t.name}: SIG1 0x{t.signature:02X} clashes with SIG0/STOP")

    def __add__(self, other: "PacketTable") -> "PacketTable":
        return PacketTable(f"{self.name}+{other.name}", self.types + other.types)

    def packet_type(self, name: str) -> PacketType:
        try:
            return self.by_name[name]
        except KeyError:
            raise ValueError(f"unknown {self.name} packet {name!r} "
                             f"(known: {', '.join(self.by_name)})") from None

    def encode(self, name: str, fields: Mapping[str, Any] | None = None, /, **kw: Any) -> bytes:
        """A whole packet from its fields; ``ValueError`` names a missing or out-of-range field."""
        t = self.packet_type(name)
        return frame(t.signature, t.layout.encode(fields, **kw))

    def decode(self, packet: bytes) -> Packet:
        """Check and decode exactly one whole packet; ``ValueError`` says what is wrong."""
        packet = bytes(packet)
        if len(packet) < OVERHEAD:
            raise ValueError(f"{self.name} packet of {len(packet)} bytes is shorter than {OVERHEAD}")
        if packet[0] != SIG0:
            raise ValueError(f"{self.name} packet starts with 0x{packet[0]:02X}, expected 0x{SIG0:02X}")
        t = self.by_signature.get(packet[1])
        if t is None:
            raise ValueError(f"unknown {self.name} signature A5 {packet[1]:02X}")
        if len(packet) != t.frame_size:
            raise ValueError(f"{t.name} packet is {len(packet)} bytes, expected {t.frame_size}")
        if packet[-1] != STOP:
            raise ValueError(f"{t.name} stop byte is 0x{packet[-1]:02X}, expected 0x{STOP:02X}")
        ck = fletcher8(packet[:-3])
        if ck != (packet[-3], packet[-2]):
            raise ValueError(f"{t.name} checksum {packet[-3]:02x} {packet[-2]:02x} is wrong, "
                             f"expected {ck[0]:02x} {ck[1]:02x}")
        payload = packet[2:-3]
        fields = t.layout.decode(payload)
        bad = t.layout.violation(fields)
        if bad:
            raise ValueError(bad)
        return Packet(t.name, t.signature, fields, payload, 0, packet)

    def parser(self) -> "SignatureParser":
        return SignatureParser(self)


def frame(signature: int, payload: bytes) -> bytes:
    """Frame a payload as it is (no field checks): SIG0, SIG1, payload, Fletcher-8, STOP."""
    head = bytes((SIG0, signature)) + payload
    return head + bytes(fletcher8(head)) + bytes((STOP,))


class SignatureParser(StreamParser):
    """Sans-IO parser of one line's packets: ``feed(bytes) -> list[Packet]``, ``finish()``, ``stats``.

    A candidate at each 0xA5 is checked in this order, and the first failure counts once and
    discards only the 0xA5: SIG1 unknown (``length_errors``: the signature selects the length, so
    none is known), stop byte (``stop_errors``, checked first because it is one compare and
    rejects most false syncs), Fletcher-8 (``checksum_errors``). A packet that passes all three
    but has a field outside its documented range (a wrong RESET magic, a motor command beyond
    +-1000) is counted in ``field_errors`` and dropped whole: it is a real packet, not a false
    sync, and is never acted on.
    """

    COUNTERS = ("checksum_errors", "length_errors", "stop_errors", "field_errors")

    def __init__(self, table: PacketTable) -> None:
        super().__init__()
        self.table = table
        # SIG1 -> (type, payload size, frame size, has range checks), a flat list for speed.
        self._types: list[Any] = [None] * 256
        for t in table.types:
            self._types[t.signature] = (t, t.layout.size, t.frame_size, bool(t.layout.constrained_fields))
        self._need = 2

    def _scan(self, final: bool) -> list[Packet]:
        buf = self._buf
        n = len(buf)
        counts = self._counts
        messages = self._messages
        types = self._types
        out: list[Packet] = []
        pos = 0
        skipped = 0
        need = 2
        while True:
            i = buf.find(SIG0, pos)
            if i < 0:
                skipped += n - pos
                pos = n
                break
            skipped += i - pos
            if n - i < 2:
                if final:
                    counts["truncated"] += 1
                    skipped += 1
                    pos = i + 1
                    continue
                pos = i
                break
            entry = types[buf[i + 1]]
            if entry is None:
                counts["length_errors"] += 1
                self.last_error = f"unknown signature A5 {buf[i + 1]:02X} at offset {self._base + i}"
                skipped += 1
                pos = i + 1
                continue
            t, size, fsize, checked = entry
            end = i + fsize
            if end > n:
                if final:
                    counts["truncated"] += 1
                    skipped += 1
                    pos = i + 1
                    continue
                pos, need = i, fsize
                break
            if buf[end - 1] != STOP:
                counts["stop_errors"] += 1
                self.last_error = f"{t.name} stop byte 0x{buf[end - 1]:02X} at offset {self._base + end - 1}"
                skipped += 1
                pos = i + 1
                continue
            if fletcher8_u2(buf[i:end - 3]) != buf[end - 3] | buf[end - 2] << 8:
                counts["checksum_errors"] += 1
                self.last_error = f"{t.name} checksum error at offset {self._base + i}"
                skipped += 1
                pos = i + 1
                continue
            raw = bytes(buf[i:end])
            payload = raw[2:-3]
            fields = t.layout.decode(payload)
            if checked:
                bad = t.layout.violation(fields)
                if bad:
                    counts["field_errors"] += 1
                    self.last_error = f"{bad} (offset {self._base + i})"
                    skipped += fsize
                    pos = end
                    continue
            out.append(Packet(t.name, t.signature, fields, payload, self._base + i, raw))
            messages[t.name] = messages.get(t.name, 0) + 1
            pos = end
        if out:
            counts["frames"] += len(out)
        counts["bytes_skipped"] += skipped
        if pos:
            del buf[:pos]
            self._base += pos
        self._need = need
        return out
