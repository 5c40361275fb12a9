"""What every wind model offers, and the meteorological direction convention."""
from __future__ import annotations

import math
from typing import Protocol


class Wind(Protocol):
    def velocity_ned(self, t_s: float, altitude_m: float) -> tuple[float, float, float]:
        """The air's velocity in NED at time t_s and altitude altitude_m (= -z)."""
        ...


def wind_vector_ned(speed_mps: float, from_deg: float) -> tuple[float, float, float]:
    """A horizontal wind of `speed_mps` blowing from `from_deg` (0 = from the north, clockwise)."""
    a = math.radians(from_deg)
    return -speed_mps * math.cos(a), -speed_mps * math.sin(a), 0.0


def wind_is_rotational(wind) -> bool:
    """Whether `wind` has rotational gusts: then it also offers velocity_rotation_ned(t_s,
    altitude_m) -> (vn, ve, vd, pn, pe, pd), the air's velocity (m/s) and angular velocity (rad/s)
    in NED (plant/wind/dryden.py), which the plant samples instead of velocity_ned."""
    return bool(getattr(wind, "rotational", False))
