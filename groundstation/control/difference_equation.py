"""A controller's difference equation, with the output limit inside the loop.

Chapter 5 writes every controller as

    u(k) = a1 u(k-1) + a2 u(k-2) + ... + g (e(k) + b1 e(k-1) + b2 e(k-2) + ...)

(eq 5.11, 5.13, 5.24-5.27) and limits u to what the actuators can deliver. The thesis
(5.1.4, 5.2.4) says that limiting "will also prevent integrator windup": that holds only if the
*limited* value is what is shifted into u(k-1), so that is what `LimitedDifferenceEquation`
stores. Inside the limits it is exactly scipy.signal.lfilter(b, a, e) with `lfilter_ba()`.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass


@dataclass(frozen=True)
class DifferenceEquation:
    """Coefficients of u(k) = sum_i a_i u(k-i) + gain * sum_j b_j e(k-j).

    output_coeffs: (a1, a2, ...) multiplying u(k-1), u(k-2), ...
    error_coeffs:  (b0, b1, ...) multiplying e(k), e(k-1), ...; the thesis always has b0 = 1.
    """

    output_coeffs: tuple[float, ...]
    error_coeffs: tuple[float, ...]
    gain: float

    def __post_init__(self) -> None:
        for name in ("output_coeffs", "error_coeffs"):
            coeffs = getattr(self, name)
            if not isinstance(coeffs, tuple) or not all(_is_finite_number(c) for c in coeffs):
                raise TypeError(f"{name}: expected a tuple of finite numbers, got {coeffs!r}")
        if not self.error_coeffs:
            raise ValueError("error_coeffs: at least e(k)'s coefficient is needed")
        if not _is_finite_number(self.gain):
            raise TypeError(f"gain: expected a finite number, got {self.gain!r}")

    def lfilter_ba(self) -> tuple[list[float], list[float]]:
        """(b, a) for scipy.signal.lfilter: the same equation as a transfer function in z^-1."""
        b = [self.gain * c for c in self.error_coeffs]
        a = [1.0] + [-c for c in self.output_coeffs]
        return b, a


class LimitedDifferenceEquation:
    """Runs a `DifferenceEquation` one sample at a time with u limited to [lower, upper]."""

    def __init__(self, equation: DifferenceEquation, lower: float, upper: float) -> None:
        if not (_is_finite_number(lower) and _is_finite_number(upper)):
            raise TypeError(f"limits: expected finite numbers, got lower={lower!r} upper={upper!r}")
        if not lower < 0.0 < upper:
            raise ValueError(
                f"limits: expected lower < 0 < upper so that zero output is reachable, "
                f"got lower={lower!r} upper={upper!r}")
        self.equation = equation
        self.lower = float(lower)
        self.upper = float(upper)
        self._a = tuple(float(c) for c in equation.output_coeffs)
        self._gb = tuple(equation.gain * float(c) for c in equation.error_coeffs)
        self.reset()

    def reset(self) -> None:
        """Forget the past: u(k-i) = e(k-j) = 0 (the state at switch-on)."""
        self._u_past = [0.0] * len(self._a)    # u(k-1), u(k-2), ...
        self._e_past = [0.0] * (len(self._gb) - 1)  # e(k-1), e(k-2), ...
        self.saturated = False

    def resume(self, error: float, output: float) -> None:
        """A bumpless restart after a hold: u(k-i) = output and e(k-j) = error, as if both had
        stood for as long as the equation remembers. The next step(e) then gives
        sum(a) output + gain sum(b) e (for e = error): the output it was giving, moved only by
        the response to the present error, without the difference terms of errors from before
        the hold (and for an integrator, sum(a) = 1: it carries on from `output`)."""
        if not (_is_finite_number(error) and _is_finite_number(output)):
            raise ValueError(f"resume: expected finite numbers, got error={error!r} "
                             f"output={output!r}")
        output = min(self.upper, max(self.lower, float(output)))
        self._u_past = [output] * len(self._a)
        self._e_past = [float(error)] * (len(self._gb) - 1)
        self.saturated = False

    def step(self, error: float) -> float:
        """One sample: e(k) in, limited u(k) out (and stored as the next u(k-1))."""
        if not _is_finite_number(error):
            # a NaN would sit in the state for len(b) samples and in u forever
            raise ValueError(f"error: expected a finite number, got {error!r}")
        gb = self._gb
        u = gb[0] * error
        for coeff, e_old in zip(gb[1:], self._e_past):
            u += coeff * e_old
        for coeff, u_old in zip(self._a, self._u_past):
            u += coeff * u_old
        if u > self.upper:
            u, self.saturated = self.upper, True
        elif u < self.lower:
            u, self.saturated = self.lower, True
        else:
            self.saturated = False
        if self._u_past:
            self._u_past.pop()
            self._u_past.insert(0, u)
        if self._e_past:
            self._e_past.pop()
            self._e_past.insert(0, float(error))
        return u


def _is_finite_number(value: object) -> bool:
    return (isinstance(value, numbers.Real) and not isinstance(value, bool)
            and math.isfinite(value))
