"""Build a frozen dataclass from a TOML table, checking every key and type and naming the field."""
from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Mapping

from plant.config.errors import ScenarioError
from plant.parameters.checks import ParameterError, describe as _describe


def check_number(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScenarioError(f"{name}: expected a number, got {_describe(value)}")
    if not math.isfinite(value):
        raise ScenarioError(f"{name}: must be finite, got {value}")
    return float(value)


def _as_written(value) -> str:
    """A value in an 'expected an integer' message: 57600.0 stays 57600.0 (describe() would
    print 57600, which reads as the integer that was asked for)."""
    return f'"{value}"' if isinstance(value, str) else repr(value)


def _convert(name: str, annotation, value):
    """`value` as the type `annotation` says (float, int, bool, str, Literal[...], an Optional of
    those, tuples fixed or `...`, a nested dataclass), else ScenarioError naming `name`."""
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        if value is None and len(args) < len(typing.get_args(annotation)):
            return None                 # Optional[...] given None from Python (TOML has no null)
        if len(args) == 1:
            return _convert(name, args[0], value)
    if annotation is float:
        return check_number(name, value)
    if annotation is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(f"{name}: expected an integer, got {_as_written(value)}")
        return value
    if annotation is bool:
        if not isinstance(value, bool):
            raise ScenarioError(f"{name}: expected true or false, got {_describe(value)}")
        return value
    if annotation is str:
        if not isinstance(value, str):
            raise ScenarioError(f"{name}: expected a string, got {_describe(value)}")
        return value
    if origin is typing.Literal:
        choices = typing.get_args(annotation)
        if value not in choices:
            raise ScenarioError(f"{name}: expected one of {', '.join(map(repr, choices))}, "
                                f"got {_as_written(value)}")
        return value
    if origin is tuple:
        if not isinstance(value, (list, tuple)):
            raise ScenarioError(f"{name}: expected an array, got {_describe(value)}")
        args = typing.get_args(annotation)
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(f"{name}[{i}]", args[0], v) for i, v in enumerate(value))
        if len(value) != len(args):
            raise ScenarioError(f"{name}: expected {len(args)} values, got {len(value)}")
        return tuple(_convert(f"{name}[{i}]", a, v) for i, (a, v) in enumerate(zip(args, value)))
    if dataclasses.is_dataclass(annotation):
        return build(annotation, value, name)
    raise ScenarioError(f"{name}: unsupported field type {annotation}")


def build(cls, table, section: str):
    """cls(**table) with every key known and of the right type, else ScenarioError naming it.

    Shared by the plant's sections and the gondola's devices (firmware_emu/devices/params.py).
    A range check the dataclass runs on itself (__post_init__, raising ParameterError or
    ScenarioError with the field's name) is reported with the section in front."""
    if not isinstance(table, Mapping):
        raise ScenarioError(f"{section}: expected a table, got {_describe(table)}")
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    kwargs = {}
    for key, value in table.items():
        if key not in names:
            known = ", ".join(sorted(names))
            raise ScenarioError(f"{section}.{key}: unknown key (known: {known})")
        kwargs[key] = _convert(f"{section}.{key}", hints[key], value)
    try:
        return cls(**kwargs)
    except (ParameterError, ScenarioError) as e:     # the dataclass's own check, named in the file
        raise ScenarioError(f"{section}.{e}") from None


def require(name: str, ok: bool, rule: str, value) -> None:
    if not ok:
        raise ScenarioError(f"{name}: {rule}, got {_describe(value)}")
