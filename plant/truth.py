"""What sensor models may see of the plant (docs/architecture.md, "The plant's truth")."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Truth:
    t_s: float
    position_ned_m: tuple[float, float, float]          # of the centre of volume
    velocity_ned_mps: tuple[float, float, float]
    roll_rad: float                                      # ZYX Euler angles
    pitch_rad: float
    yaw_rad: float
    velocity_body_mps: tuple[float, float, float]        # (u, v, w)
    rates_body_rps: tuple[float, float, float]           # (p, q, r)
    specific_force_gondola_mps2: tuple[float, float, float]   # body axes; (0, 0, -9.81) at rest level
    air_velocity_gondola_body_mps: tuple[float, float, float]  # the air relative to the gondola
    wind_ned_mps: tuple[float, float, float]             # at the airship
    wind_ground_ned_mps: tuple[float, float, float]      # at the ground station's vane
    tether_tension_n: float                              # 0 when slack
    on_ground: bool
    # extras (not in the contract's table, added for convenience)
    heading_deg: float = 0.0                             # yaw in degrees, [0, 360)
    thrust_n: tuple[float, float] = (0.0, 0.0)           # motor 1 (port), motor 2 (starboard)
    quaternion: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)   # body -> NED


def build_truth(values: dict) -> Truth:
    """A Truth from every field's value, in the fields' order, without the frozen dataclass's
    per-field __init__ (8x faster; the same object: equal, hashable, immutable through its
    attributes). For the hot paths: the plant's truth() and the bench's interpolation."""
    t = _new(Truth)
    t.__dict__.update(values)
    return t


_new = object.__new__
