"""Fingerprints of the plant's floats: a hash of a trajectory or of the derivative on random states,
each float packed as an IEEE double (so -0.0 and 0.0 differ).

Only the plant's public API is used, so the same functions fingerprint any revision's plant:
tests/plant/test_bit_identity.py pins hashes taken at bfd6582, and
benchmarks/check_plant_identical.py runs this file in a revision's tree and in the working tree.
"""
from __future__ import annotations

import hashlib
import math
import struct

import numpy as np

from plant.config import load_scenario, plant_from_scenario
from plant.dynamics.equations import make_derivative
from plant.simulate import prepare


def pack(h, values) -> None:
    for v in values:
        if isinstance(v, tuple):
            pack(h, v)
        elif isinstance(v, bool):
            h.update(b"T" if v else b"F")
        else:
            h.update(struct.pack("<d", v))


def trajectory_hash(scenario: str, step_s: float, duration_s: float | None = None) -> str:
    """The scenario flown for duration_s (default its own) with its thrust schedule plus an offset
    that changes every 5 steps, the truth asked at two steps in three and the same thrust set again
    every 11 steps (so the plant steps both with and without a truth before): every step's state
    and every truth's fields."""
    run = prepare(scenario, duration_s, step_s=step_s)
    p, thrust = run.plant, run.thrust
    h = hashlib.sha256()
    t1 = t2 = 0.0
    for k in range(math.floor(run.duration_s / step_s + 1e-9)):
        if k % 5 == 0:
            a, b = thrust.at(k * step_s + 1e-9 * step_s)
            off = ((k // 5) % 4) * 0.25 - 0.25
            t1, t2 = a + off, b - 0.5 * off
            p.set_thrust(t1, t2)
        if k % 3 != 2:
            tr = p.truth()
            pack(h, [getattr(tr, f) for f in sorted(tr.__dict__)])
        if k % 11 == 0:
            p.set_thrust(t1, t2)
        p.step()
        pack(h, p.state)
    return h.hexdigest()


def derivative_hash(scenario: str, overrides=(), n: int = 3000) -> str:
    """make_derivative of the scenario's parameters on n random states (positions about the
    tether's sphere and on the ground, quaternions on and off the unit sphere as RK4's stages
    are, speeds of 0.01, 1 and 10 m/s, some at u = 0 or v = w = 0, the singular cases) with random
    thrusts and winds: the derivative, its aux outputs, and the derivative of the same state as a
    numpy array (what solve_ivp passes)."""
    f = make_derivative(plant_from_scenario(load_scenario(scenario, list(overrides)), None).params)
    rng = np.random.default_rng(12345)
    h = hashlib.sha256()
    for i in range(n):
        scale = (0.01, 1.0, 10.0)[i % 3]
        pos = rng.normal(0.0, 12.0, 3)
        pos[2] = -abs(pos[2]) + rng.normal(0.0, 1.0) if i % 4 else rng.normal(0.0, 0.5)
        q = rng.normal(0.0, 1.0, 4)
        q = q / np.linalg.norm(q) if i % 5 else q
        vel = rng.normal(0.0, scale, 6)
        if i % 7 == 0:
            vel[0] = 0.0
        if i % 13 == 0:
            vel[1:3] = 0.0
        s = [*pos.tolist(), *q.tolist(), *vel.tolist()]
        t1, t2, wx, wy, wz = rng.normal(0.0, 2.0, 5).tolist()
        aux = {}
        pack(h, f(s, t1, t2, wx, wy, wz, aux=aux))
        pack(h, [aux["tether_tension_n"], aux["ground_normal_n"], aux["accel_body"]])
        pack(h, tuple(float(x) for x in f(np.array(s), t1, t2, wx, wy, wz)))
    return h.hexdigest()
