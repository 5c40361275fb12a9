"""Scenario files: the named ones shipped in plant/scenarios/, or any TOML file, with overrides."""
from __future__ import annotations

import copy
import pathlib
import tomllib
from importlib import resources

from plant.config.errors import ScenarioError


def scenarios_in(package: str) -> list[str]:
    """The names of the scenarios shipped in `package`/scenarios/*.toml (package data)."""
    d = resources.files(package) / "scenarios"
    return sorted(p.name[:-5] for p in d.iterdir() if p.name.endswith(".toml"))


def find_scenario(name_or_file: str, package: str, kind: str = "named") -> pathlib.Path:
    """A scenario shipped in `package` by name, else the file given, else a ScenarioError
    listing the `kind` ("named", "built-in") scenarios there are."""
    f = resources.files(package) / "scenarios" / f"{name_or_file}.toml"
    if f.is_file():
        return pathlib.Path(str(f))
    p = pathlib.Path(name_or_file)
    if p.is_file():
        return p
    raise ScenarioError(f"scenario: no file or {kind} scenario {name_or_file!r} "
                        f"({kind}: {', '.join(scenarios_in(package))})")


def named_scenarios() -> list[str]:
    return scenarios_in("plant")


def scenario_path(name_or_file: str) -> pathlib.Path:
    """A named scenario's file inside the package, or the path given."""
    return find_scenario(name_or_file, "plant", "named")


def read_scenario_bytes(path: pathlib.Path) -> bytes:
    """The file's bytes, or a ScenarioError naming the scenario file (not whatever else is open)."""
    try:
        return path.read_bytes()
    except OSError as e:
        raise ScenarioError(f"scenario {path}: cannot be read: {e.strerror or e}") from None


def parse_scenario(path: pathlib.Path, raw: bytes) -> dict:
    """TOML from the file's bytes (UTF-8, as TOML requires)."""
    try:
        return tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as e:
        raise ScenarioError(f"scenario {path}: not valid TOML: not UTF-8 text (byte {e.start})") from None
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError(f"scenario {path}: not valid TOML: {e}") from None


def load_scenario(name_or_file: str, overrides: list[str] | None = None) -> dict:
    p = scenario_path(name_or_file)
    return apply_overrides(parse_scenario(p, read_scenario_bytes(p)), overrides or [])


def apply_overrides(scenario: dict, overrides: list[str]) -> dict:
    """Each override `section.key=value` (value in TOML syntax: 10, 2.5, true, "thesis", [0, 0, -5])."""
    out = copy.deepcopy(scenario)
    for o in overrides:
        if "=" not in o:
            raise ScenarioError(f"override {o!r}: expected section.key=value")
        path, text = o.split("=", 1)
        keys = path.strip().split(".")
        try:
            value = tomllib.loads(f"v = {text.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            value = text.strip()          # a bare word is a string
        d = out
        for k in keys[:-1]:
            d = d.setdefault(k, {})
            if not isinstance(d, dict):
                raise ScenarioError(f"override {o!r}: {k} is not a table")
        d[keys[-1]] = value
    return out
