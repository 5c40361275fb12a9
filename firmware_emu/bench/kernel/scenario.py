"""Scenario files for `airship-emu`: the top level and the dispatch of each section to its owner.

A scenario is one TOML file (docs/architecture.md "Scenario files"). This module owns the top
level (`name`, `description`, `duration_s`, `seed`) and decides which sections exist; each
section's contents are checked by the package that reads it (plant sections by
`plant.config.plant_from_scenario`, device sections by the devices' loaders, `[gondola]` by the
firmware, `[bench]`, `[faults]` and `[[script]]` here). Every error is a one-line
`ScenarioError` naming the field; the command line prints it and exits 2.
"""
from __future__ import annotations

import pathlib
import zlib
from dataclasses import dataclass, field

from plant.config import ScenarioError, apply_overrides
from plant.config.bounds import check_duration
from plant.config.files import find_scenario, parse_scenario, read_scenario_bytes, scenarios_in

__all__ = ["Scenario", "load_scenario", "scenario_from_dict", "named_scenarios", "scenario_file",
           "TOP_LEVEL", "SECTIONS", "ScenarioError"]

TOP_LEVEL = ("name", "description", "duration_s", "seed")
PLANT_SECTIONS = ("airship", "tether", "wind", "initial")
DEVICE_SECTIONS = ("gps", "compass", "sensors", "motors", "radio", "camera")
SECTIONS = PLANT_SECTIONS + ("gondola",) + DEVICE_SECTIONS + ("faults", "script", "groundstation",
                                                               "operator", "bench", "summary")
# Sections that are arrays of tables ([[script]], [[operator]]); the rest are tables.
ARRAY_SECTIONS = ("script", "operator")


@dataclass(frozen=True, eq=False)
class Scenario:
    """A checked scenario: the top level as fields, every section as its raw table."""

    name: str
    description: str
    duration_s: float
    seed: int
    data: dict = field(repr=False)          # the whole parsed file (after overrides)
    path: pathlib.Path | None = None        # the file it came from (None: built from a dict)
    overrides: tuple[str, ...] = ()         # `section.key=value` applied on top of the file
    source_crc32: int = 0                   # CRC-32 of the file's bytes (plant link HELLO)

    def section(self, name: str) -> dict:
        """A table section ({} if absent)."""
        return self.data.get(name, {})

    @property
    def script(self) -> list:
        return self.data.get("script", [])


def _describe(v) -> str:
    return f'"{v}"' if isinstance(v, str) else repr(v)


def named_scenarios() -> list[str]:
    """The built-in scenarios (firmware_emu/scenarios/*.toml, package data)."""
    return scenarios_in("firmware_emu")


def scenario_file(name_or_file: str) -> pathlib.Path:
    """A built-in scenario's file, or the file given."""
    return find_scenario(name_or_file, "firmware_emu", "built-in")


def load_scenario(name_or_file: str, overrides: list[str] | tuple[str, ...] = (), *,
                  duration_s: float | None = None, seed: int | None = None) -> Scenario:
    """Load and check the top level of a built-in scenario or a TOML file.

    `duration_s` and `seed` (the command line's --duration and --seed) replace the file's.
    """
    path = scenario_file(name_or_file)
    raw = read_scenario_bytes(path)         # the plant's readers: one message for a bad file
    data = apply_overrides(parse_scenario(path, raw), list(overrides))
    return scenario_from_dict(data, duration_s=duration_s, seed=seed, path=path,
                              overrides=tuple(overrides), source_crc32=zlib.crc32(raw),
                              default_name=path.stem)


def scenario_from_dict(data: dict, *, duration_s: float | None = None, seed: int | None = None,
                       path: pathlib.Path | None = None, overrides: tuple[str, ...] = (),
                       source_crc32: int = 0, default_name: str = "scenario") -> Scenario:
    """Check the top level and the set of sections of a parsed scenario."""
    for key, value in data.items():
        if key in SECTIONS:
            if key in ARRAY_SECTIONS:
                if not (isinstance(value, list) and all(isinstance(v, dict) for v in value)):
                    raise ScenarioError(f"{key}: expected an array of tables ([[{key}]]), "
                                        f"got {_describe(value)}")
            elif not isinstance(value, dict):
                raise ScenarioError(f"{key}: expected a table ([{key}]), got {_describe(value)}")
        elif key == "thrust":
            raise ScenarioError("thrust: is for `python -m plant simulate` only; in airship-emu "
                                "the thrust comes from the motors the firmware drives")
        elif isinstance(value, (dict, list)) and key not in TOP_LEVEL:
            raise ScenarioError(f"{key}: unknown section (known: {', '.join(SECTIONS)})")
        elif key not in TOP_LEVEL:
            raise ScenarioError(f"{key}: unknown top-level key (known: {', '.join(TOP_LEVEL)})")
    name = data.get("name", default_name)
    if not isinstance(name, str):
        raise ScenarioError(f"name: expected a string, got {_describe(name)}")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise ScenarioError(f"description: expected a string, got {_describe(description)}")
    # the file's duration_s is checked even when --duration replaces it (as `plant simulate`
    # does: a bad file is a bad file); each > 0 and at most a day (plant.config.bounds)
    file_duration_s = check_duration("duration_s", data.get("duration_s", 60.0))
    duration_s = (file_duration_s if duration_s is None
                  else check_duration("--duration", duration_s))
    label = "seed" if seed is None else "--seed"
    if seed is None:
        seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2 ** 63:
        raise ScenarioError(f"{label}: expected an integer in 0..2**63-1, got {_describe(seed)}")
    data = dict(data)
    data["seed"] = seed              # so plant_from_scenario(data) sees the seed in force
    data["duration_s"] = float(duration_s)
    return Scenario(name=name, description=description, duration_s=float(duration_s), seed=seed,
                    data=data, path=path, overrides=tuple(overrides), source_crc32=source_crc32)
