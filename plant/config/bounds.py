"""The stated bounds of a scenario's numbers that have no natural limit of their own.

Each bound is in the field's docs (docs/plant.md, docs/architecture.md) and in its error, so a
value beyond it is one line and exit 2 before anything runs, never a run that goes on for ever or
a traceback from inside the physics. Why each is where it is:

- MAX_DURATION_S, one day of virtual time: the thesis's flights last minutes (the longest
  built-in scenario is 600 s); a day of the whole rig already takes hours of wall time at its
  fast-mode speed and writes about half a gigabyte of flight log (~6 kB per virtual second), and
  the plant alone a CSV of 864 000 rows. A longer flight is a typo (`1e15`), not a plan.
- MIN_STEP_S, 0.1 ms: RK4 converges as h^4 (docs/plant.md, "The integrator and its step":
  8e-9 m at 12.5 ms over 6 s), so at 1 ms its truncation error is already ~3e-13 m and at 0.1 ms
  below a double's rounding of the position; smaller steps buy nothing but time.
- MAX_STEP_S, 1 s: the ground station's slowest sample (the Ts = 1.0 s heading controller,
  thesis eq 5.13): a plant moving in coarser steps than that is no plant for a closed loop. It is
  over twice the largest step at which every named scenario runs to its end (0.45 s, measured,
  docs/plant.md); between the two a step may diverge, which the run says (exit 3).
- MAX_WIND_MPS, 113 m/s: no surface wind faster has been measured (the WMO's record gust,
  113.3 m/s, Barrow Island, 10 April 1996). A wind beyond it is not a wind; one within it can
  still make a fixed-step RK4 diverge, which only a flight finds out (`plant simulate` exit 3,
  `airship-emu run` exit 3 too).
"""
from __future__ import annotations

import math

from plant.config.errors import ScenarioError
from plant.parameters.checks import describe

__all__ = ["MAX_DURATION_S", "MIN_STEP_S", "MAX_STEP_S", "MAX_WIND_MPS", "check_duration",
           "check_step", "check_bounded"]

MAX_DURATION_S = 86_400.0
MIN_STEP_S = 1e-4
MAX_STEP_S = 1.0
MAX_WIND_MPS = 113.0


def check_bounded(name: str, value, low: float, high: float, unit: str = "s", *,
                  low_open: bool = False) -> float:
    """`value` as a float if it is a finite number in [low, high] ((low, high] with
    `low_open`), else ScenarioError `name: expected ... , got value`."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScenarioError(f"{name}: expected a number, got {describe(value)}")
    v = float(value)
    ok = math.isfinite(v) and (v > low if low_open else v >= low) and v <= high
    if not ok:
        lo = f"> {low:g}" if low_open else f">= {low:g}"
        raise ScenarioError(f"{name}: must be {lo} and <= {high:g} {unit}, got {_shown(v)}")
    return v


def _shown(v: float) -> str:
    """-3, 0.02 as written; 1e+15, not 1000000000000000.0"""
    return describe(v) if not math.isfinite(v) or abs(v) < 1e6 else f"{v:.6g}"


def check_duration(name: str, value) -> float:
    """A flight's length: > 0 and at most MAX_DURATION_S (one day)."""
    return check_bounded(name, value, 0.0, MAX_DURATION_S, "s (one day)", low_open=True)


def check_step(name: str, value) -> float:
    """An integration step: MIN_STEP_S..MAX_STEP_S."""
    return check_bounded(name, value, MIN_STEP_S, MAX_STEP_S)
