"""The ground station's configuration: the scenario's `[groundstation]` section as a frozen dataclass.

    [groundstation]
    heading_on = true              # controllers on at start (each separately, 4.2.7)
    position_on = false
    heading_ts_s = 0.5             # 0.5 (eq 5.11) or 1.0 (eq 5.13)
    heading_source = "compass"     # or "wind_vane" (alias "vane"): where the heading reference comes from
    heading_reference_deg = 0.0    # compass source only; absent = none until "Set Reference Point"
    position_reference_m = [0.0, 0.0]  # camera axes, metres from the image centre (4.2.6)
    tether_length_m = 5.0          # picks the position controller (5.2.4) and the camera height
    camera_height_m = 5.0          # optional: a fixed LED height instead of the taut-tether model
    link_timeout_s = 1.0           # no valid packet on a port for this long -> that link is lost
    vane_min_resultant = 0.5       # vane source: hold the last reference while the filtered
                                   # vane's resultant length is below this (0 = always follow)
    vane_stuck_s = 2.0             # a vane code unchanged this long is a stuck vane (0 = never)
    position_hold_s = 2.0          # the position controller's output held this long after its
                                   # camera fix was lost, then zero (0 = zero at once)
    [groundstation.plausibility]   # PlausibilityLimits: the checks on accepted packets
    [groundstation.calibration]    # SensorCalibration overrides (docs/groundstation.md)
    [groundstation.mixer]          # MixerParameters overrides: reverse_efficiency, dead_band_pct,
                                   # dead_band_policy = "zero" | "pass_through" | "compensate",
                                   # position_force = "total" | "per_motor" (what u2 is a force of),
                                   # saturation = "per_motor" | "yaw_priority"

Unknown keys and wrong types are refused with a `ConfigError` naming the field
(`groundstation.heading_ts_s: expected 0.5 or 1.0, got 0.7`).
"""
from __future__ import annotations

import dataclasses
import enum
import math
import tomllib
from dataclasses import dataclass, field
from typing import Any, Mapping

from groundstation.calibration import SensorCalibration
from groundstation.control.heading import HEADING_DESIGNS
from groundstation.control.mixing import DeadBandPolicy, MixerParameters, PositionForce, Saturation
from groundstation.control.references import HeadingSource
from groundstation.plausibility import PlausibilityLimits

SECTION = "groundstation"
DEFAULT_TETHER_LENGTH_M = 5.0   # the thesis's indoor facility (5.1.5, 5.2.5)
DEFAULT_LINK_TIMEOUT_S = 1.0    # 50 missed IMU packets; twice the firmware's 500 ms motor timeout
# R = 0.5 is a circular spread of sqrt(-2 ln R) = 68 deg (1 sigma) over the filter's last ~tau:
# a vane that scattered or spun that much gives no wind direction worth turning the airship to
DEFAULT_VANE_MIN_RESULTANT = 0.5
# A vane code unchanged for 2 s (100 packets) is a stuck vane (or its wire or converter): the
# cable noise (3.6 deg rms, 10 codes) moves a working vane's code at nearly every packet, and the
# longest run of one code in the built-in scenarios (seeds 1, 2) was 5 packets (0.1 s).
DEFAULT_VANE_STUCK_S = 2.0
# The position controller holds its output this long after the camera fix is lost: a few lost
# frames (glare, the LED briefly hidden) keep the thrust the wind needs, while 2 s of open-loop
# thrust moves the hull little against the loop's slowest time constant (docs/groundstation.md
# "Faults"); beyond it, without a position, zero thrust (the tether's own equilibrium) is safe.
DEFAULT_POSITION_HOLD_S = 2.0


# [groundstation.mixer] keys that name an enum member by its value
ENUM_KEYS = {"dead_band_policy": DeadBandPolicy, "position_force": PositionForce,
             "saturation": Saturation}


class ConfigError(ValueError):
    """A configuration value that cannot be used; the message names the field."""


@dataclass(frozen=True)
class GroundStationConfig:
    heading_on: bool = False
    position_on: bool = False
    heading_ts_s: float = 0.5
    heading_source: HeadingSource = HeadingSource.COMPASS
    heading_reference_deg: float | None = None
    position_reference_m: tuple[float, float] = (0.0, 0.0)
    tether_length_m: float = DEFAULT_TETHER_LENGTH_M
    camera_height_m: float | None = None
    link_timeout_s: float = DEFAULT_LINK_TIMEOUT_S
    vane_min_resultant: float = DEFAULT_VANE_MIN_RESULTANT
    vane_stuck_s: float = DEFAULT_VANE_STUCK_S
    position_hold_s: float = DEFAULT_POSITION_HOLD_S
    calibration: SensorCalibration = field(default_factory=SensorCalibration)
    mixer: MixerParameters = field(default_factory=MixerParameters)
    plausibility: PlausibilityLimits = field(default_factory=PlausibilityLimits)

    def __post_init__(self) -> None:
        s = SECTION
        for name in ("heading_on", "position_on"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(f"{s}.{name}: expected true or false, got {getattr(self, name)!r}")
        periods = [d.sample_period_s for d in HEADING_DESIGNS]
        if self.heading_ts_s not in periods or isinstance(self.heading_ts_s, bool):
            raise ConfigError(f"{s}.heading_ts_s: expected "
                              f"{' or '.join(f'{p:g}' for p in periods)}, got {self.heading_ts_s!r}")
        if not isinstance(self.heading_source, HeadingSource):
            raise ConfigError(f"{s}.heading_source: expected a HeadingSource, got {self.heading_source!r}")
        if self.heading_reference_deg is not None:
            _finite(f"{s}.heading_reference_deg", self.heading_reference_deg)
        ref = self.position_reference_m
        if not (isinstance(ref, tuple) and len(ref) == 2):
            raise ConfigError(f"{s}.position_reference_m: expected [x, y] in metres, got {ref!r}")
        for i, v in enumerate(ref):
            _finite(f"{s}.position_reference_m[{i}]", v)
        _positive(f"{s}.tether_length_m", self.tether_length_m)
        if self.camera_height_m is not None:
            _positive(f"{s}.camera_height_m", self.camera_height_m)
        _positive(f"{s}.link_timeout_s", self.link_timeout_s)
        _finite(f"{s}.vane_min_resultant", self.vane_min_resultant)
        if not 0.0 <= self.vane_min_resultant < 1.0:
            raise ConfigError(f"{s}.vane_min_resultant: expected a resultant length in [0, 1) "
                              f"(0: always follow the vane), got {self.vane_min_resultant!r}")
        for name in ("vane_stuck_s", "position_hold_s"):
            value = _finite(f"{s}.{name}", getattr(self, name))
            if value < 0:
                raise ConfigError(f"{s}.{name}: expected a time >= 0 s (0: off), got {value!r}")
        if not isinstance(self.plausibility, PlausibilityLimits):
            raise ConfigError(f"{s}.plausibility: expected PlausibilityLimits")
        if not isinstance(self.calibration, SensorCalibration):
            raise ConfigError(f"{s}.calibration: expected a SensorCalibration")
        if not isinstance(self.mixer, MixerParameters):
            raise ConfigError(f"{s}.mixer: expected MixerParameters")

    # -- loading --------------------------------------------------------------------------
    @classmethod
    def from_mapping(cls, mapping: Mapping[str, Any] | None,
                     section: str = SECTION) -> "GroundStationConfig":
        """From a TOML table (the scenario's `[groundstation]`); None or {} gives the defaults."""
        if mapping is None:
            return cls()
        if not isinstance(mapping, Mapping):
            raise ConfigError(f"{section}: expected a table, got {mapping!r}")
        known = {f.name for f in dataclasses.fields(cls)}
        kwargs: dict[str, Any] = {}
        for key, value in mapping.items():
            name = f"{section}.{key}"
            if key not in known:
                raise ConfigError(f"{name}: unknown key (known: {', '.join(sorted(known))})")
            if key in ("heading_on", "position_on"):
                if not isinstance(value, bool):
                    raise ConfigError(f"{name}: expected true or false, got {value!r}")
            elif key == "heading_source":
                value = parse_heading_source(value, name)
            elif key == "position_reference_m":
                if not isinstance(value, (list, tuple)) or len(value) != 2:
                    raise ConfigError(f"{name}: expected [x, y] in metres, got {value!r}")
                value = tuple(_number(f"{name}[{i}]", v) for i, v in enumerate(value))
            elif key == "calibration":
                try:
                    value = SensorCalibration.from_mapping(value, name)
                except (TypeError, ValueError) as exc:
                    raise ConfigError(str(exc)) from None
            elif key == "mixer":
                value = _mixer(value, name)
            elif key == "plausibility":
                try:
                    value = PlausibilityLimits.from_mapping(value, name)
                except ValueError as exc:
                    raise ConfigError(str(exc)) from None
            else:
                value = _number(name, value)
            kwargs[key] = value
        return cls(**kwargs)

    @classmethod
    def from_toml_file(cls, path: str) -> "GroundStationConfig":
        """A TOML file's `[groundstation]` table (a whole scenario file works: other sections
        belong to other packages and are left to them)."""
        try:
            with open(path, "rb") as f:
                document = tomllib.load(f)
        except OSError as exc:
            raise ConfigError(f"{path}: cannot read: {exc.strerror or exc}") from None
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"{path}: not valid TOML: {exc}") from None
        except UnicodeDecodeError as exc:     # tomllib reads UTF-8 only
            raise ConfigError(f"{path}: not UTF-8 text (byte 0x{exc.object[exc.start]:02x} at "
                              f"offset {exc.start}): a TOML file is expected") from None
        if SECTION not in document:
            raise ConfigError(f"{path}: no [{SECTION}] table")
        return cls.from_mapping(document[SECTION])

    def replace(self, **changes: Any) -> "GroundStationConfig":
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """Plain values (for the log's configuration note and for JSON)."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, HeadingSource):
                value = value.value
            elif isinstance(value, (SensorCalibration, MixerParameters, PlausibilityLimits)):
                value = {k: (v.value if isinstance(v, enum.Enum) else v)
                         for k, v in dataclasses.asdict(value).items()}
            elif isinstance(value, tuple):
                value = list(value)
            out[f.name] = value
        return out


def parse_heading_source(value: object, name: str = f"{SECTION}.heading_source") -> HeadingSource:
    aliases = {"compass": HeadingSource.COMPASS, "wind_vane": HeadingSource.WIND_VANE,
               "vane": HeadingSource.WIND_VANE}
    if isinstance(value, HeadingSource):
        return value
    if isinstance(value, str) and value in aliases:
        return aliases[value]
    raise ConfigError(f"{name}: expected \"compass\" or \"wind_vane\", got {value!r}")


def _mixer(value: object, name: str) -> MixerParameters:
    if not isinstance(value, Mapping):
        raise ConfigError(f"{name}: expected a table, got {value!r}")
    known = {f.name for f in dataclasses.fields(MixerParameters)}
    kwargs: dict[str, Any] = {}
    for key, v in value.items():
        if key not in known:
            raise ConfigError(f"{name}.{key}: unknown key (known: {', '.join(sorted(known))})")
        if key in ENUM_KEYS:
            kind = ENUM_KEYS[key]
            try:
                v = kind(v)
            except ValueError:
                raise ConfigError(f"{name}.{key}: expected one of "
                                  f"{[p.value for p in kind]}, got {v!r}") from None
        else:
            v = _number(f"{name}.{key}", v)
        kwargs[key] = v
    try:
        return MixerParameters(**kwargs)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{name}: {exc}") from None


def _number(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{name}: expected a number, got {value!r}")
    return _finite(name, value)


def _finite(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(f"{name}: expected a finite number, got {value!r}")
    return float(value)


def _positive(name: str, value: object) -> float:
    value = _finite(name, value)
    if value <= 0:
        raise ConfigError(f"{name}: expected a positive number, got {value!r}")
    return value
