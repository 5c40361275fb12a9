"""Payloads by field name, from protocol's layouts (data), the way the C uses a packed struct.

    pack_imu = payload_packer(IMU.layout)
    payload = pack_imu(seq=3, status=0x08, tick=4, ...)        # every field, by name

    Posllh = payload_unpacker(ubx.message("NAV-POSLLH").layout, "iTOW", "lat", "lon")
    p = Posllh(payload)                                         # p.iTOW, p.lat, p.lon

Packing does no range check (the C sends whatever its variables hold; the receiver's parser
judges the values). A missing or unknown field name is a TypeError when the packer is called,
as a misspelt struct member is a compile error in C. Unpacking reads only the named fields, each
at its offset in the layout (a C struct member read), into a named tuple.
"""
from __future__ import annotations

import struct
from collections import namedtuple

from protocol.layout import WIRE_TYPES


def _single_valued(layout):
    if any(f.count != 1 for f in layout.fields):
        raise ValueError(f"{layout.name}: array fields are not supported here")
    for f in layout.fields:
        if not f.name.isidentifier():
            raise ValueError(f"{layout.name}: field name {f.name!r} is not an identifier")


def payload_packer(layout):
    """`pack(**fields) -> bytes`: every field of `layout` by keyword, packed little-endian."""
    _single_valued(layout)
    names = [f.name for f in layout.fields]
    codec = struct.Struct("<" + "".join(WIRE_TYPES[f.type][0] for f in layout.fields))
    args = ", ".join(names)
    namespace = {"_pack": codec.pack}
    # A function with the layout's names as its keyword-only parameters: Python itself refuses a
    # missing or unknown field, and the call costs no dict of keywords.
    exec(f"def pack_{layout.name.replace('-', '_')}(*, {args}):\n    return _pack({args})\n", namespace)
    fn = namespace[f"pack_{layout.name.replace('-', '_')}"]
    fn.size = codec.size
    return fn


def payload_unpacker(layout, *names: str):
    """`unpack(payload, offset=0) -> named tuple` of the fields `names` of `layout`."""
    _single_valued(layout)
    if not names:
        names = tuple(f.name for f in layout.fields)
    offsets = {}
    at = 0
    for f in layout.fields:
        offsets[f.name] = (at, f)
        at += f.size
    wanted = sorted(names, key=lambda n: offsets[n][0] if n in offsets else -1)
    unknown = [n for n in names if n not in offsets]
    if unknown:
        raise ValueError(f"{layout.name}: no field {unknown[0]!r} (fields: {', '.join(offsets)})")
    fmt, pos = "<", 0
    for n in wanted:
        off, f = offsets[n]
        if off > pos:
            fmt += f"{off - pos}x"
        fmt += WIRE_TYPES[f.type][0]
        pos = off + f.size
    codec = struct.Struct(fmt)
    record = namedtuple(layout.name.replace("-", "_"), wanted)
    make = record._make
    unpack_from = codec.unpack_from

    def unpack(payload, offset=0):
        return make(unpack_from(payload, offset))
    unpack.record = record
    return unpack
