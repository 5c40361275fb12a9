"""The tether from the ground anchor at the origin to the airship (section 2.3.8)."""
from __future__ import annotations

from dataclasses import dataclass

from plant.parameters.checks import finite, finite_triple, require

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
    # Where the tether pulls, in body axes from the centre of volume (x forward, z down). (0, 0, 0):
    # at the COV with no moment, eq 2.71. A single line to the gondola is (0, 0, r_gc) = (0, 0, 1);
    # a bridle whose legs both stay taut pulls at its confluence point (docs/plant.md, "The tether's
    # attachment"). Elastic model only: the tether's length is measured to this point.
    attachment_body_m: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self):
        require("length_m", finite("length_m", self.length_m) > 0, "must be > 0", self.length_m)
        require("model", self.model in TETHER_MODELS, f"expected one of {', '.join(TETHER_MODELS)}", self.model)
        require("stiffness_n_per_m", finite("stiffness_n_per_m", self.stiffness_n_per_m) > 0, "must be > 0",
                self.stiffness_n_per_m)
        require("damping_ns_per_m", finite("damping_ns_per_m", self.damping_ns_per_m) >= 0, "must be >= 0",
                self.damping_ns_per_m)
        finite_triple("attachment_body_m", self.attachment_body_m)
        require("attachment_body_m", self.model == "elastic" or tuple(self.attachment_body_m) == (0.0, 0.0, 0.0),
                "must be [0, 0, 0] unless model is \"elastic\" (eq 2.66-2.69 act at the COV)",
                tuple(self.attachment_body_m))
