"""The tether from the ground anchor at the origin to the centre of volume (section 2.3.8)."""
from __future__ import annotations

from dataclasses import dataclass

from plant.parameters.checks import finite, require

# "elastic": a unilateral spring-damper, slack below its length (the default: smooth, conservative
#            without damping, and independent of the other forces);
# "thesis":  eq 2.66-2.69: when taut the tether cancels |F_total| and adds 1000 N/m of stretch;
# "none":    no tether (free flight, for tests).
TETHER_MODELS = ("elastic", "thesis", "none")


@dataclass(frozen=True)
class TetherParams:
    length_m: float = 20.0
    model: str = "elastic"
    stiffness_n_per_m: float = 1000.0     # the thesis's elasticity coefficient (eq 2.69)
    damping_ns_per_m: float = 60.0        # elastic model only; about 0.2 of critical along the tether

    def __post_init__(self):
        require("length_m", finite("length_m", self.length_m) > 0, "must be > 0", self.length_m)
        require("model", self.model in TETHER_MODELS, f"expected one of {', '.join(TETHER_MODELS)}", self.model)
        require("stiffness_n_per_m", finite("stiffness_n_per_m", self.stiffness_n_per_m) > 0, "must be > 0",
                self.stiffness_n_per_m)
        require("damping_ns_per_m", finite("damping_ns_per_m", self.damping_ns_per_m) >= 0, "must be >= 0",
                self.damping_ns_per_m)
