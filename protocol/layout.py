"""Message layouts as data, and the one codec that reads them.

A :class:`Layout` is a name and a list of :class:`Field` (name, wire type, scale, unit, valid
range); the UBX, ground-link, camera, plant-link and control-record tables are all lists of
these (in the style of pyubx2's ``ubxtypes_*.py``). Everything is little-endian, as both the
u-blox receiver and the dsPIC store multi-byte values.

Wire types use u-blox's names: ``U1 U2 U4 U8`` unsigned, ``I1 I2 I4 I8`` two's complement,
``X1 X2 X4`` bit fields (unsigned), ``R4 R8`` IEEE-754 floats.
"""
from __future__ import annotations

import math
import struct
from typing import Any, Iterable, Mapping, NamedTuple

__all__ = ["Field", "Layout", "WIRE_TYPES"]

# wire type -> (struct code, smallest, largest); floats have no integer range.
WIRE_TYPES: dict[str, tuple[str, int | None, int | None]] = {
    "U1": ("B", 0, 0xFF),
    "U2": ("H", 0, 0xFFFF),
    "U4": ("I", 0, 0xFFFF_FFFF),
    "U8": ("Q", 0, 0xFFFF_FFFF_FFFF_FFFF),
    "I1": ("b", -0x80, 0x7F),
    "I2": ("h", -0x8000, 0x7FFF),
    "I4": ("i", -0x8000_0000, 0x7FFF_FFFF),
    "I8": ("q", -0x8000_0000_0000_0000, 0x7FFF_FFFF_FFFF_FFFF),
    "X1": ("B", 0, 0xFF),
    "X2": ("H", 0, 0xFFFF),
    "X4": ("I", 0, 0xFFFF_FFFF),
    "R4": ("f", None, None),
    "R8": ("d", None, None),
}


class Field(NamedTuple):
    """One field of a payload.

    ``physical = raw * scale`` in ``unit``. ``lo``/``hi`` narrow the wire type's range (inclusive);
    ``special`` lists values allowed outside it (``0xFFFF`` = invalid compass). ``count > 1``
    makes an array (decoded as a tuple). ``bits`` names the flag bits of an ``X``/``U`` field,
    bit 0 first, ``""`` for a reserved bit.
    """

    name: str
    type: str
    scale: float = 1
    unit: str = ""
    lo: int | float | None = None
    hi: int | float | None = None
    special: tuple[int, ...] = ()
    count: int = 1
    bits: tuple[str, ...] = ()
    doc: str = ""

    @property
    def size(self) -> int:
        return struct.calcsize("<" + WIRE_TYPES[self.type][0]) * self.count

    @property
    def is_float(self) -> bool:
        return self.type in ("R4", "R8")

    def valid_range(self) -> tuple[Any, Any]:
        """The inclusive range a value must fall in (before ``special``)."""
        _, tlo, thi = WIRE_TYPES[self.type]
        lo = tlo if self.lo is None else self.lo
        hi = thi if self.hi is None else self.hi
        return lo, hi

    def describe_range(self) -> str:
        lo, hi = self.valid_range()
        if lo is None:
            return "any float"
        text = f"{lo}" if lo == hi else f"{lo}..{hi}"
        if self.special:
            text += " or " + ", ".join(f"0x{s:X}" for s in self.special)
        return text


def _compile_decoder(fields: tuple[Field, ...], unpack: Any) -> Any:
    """A function ``payload -> {field: value}`` for these fields, as a dict display.

    Every parser decodes every frame it delivers, so this is on the hot path: a dict display
    with constant keys is built in one step (``BUILD_CONST_KEY_MAP``), about 1.5 x faster than
    ``dict(zip(names, unpack(payload)))`` for a NAV-SOL (17 fields). The source is generated
    once per layout, as ``collections.namedtuple`` generates its methods; names are ``repr``'d.
    """
    values: list[str] = []
    items: list[str] = []
    for f in fields:
        first = len(values)
        values.extend(f"v{first + k}" for k in range(f.count))
        value = values[first] if f.count == 1 else "(" + ", ".join(values[first:]) + ",)"
        items.append(f"{f.name!r}: {value}")
    target = (", ".join(values) + ", = ") if values else ""
    source = (f"def decode(payload):\n"
              f"    {target}unpack(payload)\n"
              f"    return {{{', '.join(items)}}}\n")
    namespace: dict[str, Any] = {"unpack": unpack}
    exec(source, namespace)
    return namespace["decode"]


class Layout:
    """A fixed-size payload: encode from named values (range-checked), decode to a dict.

    ``decode(payload)`` is an attribute, a function compiled for this layout (see
    ``_compile_decoder``), so callers reach it without a method's extra call.
    """

    __slots__ = ("name", "fields", "size", "names", "decode", "_struct", "_checks", "_defaults",
                 "_required", "_by_name", "_plan")

    def __init__(self, name: str, fields: Iterable[Field]) -> None:
        self.name = name
        self.fields: tuple[Field, ...] = tuple(fields)
        names = [f.name for f in self.fields]
        if len(set(names)) != len(names):
            raise ValueError(f"layout {name}: duplicate field names")
        for f in self.fields:
            if f.type not in WIRE_TYPES:
                raise ValueError(f"layout {name}: field {f.name} has unknown type {f.type!r}")
        self.names: tuple[str, ...] = tuple(names)
        self._by_name = {f.name: f for f in self.fields}
        self._struct = struct.Struct("<" + "".join(
            (str(f.count) if f.count > 1 else "") + WIRE_TYPES[f.type][0] for f in self.fields))
        self.size: int = self._struct.size
        #: ``decode(payload) -> {field: raw value}``: unpack a payload of exactly ``size`` bytes
        #: (``struct.error`` otherwise; no range check). An array field decodes to a tuple.
        self.decode = _compile_decoder(self.fields, self._struct.unpack)
        # Reserved fields may be left out by the encoder's caller; they are sent as 0.
        self._defaults = {f.name: (0 if f.count == 1 else (0,) * f.count)
                          for f in self.fields if f.name.startswith("reserved")}
        self._required = [f.name for f in self.fields if f.name not in self._defaults]
        # Decode-time checks only for fields narrower than their wire type (cheap per frame).
        checks = []
        for index, f in enumerate(self.fields):
            if f.lo is not None or f.hi is not None:
                lo, hi = f.valid_range()
                checks.append((index, f, lo, hi, frozenset(f.special)))
        self._checks = tuple(checks)
        # encode's plan: per field (name, count, is_float, lo, hi, special), the range resolved once
        self._plan = tuple((f, f.name, f.count, f.is_float, *f.valid_range(), f.special)
                           for f in self.fields)

    def __repr__(self) -> str:
        return f"Layout({self.name!r}, {self.size} bytes)"

    def field(self, name: str) -> Field:
        return self._by_name[name]

    # -- encode -------------------------------------------------------------------------------
    def encode(self, values: Mapping[str, Any] | None = None, /, **kw: Any) -> bytes:
        """Pack a payload. Every non-reserved field is required; each value is range-checked.

        Raises ``ValueError`` naming the message and the field on a missing, unknown,
        mistyped (a bool is refused for every field) or out-of-range value.
        """
        given = dict(values or {})
        given.update(kw)
        unknown = [k for k in given if k not in self._by_name]
        if unknown:
            raise ValueError(f"{self.name}: unknown field {unknown[0]!r} "
                             f"(fields: {', '.join(self.names)})")
        missing = [n for n in self._required if n not in given]
        if missing:
            raise ValueError(f"{self.name}: missing field {missing[0]!r}")
        flat: list[Any] = []
        defaults = self._defaults
        for f, name, count, is_float, lo, hi, special in self._plan:
            v = given.get(name, defaults.get(name))
            if count > 1:
                if not isinstance(v, (tuple, list)) or len(v) != count:
                    raise ValueError(f"{self.name}.{name}: expected {count} values, got {v!r}")
                for i, item in enumerate(v):
                    flat.append(self._checked(f, item, f"{name}[{i}]"))
            elif is_float or type(v) is not int or not (lo <= v <= hi or v in special):
                # floats, bools and other int subclasses, and the errors' messages
                flat.append(self._checked(f, v, name))
            else:
                flat.append(int(v))                          # _checked's integer case, inline
        return self._struct.pack(*flat)

    def _checked(self, f: Field, v: Any, label: str) -> Any:
        if f.is_float:
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise ValueError(f"{self.name}.{label}: expected a number, got {v!r}")
            v = float(v)
            if f.type == "R4" and math.isfinite(v) and abs(v) > 3.4028234663852886e38:
                raise ValueError(f"{self.name}.{label} = {v!r} does not fit a 32-bit float")
            return v
        if isinstance(v, bool):        # an int to Python, but True is not a field value
            raise ValueError(f"{self.name}.{label}: expected an integer, got {v!r} (a bool; send 1 or 0)")
        if not isinstance(v, int):
            raise ValueError(f"{self.name}.{label}: expected an integer, got {v!r}")
        lo, hi = f.valid_range()
        if not (lo <= v <= hi) and v not in f.special:
            raise ValueError(f"{self.name}.{label} = {v} is outside {f.describe_range()}")
        return int(v)

    def pack_unchecked(self, values: Mapping[str, Any]) -> bytes:
        """Pack without range checks: for fault injection and for testing receivers with packets
        a correct sender never makes (a wrong magic, a motor command of 2000)."""
        flat: list[Any] = []
        for f in self.fields:
            v = values.get(f.name, self._defaults.get(f.name, 0))
            flat.extend(v if f.count > 1 else (v,))
        return self._struct.pack(*flat)

    @property
    def constrained_fields(self) -> tuple[Field, ...]:
        """The fields whose valid range is narrower than their wire type (checked on receipt)."""
        return tuple(c[1] for c in self._checks)

    # -- decode (``decode`` itself is compiled per layout in __init__) ---------------------------
    def violation(self, fields: Mapping[str, Any]) -> str | None:
        """The first field outside its documented range, as a message, or None if all are valid."""
        for _, f, lo, hi, special in self._checks:
            v = fields[f.name]
            if not (lo <= v <= hi) and v not in special:
                return f"{self.name}.{f.name} = {v} is outside {f.describe_range()}"
        return None

    def scaled(self, fields: Mapping[str, Any]) -> dict[str, Any]:
        """Physical values: ``raw * scale`` for every field whose scale is not 1."""
        out = dict(fields)
        for f in self.fields:
            if f.scale != 1:
                v = out[f.name]
                out[f.name] = tuple(x * f.scale for x in v) if f.count > 1 else v * f.scale
        return out

    def flags(self, fields: Mapping[str, Any]) -> dict[str, list[str]]:
        """For each field with named bits: the names of the bits that are set."""
        out = {}
        for f in self.fields:
            if f.bits:
                v = fields[f.name]
                out[f.name] = [b for i, b in enumerate(f.bits) if b and (v >> i) & 1]
        return out
