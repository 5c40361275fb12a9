"""The position controllers of thesis 5.2 (eq 5.24-5.27), Ts = 1.0 s.

Error e in metres along body x (reference point minus position, eq 4.5; docs/architecture.md),
output u2 in N: the forward force asked of the motors along +x body, by default of both
together (mixing.PositionForce says why; 5.3 also reads as "each motor"), limited to what they
can give: the limits come from the mixer (`MixerParameters.position_limits_n`: 2 x 2.1 N
forward and 2 x 1.47 N reverse by default; 2.1 N (5.2.4) and reverse_efficiency x 2.1 N =
1.47 N for one motor, the constructor's defaults; docs/groundstation.md says why). The limited
u2 is what the equation remembers (5.2.4).

The thesis designed one controller per tether length (5, 10, 15, 20 m) and its ground station
used the one nearest the configured tether length (5.2.4: "9 m ... will use ... 10 m").
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

from groundstation.control.difference_equation import DifferenceEquation, LimitedDifferenceEquation

MAX_FORWARD_THRUST_N = 2.1     # 5.2.4, per motor
REVERSE_EFFICIENCY = 0.70      # chapter 5: reverse thrust is 70 % of forward
POSITION_SAMPLE_PERIOD_S = 1.0  # 5.2.2


@dataclass(frozen=True)
class PositionDesign:
    """One of the thesis's position controllers and the tether length it was designed for."""

    name: str
    tether_length_m: float
    equation: DifferenceEquation
    sample_period_s: float = POSITION_SAMPLE_PERIOD_S


# eq 5.24-5.27. Their u-coefficients mean a denominator (z - 1)(z - p); eq 5.20 misprints
# 5 m's as z^2 - 1.29 z - 0.29 (REFERENCE 8.2), so the difference equations are used.
POSITION_DESIGNS = (
    PositionDesign("eq 5.24 (tether 5 m)", 5.0,
                   DifferenceEquation((1.29, -0.29), (1.0, -1.75, 0.972), 1.1623)),
    PositionDesign("eq 5.25 (tether 10 m)", 10.0,
                   DifferenceEquation((1.287, -0.287), (1.0, -1.86, 0.979), 2.10)),
    PositionDesign("eq 5.26 (tether 15 m)", 15.0,
                   DifferenceEquation((1.285, -0.285), (1.0, -1.91, 0.983), 3.412)),
    PositionDesign("eq 5.27 (tether 20 m)", 20.0,
                   DifferenceEquation((1.30, -0.30), (1.0, -1.91, 0.979), 3.712)),
)


def nearest_position_design(tether_length_m: float) -> PositionDesign:
    """The design whose tether length is nearest; a tie goes to the shorter tether.

    Ties (7.5, 12.5, 17.5 m) go short because the gain grows with tether length: the shorter
    design is the gentler one.
    """
    if not (isinstance(tether_length_m, numbers.Real) and not isinstance(tether_length_m, bool)
            and math.isfinite(tether_length_m) and tether_length_m > 0):
        raise ValueError(
            f"tether_length_m: expected a positive number of metres, got {tether_length_m!r}")
    # min() keeps the first of equal distances, and the designs are sorted by length
    return min(POSITION_DESIGNS, key=lambda d: abs(d.tether_length_m - tether_length_m))


class PositionController:
    """Position controller for the configured tether length: step it once a second."""

    def __init__(self, tether_length_m: float,
                 forward_limit_n: float = MAX_FORWARD_THRUST_N,
                 reverse_limit_n: float = REVERSE_EFFICIENCY * MAX_FORWARD_THRUST_N) -> None:
        for name, value in (("forward_limit_n", forward_limit_n),
                            ("reverse_limit_n", reverse_limit_n)):
            if not (isinstance(value, numbers.Real) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name}: expected a positive number of newtons, got {value!r}")
        self.tether_length_m = float(tether_length_m)
        self.design = nearest_position_design(tether_length_m)
        self.forward_limit_n = float(forward_limit_n)
        self.reverse_limit_n = float(reverse_limit_n)
        self._filter = LimitedDifferenceEquation(
            self.design.equation, -self.reverse_limit_n, self.forward_limit_n)
        self.last_error_m: float | None = None
        self.last_output_n = 0.0

    @property
    def sample_period_s(self) -> float:
        return self.design.sample_period_s

    @property
    def saturated(self) -> bool:
        """True when the last output was clipped to a thrust limit."""
        return self._filter.saturated

    def reset(self) -> None:
        """Back to the switch-on state."""
        self._filter.reset()
        self.last_error_m = None
        self.last_output_n = 0.0

    def resume(self, error_m: float, output_n: float) -> None:
        """After a hold: restart bumplessly from `output_n` at the present error
        (`LimitedDifferenceEquation.resume`); the next `step` gives the first output."""
        self._filter.resume(error_m, output_n)

    def step(self, error_m: float) -> float:
        """One sample: body-x position error in m in, u2 in N out (> 0 forward)."""
        if not (isinstance(error_m, numbers.Real) and math.isfinite(error_m)):
            raise ValueError(f"error_m: expected a finite number of metres, got {error_m!r}")
        u2_n = self._filter.step(error_m)
        self.last_error_m = float(error_m)
        self.last_output_n = u2_n
        return u2_n
