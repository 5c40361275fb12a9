"""Drivers for the differential tests: the firmware's two receivers, protocol/'s parsers and
pyubx2's reader, each run over a byte stream and reduced to what it accepted, as
[(stream offset of the first sync byte, the frame's bytes)]."""
from __future__ import annotations

import io

from pyubx2 import ERR_IGNORE, PARSE_NONE, UBX_PROTOCOL, UBXReader, calc_checksum

from firmware_emu.firmware.command_receiver import CommandReceiver
from firmware_emu.firmware.ubx_receiver import UbxReceiver
from protocol import ubx
from protocol.link import LinkParser


def _firmware(stream, rx, base, frame_bytes):
    out, hunting = [], []
    for i, b in enumerate(stream):
        hunting.append(rx.hunting)
        rx.byte(b)
        if rx.ready:
            rx.ready = False
            raw = frame_bytes(rx)
            out.append((base + i + 1 - len(raw), raw))
    return out, hunting


def firmware_ubx(stream: bytes, receiver: UbxReceiver | None = None, base: int = 0):
    """(accepted, hunting): the frames the firmware's receiver accepted, and per byte whether
    it was hunting for a sync just before that byte. `base` is the stream offset of stream[0]
    (a receiver fed in steps)."""
    return _firmware(stream, receiver or UbxReceiver(), base, UbxReceiver.frame_bytes)


def firmware_uplink(stream: bytes, receiver: CommandReceiver | None = None, base: int = 0):
    """The same for the firmware's command receiver."""
    return _firmware(stream, receiver or CommandReceiver(), base, CommandReceiver.packet_bytes)


def _chunked(parser, stream, cuts, finish):
    out, prev = [], 0
    for c in sorted(set(c for c in cuts if 0 < c < len(stream))) + [len(stream)]:
        out += parser.feed(stream[prev:c])
        prev = c
    if finish:
        out += parser.finish()
    return [(f.offset, f.raw) for f in out]


def protocol_ubx(stream: bytes, cuts=(), finish=True, parser=None):
    return _chunked(parser or ubx.UbxParser(), stream, cuts, finish)


def protocol_uplink(stream: bytes, cuts=(), finish=True, parser=None):
    return _chunked(parser or LinkParser("up"), stream, cuts, finish)


def pyubx2_ubx(stream: bytes):
    """The frames pyubx2's reader returns whose checksum pyubx2 validates (its framing, its
    Fletcher; PARSE_NONE so that a payload no message table knows is still a frame)."""
    f = io.BytesIO(stream)
    reader = UBXReader(f, protfilter=UBX_PROTOCOL, quitonerror=ERR_IGNORE, parsing=PARSE_NONE,
                       validate=0)
    out = []
    while True:
        raw, _ = reader.read()
        if raw is None:
            break
        if calc_checksum(raw[2:-2]) == raw[-2:]:
            out.append((f.tell() - len(raw), raw))
    return out


def checksum_ok_ubx(raw: bytes) -> bool:
    a = b = 0
    for x in raw[2:-2]:
        a = (a + x) & 0xFF
        b = (b + a) & 0xFF
    return raw[:2] == b"\xb5\x62" and len(raw) == 8 + (raw[4] | raw[5] << 8) and (a, b) == (raw[-2], raw[-1])
