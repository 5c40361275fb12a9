"""Per-device seeds derived from the scenario's seed and the device's name.

numpy's SeedSequence hashes its entropy with a fixed, documented algorithm, so the seed of
("gyro", 7) is the same on every run, machine and Python version (Python's hash() is salted per
process and would not be). The name enters as its UTF-8 bytes.
"""
from __future__ import annotations

import numpy as np

__all__ = ["device_seed"]


def device_seed(scenario_seed: int, name: str) -> int:
    """A 63-bit seed for the device `name` in a scenario seeded with `scenario_seed`."""
    if isinstance(scenario_seed, bool) or not isinstance(scenario_seed, int) or scenario_seed < 0:
        raise ValueError(f"scenario_seed: expected a non-negative integer, got {scenario_seed!r}")
    if not isinstance(name, str) or not name:
        raise ValueError(f"name: expected a non-empty string, got {name!r}")
    words = np.random.SeedSequence([scenario_seed, *name.encode("utf-8")]).generate_state(2, np.uint32)
    return (int(words[0]) << 31) ^ int(words[1])
