"""The plant's sections of a scenario: [airship], [tether], [wind], [initial].

`plant_from_scenario(scenario_dict)` reads only those sections (and the top-level `seed`), so the
bench can hand it a whole scenario whose other sections belong to other packages.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from plant.config.bounds import MAX_WIND_MPS
from plant.config.errors import ScenarioError
from plant.config.fields import build, check_number, require
from plant.initial import InitialState
from plant.parameters import AirshipParams, PlantParams, TetherParams
from plant.parameters.checks import ParameterError
from plant.parameters.derived import derive
from plant.wind import (CompositeWind, ConstantWind, DrydenTurbulence, OneMinusCosineGust,
                        ThesisRandomWind, WindSchedule)

PLANT_SECTIONS = ("airship", "tether", "wind", "initial")


def _get(table: dict, section: str, key: str, default=None, kind: str = "number"):
    if key not in table:
        if default is None:
            raise ScenarioError(f"{section}.{key}: missing")
        return default
    v = table[key]
    if kind == "number":
        return check_number(f"{section}.{key}", v)
    if kind == "bool":
        if not isinstance(v, bool):
            raise ScenarioError(f"{section}.{key}: expected true or false, got {v!r}")
        return v
    if kind == "string":
        if not isinstance(v, str):
            raise ScenarioError(f"{section}.{key}: expected a string, got {v!r}")
        return v
    return v


_WIND_KEYS = {
    "constant": {"speed_mps", "from_deg"},
    "schedule": {"points", "interpolation"},
    "thesis_random": {"speed_mps", "from_deg", "speed_jitter_mps", "speed_period_s",
                      "direction_jitter_deg", "direction_period_s"},
    "dryden": {"speed_mps", "from_deg", "altitude_m", "w20_mps", "sample_s", "include_mean", "rotational",
               "span_m"},
    "gust": {"start_s", "duration_s", "amplitude_mps", "from_deg", "down_amplitude_mps"},
    "composite": {"components"},
}


def wind_from_table(table: dict, seed, section: str = "wind"):
    """A wind model from a [wind] table (`model` = one of _WIND_KEYS)."""
    if not isinstance(table, dict):
        raise ScenarioError(f"{section}: expected a table, got {table!r}")
    model = _get(table, section, "model", "constant", "string")
    if model not in _WIND_KEYS:
        raise ScenarioError(f"{section}.model: expected one of {', '.join(_WIND_KEYS)}, got \"{model}\"")
    for key in table:
        if key != "model" and key not in _WIND_KEYS[model]:
            raise ScenarioError(f"{section}.{key}: unknown key for model \"{model}\" "
                                f"(known: {', '.join(sorted(_WIND_KEYS[model]))})")
    g = lambda key, default=None, kind="number": _get(table, section, key, default, kind)  # noqa: E731

    def non_negative(key, v):
        require(f"{section}.{key}", v >= 0, "must be >= 0", v)
        return v

    def positive(key, v):
        require(f"{section}.{key}", v > 0, "must be > 0", v)
        return v

    def wind_speed(key, v, signed=False):
        """A speed of the air (>= 0, or either sign with `signed`) within bounds.MAX_WIND_MPS."""
        if not signed:
            non_negative(key, v)
        require(f"{section}.{key}", abs(v) <= MAX_WIND_MPS,
                f"must be {'within +-' if signed else '<= '}{MAX_WIND_MPS:g} m/s (no surface wind "
                "measured is faster)", v)
        return v

    if model == "constant":
        return ConstantWind(wind_speed("speed_mps", g("speed_mps", 0.0)), g("from_deg", 0.0))
    if model == "schedule":
        pts = g("points", kind="raw")
        if not isinstance(pts, list) or not pts:
            raise ScenarioError(f"{section}.points: expected an array of [t_s, speed_mps, from_deg], got {pts!r}")
        out = []
        for i, p in enumerate(pts):
            if not isinstance(p, list) or len(p) != 3:
                raise ScenarioError(f"{section}.points[{i}]: expected [t_s, speed_mps, from_deg], got {p!r}")
            t, s, d = (check_number(f"{section}.points[{i}][{j}]", v) for j, v in enumerate(p))
            wind_speed(f"points[{i}][1]", s)
            out.append((t, s, d))
        try:
            return WindSchedule(tuple(out), g("interpolation", "step", "string"))
        except ValueError as e:
            raise ScenarioError(str(e)) from None
    if model == "thesis_random":
        return ThesisRandomWind(
            wind_speed("speed_mps", g("speed_mps", 0.0)), g("from_deg", 0.0), seed,
            wind_speed("speed_jitter_mps", g("speed_jitter_mps", 1.0)),
            positive("speed_period_s", g("speed_period_s", 2.0)),
            non_negative("direction_jitter_deg", g("direction_jitter_deg", 10.0)),
            positive("direction_period_s", g("direction_period_s", 30.0)))
    if model == "dryden":
        speed = wind_speed("speed_mps", g("speed_mps", 0.0))
        w20 = wind_speed("w20_mps", g("w20_mps", speed))
        frm = g("from_deg", 0.0)
        turb = DrydenTurbulence(speed, frm, seed, positive("altitude_m", g("altitude_m", 20.0)),
                                w20, positive("sample_s", g("sample_s", 0.05)),
                                rotational=g("rotational", True, "bool"),
                                span_m=positive("span_m", g("span_m", 2.2)))
        if g("include_mean", True, "bool"):
            return CompositeWind([ConstantWind(speed, frm), turb])
        return turb
    if model == "gust":
        amplitude = wind_speed("amplitude_mps", g("amplitude_mps"), signed=True)
        down = wind_speed("down_amplitude_mps", g("down_amplitude_mps", 0.0), signed=True)
        return OneMinusCosineGust(g("start_s", 0.0), positive("duration_s", g("duration_s", 10.0)),
                                  amplitude, g("from_deg", 0.0), down)
    comps = g("components", kind="raw")
    if not isinstance(comps, list) or not comps:
        raise ScenarioError(f"{section}.components: expected an array of wind tables, got {comps!r}")
    base = list(seed) if isinstance(seed, (list, tuple)) else [seed]
    return CompositeWind([wind_from_table(c, base + [i], f"{section}.components[{i}]")
                          for i, c in enumerate(comps)])


@dataclass(frozen=True)
class PlantSetup:
    params: PlantParams
    wind: object
    initial: InitialState


def plant_from_scenario(scenario: dict, seed: int | None = None) -> PlantSetup:
    """The plant's parameters, wind and initial state from a scenario dict (other sections ignored).

    `seed` defaults to the scenario's top-level `seed` (0 if absent).
    """
    if seed is None:
        seed = scenario.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ScenarioError(f"seed: expected a non-negative integer, got {seed!r}")
    # each dataclass checks its own fields (__post_init__); build names the section
    airship = build(AirshipParams, scenario.get("airship", {}), "airship")
    tether = build(TetherParams, scenario.get("tether", {}), "tether")
    wind = wind_from_table(scenario.get("wind", {}), seed)
    initial = build(InitialState, scenario.get("initial", {}), "initial")
    params = PlantParams(airship, tether)
    try:
        derive(airship)             # the plant inverts its mass matrix (eq 2.28 + the rigid body's)
    except np.linalg.LinAlgError:   # each field within its range, but not all of them together
        raise ScenarioError("airship: its masses and sizes together give a singular mass matrix "
                            "(one of them is orders of magnitude off)") from None
    try:
        initial.check_above_ground(params)
    except ParameterError as e:
        raise ScenarioError(f"initial.{e}") from None
    return PlantSetup(params, wind, initial)
