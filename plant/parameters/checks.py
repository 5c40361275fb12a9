"""The checks a parameter dataclass runs on itself (in __post_init__), so a bad value is an error
naming its field however the dataclass was built: from a scenario file or in Python."""
from __future__ import annotations

import math


class ParameterError(ValueError):
    """A value outside its physical range. The message starts with the field's name; a scenario
    loader prefixes the section (`airship.ballast_kg: must be >= 0, got -1`)."""


def describe(value) -> str:
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return str(int(value))          # -3, not -3.0: as the user wrote it
    if isinstance(value, tuple):
        return "[" + ", ".join(map(describe, value)) + "]"
    return repr(value)


def require(name: str, ok: bool, rule: str, value) -> None:
    if not ok:
        raise ParameterError(f"{name}: {rule}, got {describe(value)}")


def finite(name: str, value) -> float:
    """`value` as a finite number (bools and strings are not numbers)."""
    require(name, not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value),
            "must be a finite number", value)
    return value


def finite_triple(name: str, value) -> None:
    require(name, isinstance(value, (tuple, list)) and len(value) == 3, "expected 3 values", value)
    for i, v in enumerate(value):
        finite(f"{name}[{i}]", v)
