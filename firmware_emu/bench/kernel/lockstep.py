"""Lockstep: the plant advances in fixed steps, as one scheduler event per step.

The step is `step_cycles` instruction cycles (default 20 ms = 147456 cycles at Fcy 7.3728 MHz,
the plant's step_s and the firmware's T1 tick). At the event for t_k the ESCs' thrust at that
instant is sampled and held over [t_k, t_k+1] (the plant's set_thrust: a zero-order hold, as the
thesis's own simulations drive the motors), and the plant is advanced to t_k+1 at once. The truth
of the whole interval is therefore known while the MCU runs through it (see truth_feed.py for
what the devices see in between). The first interval is computed at start(), before any device
can ask, with the thrust of t_0.

Per step the recorders (e.g. the summary's error statistics) get `(truth_k)`, the plant's sample
at the step instant; they see every sample exactly once, in order.

Each sample is checked as it arrives, before any device sees the interval it ends: one that is
not physical (plant/divergence.py: a body or hull-tip speed past the speed of sound, or not
finite) raises plant.divergence.PlantDiverged naming bench.plant_step_s. With `hull_length_m`
None (a bare lockstep in a test) nothing is checked.
"""
from __future__ import annotations

from typing import Callable

from plant.divergence import PlantDiverged, is_physical

from firmware_emu.mcu.scheduler import PRIO_PERIPHERAL

from firmware_emu.bench.kernel.truth_feed import TruthFeed

__all__ = ["Lockstep", "step_cycles_for"]


def step_cycles_for(step_s: float, fcy_hz: int, label: str = "bench.plant_step_s") -> int:
    """The step as a whole number of cycles, or ValueError naming `label`."""
    cycles = step_s * fcy_hz
    n = round(cycles)
    if n < 1 or abs(cycles - n) > 1e-6:
        raise ValueError(f"{label}: {step_s} s is {cycles:.3f} cycles at Fcy {fcy_hz} Hz; "
                         "it must be a whole number of cycles")
    return n


class Lockstep:
    def __init__(self, sched, fcy_hz: int, plant, step_s: float, feed: TruthFeed,
                 thrust: Callable[[float], tuple[float, float]], hull_length_m: float | None = None):
        """`plant`: a driver with `step(t_target_s, m1_n, m2_n) -> Truth`; `thrust(t_s)`: the
        two ESCs' thrust (N) at t_s; `hull_length_m`: the airship's, for the divergence check."""
        self.sched = sched
        self.fcy_hz = fcy_hz
        self.plant = plant
        self.step_s = step_s
        self.step_cycles = step_cycles_for(step_s, fcy_hz)
        self.feed = feed
        self.thrust = thrust
        self.recorders: list[Callable] = []
        self.hull_length_m = hull_length_m
        self.k = 0                  # index of the interval [t_k, t_k+1] the MCU is in
        self.origin_cycle = 0
        self._event = None
        self._cb = self._on_step

    def t_of(self, k: int) -> float:
        return k * self.step_cycles / self.fcy_hz

    def start(self) -> None:
        """Sample truth(t_0) and compute the first interval; schedule the step events."""
        self.origin_cycle = self.sched.now
        if self.origin_cycle != 0:
            raise ValueError("Lockstep.start: the plant starts with virtual time at cycle 0")
        t0 = self.t_of(0)
        first = self._checked(self.plant.step(t0, 0.0, 0.0))
        self.feed.push(first)
        for r in self.recorders:
            r(first)
        m1, m2 = self.thrust(t0)
        self.feed.push(self._checked(self.plant.step(self.t_of(1), m1, m2)))
        self.k = 0
        self._event = self.sched.at(self.step_cycles, self._cb, PRIO_PERIPHERAL)

    def _on_step(self) -> None:
        self.k += 1
        k = self.k
        truth_k = self.feed.newest
        for r in self.recorders:
            r(truth_k)
        t_k = self.t_of(k)
        m1, m2 = self.thrust(t_k)
        self.feed.push(self._checked(self.plant.step(self.t_of(k + 1), m1, m2)))
        self._event = self.sched.at((k + 1) * self.step_cycles, self._cb, PRIO_PERIPHERAL)

    def _checked(self, truth):
        if self.hull_length_m is not None and not is_physical(truth, self.hull_length_m):
            raise PlantDiverged(truth.t_s, self.step_s, "bench.plant_step_s")
        return truth
