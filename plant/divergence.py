"""When a flight has stopped being one: the plant's state is not finite, or beyond what its model
describes. One rule for `python -m plant simulate` and for the rig's lockstep (firmware_emu).

    if not is_physical(truth, airship.length_m):
        raise PlantDiverged(truth.t_s, step_s)          # "... reduce --step ..."

Chapter 2's aerodynamics are incompressible: a body speed, or a hull-tip speed |omega| L/2,
beyond the speed of sound is no flight of this model but a numerical divergence (a fixed-step
RK4 run past its stable step). A state on its way to overflowing passes through such speeds
first, so the rule also stops the devices fed from it before they turn an absurd but finite
speed into absurd work (a cup anemometer pulsing 10^12 times in 20 ms).
"""
from __future__ import annotations

import math

__all__ = ["SPEED_OF_SOUND_MPS", "LARGEST_STABLE_STEP_S", "PlantDiverged", "is_physical"]

SPEED_OF_SOUND_MPS = 340.0
LARGEST_STABLE_STEP_S = 0.45    # measured over every named scenario (docs/plant.md "The integrator and its step")


class PlantDiverged(FloatingPointError):
    """The run blew up: its state is not finite or not physical (SPEED_OF_SOUND_MPS).
    `step_option`: what sets the step where it was flown (`--step`, `bench.plant_step_s`)."""

    def __init__(self, t_s: float, step_s: float, step_option: str = "--step"):
        self.t_s, self.step_s = t_s, step_s
        super().__init__(f"plant diverged at t = {t_s:.3f} s with a {step_s:g} s step; reduce "
                         f"{step_option} (every named scenario is stable up to "
                         f"{LARGEST_STABLE_STEP_S:g} s, docs/plant.md)")


def is_physical(truth, length_m: float) -> bool:
    """Body speed and hull-tip speed both below the speed of sound (False for NaN too)."""
    u, v, w = truth.velocity_body_mps
    return (math.sqrt(u * u + v * v + w * w) < SPEED_OF_SOUND_MPS
            and max(map(abs, truth.rates_body_rps)) * (0.5 * length_m) < SPEED_OF_SOUND_MPS)
