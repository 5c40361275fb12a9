"""The plant's floats are pinned to the bit: a speed-up must keep every expression tree.

The hashes (tests/plant/fingerprints.py: trajectories flown with a changing thrust and a truth at
two steps in three; the derivative on random states, also as numpy input) were taken at bfd6582,
the plant before its speed work (docs/plant.md, "Speed"), by running fingerprints.py in that
revision's tree, and taken again when issue 14 moved the plant on purpose (the yaw damping's terms
and defaults, the fins' normal force, Dryden's rotational gusts read by the plant: docs/plant.md
"Where the yaw damping comes from"). A change that must move the plant's numbers updates them in the commit that says
what moved and why.

The wind models and the fins call libm (cos, sin, exp, atan2): on another C library the last bits
could differ and these fail without a change of ours. `benchmarks/check_plant_identical.py REV`
compares against a revision on the same machine instead, for every scenario at full length.
"""
import pytest

from tests.plant.fingerprints import derivative_hash, trajectory_hash

TRAJECTORIES = {
    ("thesis-sim1", 0.02, 30.0): "bfeea921579a80a8",
    ("thesis-sim1", 0.05, 30.0): "93eba7057651963b",
    ("thesis-sim3-yaw", 0.02, 20.0): "f6e2a7038d10d6bb",
    ("thesis-random-3", 0.02, 20.0): "578e329376e8aabf",
    ("gusty-dryden-4", 0.02, 20.0): "edfbd0d57781798e",
}
DERIVATIVES = {
    ("thesis-sim2-2.5", ()): "f41e842fedc11c84",
    ("thesis-sim2-2.5", ('tether.model="thesis"', 'airship.added_mass_velocity="air"')): "6441de84510dbaca",
    ("thesis-sim2-2.5", ("airship.aero.fins=false", "airship.aero.axial_drag=false",
                         "airship.ground_contact=false")): "b4e407883ba8d114",
}


@pytest.mark.parametrize("name,step_s,duration_s", list(TRAJECTORIES))
def test_trajectory_is_the_same_to_the_bit(name, step_s, duration_s):
    assert trajectory_hash(name, step_s, duration_s)[:16] == TRAJECTORIES[name, step_s, duration_s]


@pytest.mark.parametrize("name,overrides", list(DERIVATIVES))
def test_derivative_is_the_same_to_the_bit(name, overrides):
    assert derivative_hash(name, overrides, n=300)[:16] == DERIVATIVES[name, overrides]
