"""Where each of our UBX messages sits in pyubx2 (the reference library), and a field comparison.

pyubx2 applies each field's scale (lat in degrees, pDOP as a float) and names some fields its own
way; MAP says which pyubx2 message and mode a frame of ours is, and where our raw integer goes.
A poll is pyubx2's message of the family name in POLL mode. CFG-MSG-RATE (the 3-byte CFG-MSG)
is left out on purpose: pyubx2 1.4 reads it as the 8-byte CFG-MSG with the rate on DDC, which is
not what the u-blox specification says (docs/protocol.md section 4; test_ubx_pyubx2.py pins it).
"""
from __future__ import annotations

import math
from typing import Any, Mapping, NamedTuple

from pyubx2 import GET, POLL, SET

from protocol import ubx


class Pyubx2Name(NamedTuple):
    identity: str            # pyubx2's message name (our family name, without -POLL)
    mode: int                # GET, SET or POLL: which of pyubx2's tables reads this payload
    rename: dict[str, str]   # our field -> pyubx2's attribute, where the names differ


def _entry(name: str, mode: int, rename: dict[str, str] | None = None) -> Pyubx2Name:
    return Pyubx2Name(name.removesuffix("-POLL"), mode, rename or {})


MAP: dict[str, Pyubx2Name] = {n: _entry(n, mode, rename) for n, mode, rename in (
    ("NAV-POSLLH", GET, None),
    ("NAV-VELNED", GET, None),
    ("NAV-SOL", GET, None),
    ("NAV-TIMEGPS", GET, None),
    ("CFG-PRT", SET, {"mode": "UARTmode", "reserved5": "reserved1"}),
    ("CFG-RATE", SET, None),
    ("CFG-MSG", SET, None),
    ("ACK-ACK", GET, None),
    ("ACK-NAK", GET, None),
    ("NAV-POSLLH-POLL", POLL, None),
    ("NAV-VELNED-POLL", POLL, None),
    ("NAV-SOL-POLL", POLL, None),
    ("NAV-TIMEGPS-POLL", POLL, None),
    ("CFG-PRT-POLL", POLL, None),
    ("CFG-RATE-POLL", POLL, None),
    ("CFG-MSG-POLL", POLL, None),
)}
#: Our messages MAP leaves out, each with the reason.
NOT_MAPPED = {"CFG-MSG-RATE": "pyubx2 1.4 reads the 3-byte form as CFG-MSG with rateDDC = rate"}
BITFIELDS = {"flags", "valid", "txReady", "mode", "inProtoMask", "outProtoMask"}


def pyubx2_value(parsed: Any, attr: str) -> Any:
    v = getattr(parsed, attr)
    if isinstance(v, bytes):                      # bitfields with parsebitfield=0
        return int.from_bytes(v, "little")
    return v


def pyubx2_fields(parsed: Any) -> dict[str, Any]:
    """Every payload attribute pyubx2 decoded (its own names), bit fields as integers."""
    return {k: pyubx2_value(parsed, k) for k in vars(parsed) if not k.startswith("_")}


def assert_same_fields(name: str, ours: Mapping[str, Any], parsed: Any) -> None:
    """pyubx2's parse of our frame holds our values, field by field, and nothing more.

    Scaled values are compared at 1e-9 relative: both sides multiply the same integer by the same
    power of ten, so only float rounding can differ.
    """
    layout = ubx.message(name).layout
    rename = MAP[name].rename
    theirs_all = pyubx2_fields(parsed)
    expected_attrs = {rename.get(f.name, f.name) for f in layout.fields}
    assert set(theirs_all) == expected_attrs, (name, sorted(theirs_all), sorted(expected_attrs))
    for f in layout.fields:
        theirs = theirs_all[rename.get(f.name, f.name)]
        if f.scale != 1:
            expected = ours[f.name] * f.scale
            assert math.isclose(theirs, expected, rel_tol=1e-9, abs_tol=1e-12), (f.name, theirs, expected)
        else:
            assert theirs == ours[f.name], (f.name, theirs, ours[f.name])
