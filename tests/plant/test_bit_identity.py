"""The plant's floats are pinned to the bit: a speed-up must keep every expression tree.

The hashes (tests/plant/fingerprints.py: trajectories flown with a changing thrust and a truth at
two steps in three; the derivative on random states, also as numpy input) were taken at bfd6582,
the plant before its speed work (docs/plant.md, "Speed"), by running fingerprints.py in that
revision's tree. A change that must move the plant's numbers updates them in the commit that says
what moved and why.

The wind models and the fins call libm (cos, sin, exp, atan2): on another C library the last bits
could differ and these fail without a change of ours. `benchmarks/check_plant_identical.py REV`
compares against a revision on the same machine instead, for every scenario at full length.
"""
import pytest

from tests.plant.fingerprints import derivative_hash, trajectory_hash

TRAJECTORIES = {
    ("thesis-sim1", 0.02, 30.0): "1a16a071c862482b",
    ("thesis-sim1", 0.05, 30.0): "bacc41120521a138",
    ("thesis-sim3-yaw", 0.02, 20.0): "ebbc2227a1fdbd6c",
    ("thesis-random-3", 0.02, 20.0): "299fcc2e0dd6447f",
    ("gusty-dryden-4", 0.02, 20.0): "ffc621b5a49b07e6",
}
DERIVATIVES = {
    ("thesis-sim2-2.5", ()): "5917b20824b2cc8d",
    ("thesis-sim2-2.5", ('tether.model="thesis"', 'airship.added_mass_velocity="air"')): "d011087a15d2e044",
    ("thesis-sim2-2.5", ("airship.aero.fins=false", "airship.aero.axial_drag=false",
                         "airship.ground_contact=false")): "5b8ba3dd311d5d58",
}


@pytest.mark.parametrize("name,step_s,duration_s", list(TRAJECTORIES))
def test_trajectory_is_the_same_to_the_bit(name, step_s, duration_s):
    assert trajectory_hash(name, step_s, duration_s)[:16] == TRAJECTORIES[name, step_s, duration_s]


@pytest.mark.parametrize("name,overrides", list(DERIVATIVES))
def test_derivative_is_the_same_to_the_bit(name, overrides):
    assert derivative_hash(name, overrides, n=300)[:16] == DERIVATIVES[name, overrides]
