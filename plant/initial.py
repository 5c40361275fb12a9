"""Where the airship starts: position, attitude, velocity, on the ground or not."""
from __future__ import annotations

import math
from dataclasses import dataclass

from plant.dynamics.kinematics import quaternion_from_euler, rotation_matrix
from plant.parameters import PlantParams, derive
from plant.parameters.checks import ParameterError, describe, finite, finite_triple

# How far the gondola may start below the ground plane: the 1 mm within which truth() reports it
# on the ground (a position copied from a resting run may carry the spring's small compression).
GROUND_TOLERANCE_M = 1e-3


@dataclass(frozen=True)
class InitialState:
    # None: straight above the anchor, at rest on the vertical tether at its static stretch
    # (or, with on_ground, resting with the gondola on the ground plane above the anchor).
    # NED: z is down, so a centre of volume h metres up is z = -h.
    position_ned_m: tuple[float, float, float] | None = None
    roll_deg: float = 0.0
    pitch_deg: float = 0.0
    yaw_deg: float = 0.0
    velocity_body_mps: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rates_body_rps: tuple[float, float, float] = (0.0, 0.0, 0.0)
    on_ground: bool = False

    def __post_init__(self):
        if self.position_ned_m is not None:
            finite_triple("position_ned_m", self.position_ned_m)
            if self.on_ground:
                raise ParameterError("position_ned_m: give either a position or on_ground = true, not both")
        for name in ("roll_deg", "pitch_deg", "yaw_deg"):
            finite(name, getattr(self, name))
        finite_triple("velocity_body_mps", self.velocity_body_mps)
        finite_triple("rates_body_rps", self.rates_body_rps)
        if not isinstance(self.on_ground, bool):
            raise ParameterError(f"on_ground: expected true or false, got {describe(self.on_ground)}")

    def check_above_ground(self, params: PlantParams) -> None:
        """ParameterError if the gondola starts below the ground plane z = 0 (with ground contact
        on): the ground spring would throw the airship out sideways (a NED sign slip, z = +20 for
        20 m up, starts it 19 m underground)."""
        if self.position_ned_m is None or not params.airship.ground_contact:
            return
        z = float(self.position_ned_m[2])
        # the gondola at body (0, 0, r_gc): its depth is z + r_gc cos(roll) cos(pitch), as in truth()
        depth = z + params.airship.gondola_distance_m * (math.cos(math.radians(self.roll_deg))
                                                         * math.cos(math.radians(self.pitch_deg)))
        if depth > GROUND_TOLERANCE_M:
            raise ParameterError(
                f"position_ned_m: the gondola starts {depth:.3g} m below the ground (NED z is down: "
                f"h metres up is z = -h), got {describe(tuple(self.position_ned_m))}")

    def resolved_position(self, params: PlantParams) -> tuple[float, float, float]:
        if self.position_ned_m is not None:
            return tuple(float(c) for c in self.position_ned_m)
        a, te = params.airship, params.tether
        if self.on_ground:
            return 0.0, 0.0, -a.gondola_distance_m
        if te.model == "none":
            return 0.0, 0.0, -te.length_m
        stretch = 0.0
        if te.model == "elastic":
            stretch = max(derive(a).net_lift_n, 0.0) / te.stiffness_n_per_m
        if tuple(te.attachment_body_m) == (0.0, 0.0, 0.0):
            return 0.0, 0.0, -(te.length_m + stretch)
        # the tether's attachment point above the anchor, the COV where the attitude puts it
        q = quaternion_from_euler(math.radians(self.roll_deg), math.radians(self.pitch_deg),
                                  math.radians(self.yaw_deg))
        r = rotation_matrix(*q)
        ax, ay, az = (float(c) for c in te.attachment_body_m)
        return (-(r[0] * ax + r[1] * ay + r[2] * az), -(r[3] * ax + r[4] * ay + r[5] * az),
                -(te.length_m + stretch) - (r[6] * ax + r[7] * ay + r[8] * az))
