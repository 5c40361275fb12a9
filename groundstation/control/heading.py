"""The heading controllers of thesis 5.1 (eq 5.11 and 5.13).

Error e = reference - heading in degrees, wrapped to [-180, 180) so that the airship turns the
short way; output u1 in Nm, limited to +-1.8 Nm (the measured maximum yaw moment, 5.1), u1 > 0 a
clockwise yaw moment (docs/architecture.md). The limited u1 is what the difference equation
remembers (5.1.4: limiting prevents windup).
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

from groundstation.angles import wrap_deg_180
from groundstation.control.difference_equation import DifferenceEquation, LimitedDifferenceEquation

MAX_YAW_MOMENT_NM = 1.8  # 5.1: measured maximum yaw moment of the two motors


@dataclass(frozen=True)
class HeadingDesign:
    """One of the thesis's heading controllers: its equation and its sample period."""

    name: str
    sample_period_s: float
    equation: DifferenceEquation


# eq 5.11 (from eq 5.8, a lag network): u1(k) = 0.796 u1(k-1) + 0.025 (e(k) - 0.704 e(k-1))
HEADING_TS_0P5 = HeadingDesign(
    name="eq 5.11 (Ts 0.5 s, lag)",
    sample_period_s=0.5,
    equation=DifferenceEquation(output_coeffs=(0.796,), error_coeffs=(1.0, -0.704), gain=0.025),
)

# eq 5.13 (from eq 5.9, integrator + lag + two leads):
# u1(k) = u1(k-1) + 0.27679 (e(k) - 1.97 e(k-1) + 1.25 e(k-2) - 0.261 e(k-3)).
# The thesis's printed coefficients are used as they ran in its ground station; eq 5.9's
# factored zeros expand to 1.2571 rather than 1.25 (docs/groundstation.md).
HEADING_TS_1P0 = HeadingDesign(
    name="eq 5.13 (Ts 1.0 s, integrator + lag + 2 leads)",
    sample_period_s=1.0,
    equation=DifferenceEquation(
        output_coeffs=(1.0,), error_coeffs=(1.0, -1.97, 1.25, -0.261), gain=0.27679),
)

HEADING_DESIGNS = (HEADING_TS_0P5, HEADING_TS_1P0)


def heading_design(sample_period_s: float) -> HeadingDesign:
    """The thesis's heading controller for Ts = 0.5 or 1.0 s."""
    for design in HEADING_DESIGNS:
        if sample_period_s == design.sample_period_s:
            return design
    periods = ", ".join(f"{d.sample_period_s:g}" for d in HEADING_DESIGNS)
    raise ValueError(
        f"heading sample_period_s: the thesis designed controllers for Ts = {periods} s only, "
        f"got {sample_period_s!r}")


class HeadingController:
    """Heading controller: step it once per sample period with the reference and the heading."""

    def __init__(self, design: HeadingDesign = HEADING_TS_0P5,
                 limit_nm: float = MAX_YAW_MOMENT_NM) -> None:
        if not isinstance(design, HeadingDesign):
            raise TypeError(f"design: expected a HeadingDesign, got {design!r}")
        if not (isinstance(limit_nm, numbers.Real) and not isinstance(limit_nm, bool)
                and math.isfinite(limit_nm) and limit_nm > 0):
            raise ValueError(f"limit_nm: expected a positive number of Nm, got {limit_nm!r}")
        self.design = design
        self.limit_nm = float(limit_nm)
        self._filter = LimitedDifferenceEquation(design.equation, -self.limit_nm, self.limit_nm)
        self.last_error_deg: float | None = None
        self.last_output_nm = 0.0

    @property
    def sample_period_s(self) -> float:
        return self.design.sample_period_s

    @property
    def saturated(self) -> bool:
        """True when the last output was clipped to +-limit_nm."""
        return self._filter.saturated

    def reset(self) -> None:
        """Back to the switch-on state: no past errors, no past output."""
        self._filter.reset()
        self.last_error_deg = None
        self.last_output_nm = 0.0

    def resume(self, reference_deg: float, heading_deg: float, output_nm: float = 0.0) -> None:
        """After a hold: restart bumplessly from `output_nm` at the present error
        (`LimitedDifferenceEquation.resume`); the next `step` gives the first output."""
        for name, value in (("reference_deg", reference_deg), ("heading_deg", heading_deg)):
            if not (isinstance(value, numbers.Real) and math.isfinite(value)):
                raise ValueError(f"{name}: expected a finite angle in degrees, got {value!r}")
        self._filter.resume(wrap_deg_180(reference_deg - heading_deg), output_nm)

    def step(self, reference_deg: float, heading_deg: float) -> float:
        """One sample: returns u1 in Nm (> 0 turns the nose clockwise)."""
        for name, value in (("reference_deg", reference_deg), ("heading_deg", heading_deg)):
            if not (isinstance(value, numbers.Real) and math.isfinite(value)):
                raise ValueError(f"{name}: expected a finite angle in degrees, got {value!r}")
        error_deg = wrap_deg_180(reference_deg - heading_deg)
        u1_nm = self._filter.step(error_deg)
        self.last_error_deg = error_deg
        self.last_output_nm = u1_nm
        return u1_nm
