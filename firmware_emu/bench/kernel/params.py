"""`[bench]`: how the bench runs a scenario (not the hardware; see docs/gondola.md).

    [bench]
    plant_step_s = 0.02          # lockstep step: a whole number of cycles (20 ms = 147456 at 7.3728 MHz)
    truth = "interpolated"       # what sensors see between plant steps: "interpolated" or "held"
    peer_slice_s = 0.01          # the in-process ground peer reads its lines every 10 ms

Bounds: plant_step_s 0.0001..1 s (the plant's own, plant/config/bounds.py); peer_slice_s
0.0001..0.1 s: a slice is the latency of everything the peer does, and 0.1 s is the ground
station's fastest deadline (its 10 Hz MOTORS repeat); below 0.1 ms (about one radio byte at
115200 baud) a slice costs time and shows nothing finer.
"""
from __future__ import annotations

from dataclasses import dataclass

from plant.config import ScenarioError
from plant.config.bounds import check_bounded, check_step
from plant.config.fields import build

from firmware_emu.bench.kernel.truth_feed import TRUTH_MODES

__all__ = ["BenchParams", "bench_params_from_table", "MIN_PEER_SLICE_S", "MAX_PEER_SLICE_S"]

MIN_PEER_SLICE_S = 1e-4
MAX_PEER_SLICE_S = 0.1


@dataclass(frozen=True)
class BenchParams:
    plant_step_s: float = 0.02
    truth: str = "interpolated"
    peer_slice_s: float = 0.01


def bench_params_from_table(table: dict) -> BenchParams:
    p = build(BenchParams, table, "bench")
    check_step("bench.plant_step_s", p.plant_step_s)
    check_bounded("bench.peer_slice_s", p.peer_slice_s, MIN_PEER_SLICE_S, MAX_PEER_SLICE_S)
    if p.truth not in TRUTH_MODES:
        raise ScenarioError(f"bench.truth: expected one of {', '.join(TRUTH_MODES)}, got \"{p.truth}\"")
    return p
