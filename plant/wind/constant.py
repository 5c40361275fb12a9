"""A steady, uniform wind."""
from __future__ import annotations

from dataclasses import dataclass

from plant.wind.base import wind_vector_ned


@dataclass(frozen=True)
class ConstantWind:
    speed_mps: float = 0.0
    from_deg: float = 0.0

    def __post_init__(self):
        # the vector once (the plant asks three times a step); the same floats as computed anew
        object.__setattr__(self, "_ned", wind_vector_ned(self.speed_mps, self.from_deg))

    def velocity_ned(self, t_s: float, altitude_m: float) -> tuple[float, float, float]:
        return self._ned
