"""The plant's floats are pinned to the bit: a speed-up must keep every expression tree.

Each hash is of a trajectory (every step's state and every truth's fields, packed as IEEE doubles,
so -0.0 and 0.0 differ) flown with a thrust that changes every 5 steps and a truth asked at two
steps in three, or of the derivative on random states. They were taken at bfd6582, the plant
before its speed work (docs/plant.md, "Speed"). A change that must move the plant's numbers
updates them in the commit that says what moved and why.

The wind models and the fins call libm (cos, sin, exp, atan2): on another C library the last bits
could differ and these fail without a change of ours. `benchmarks/check_plant_identical.py REV`
compares against a revision on the same machine instead, for every scenario at full length.
"""
import hashlib
import math
import struct

import numpy as np
import pytest

from plant.config import load_scenario, plant_from_scenario
from plant.dynamics.equations import make_derivative
from plant.simulate import prepare


def _pack(h, values):
    for v in values:
        if isinstance(v, tuple):
            _pack(h, v)
        elif isinstance(v, bool):
            h.update(b"T" if v else b"F")
        else:
            h.update(struct.pack("<d", v))


def trajectory_hash(name: str, step_s: float, duration_s: float) -> str:
    run = prepare(name, duration_s, step_s=step_s)
    p, thrust = run.plant, run.thrust
    h = hashlib.sha256()
    t1 = t2 = 0.0
    for k in range(math.floor(duration_s / step_s + 1e-9)):
        if k % 5 == 0:
            a, b = thrust.at(k * step_s + 1e-9 * step_s)
            off = ((k // 5) % 4) * 0.25 - 0.25
            t1, t2 = a + off, b - 0.5 * off
            p.set_thrust(t1, t2)
        if k % 3 != 2:
            tr = p.truth()
            _pack(h, [getattr(tr, f) for f in sorted(tr.__dict__)])
        if k % 11 == 0:
            p.set_thrust(t1, t2)                 # the same thrust again
        p.step()
        _pack(h, p.state)
    return h.hexdigest()[:16]


def derivative_hash(name: str, overrides=()) -> str:
    f = make_derivative(plant_from_scenario(load_scenario(name, list(overrides)), None).params)
    rng = np.random.default_rng(7)
    h = hashlib.sha256()
    for i in range(400):
        s = rng.normal(0.0, 1.0, 13) * [12, 12, 12, 1, 1, 1, 1, 3, 3, 3, 1, 1, 1] + [0, 0, -20, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
        if i % 7 == 0:
            s[7:10] = 0.0
        aux = {}
        _pack(h, f(s.tolist(), *rng.normal(0.0, 2.0, 5).tolist(), aux=aux))
        _pack(h, [aux["tether_tension_n"], aux["ground_normal_n"], aux["accel_body"]])
    return h.hexdigest()[:16]


TRAJECTORIES = {
    ("thesis-sim1", 0.02, 30.0): "1a16a071c862482b",
    ("thesis-sim1", 0.05, 30.0): "bacc41120521a138",
    ("thesis-sim3-yaw", 0.02, 20.0): "ebbc2227a1fdbd6c",
    ("thesis-random-3", 0.02, 20.0): "299fcc2e0dd6447f",
    ("gusty-dryden-4", 0.02, 20.0): "ffc621b5a49b07e6",
}
DERIVATIVES = {
    ("thesis-sim2-2.5", ()): "27c590c64743d157",
    ("thesis-sim2-2.5", ('tether.model="thesis"', 'airship.added_mass_velocity="air"')): "c9eb002156058e7f",
    ("thesis-sim2-2.5", ("airship.aero.fins=false", "airship.aero.axial_drag=false",
                         "airship.ground_contact=false")): "5494b8487389e32e",
}


@pytest.mark.parametrize("name,step_s,duration_s", list(TRAJECTORIES))
def test_trajectory_is_the_same_to_the_bit(name, step_s, duration_s):
    assert trajectory_hash(name, step_s, duration_s) == TRAJECTORIES[name, step_s, duration_s]


@pytest.mark.parametrize("name,overrides", list(DERIVATIVES))
def test_derivative_is_the_same_to_the_bit(name, overrides):
    assert derivative_hash(name, overrides) == DERIVATIVES[name, overrides]
