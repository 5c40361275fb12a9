"""The bench: MCU + firmware + board devices + plant + radio + camera on one virtual clock,
the ground peer's slot, real-time pacing, pseudo-terminals, taps (docs/gondola.md).

By role (issue 11):
  kernel/    the simulation: Bench, scenario and [bench] parameters, lockstep, truth feed,
             lines, taps, faults, the trust audit, the pacer
  ends/      what it connects: the board (Board base, GondolaBoard), plant drivers, GPS
             sources, ptys and their disconnects, the ground peers
  outputs/   summary, truth files and plot, output paths, stop signals, run, serve
Each subpackage's __init__ lists its files.
"""
from firmware_emu.bench.kernel.bench import Bench, BoardContext, Wires
from firmware_emu.bench.kernel.scenario import Scenario, load_scenario, named_scenarios
from firmware_emu.bench.kernel.seeds import device_seed

__all__ = ["Bench", "BoardContext", "Wires", "Scenario", "load_scenario", "named_scenarios",
           "device_seed"]
