"""The points of a sweep: the full grid of its axes, or a sample of them, and each flight's key.

A point is one value per axis (in the spec's order) plus the linked keys' values; it is flown
once per seed. `flight_key` is the resume key: a hash of the point's values, the seed, the
duration and the scenario file's content, so a changed scenario or point is flown again and
nothing else is.

Sampling (`[sample]`): "random" draws each coordinate uniformly; "latin-hypercube" cuts each
axis into `count` equal strata and puts exactly one point in each, the strata's order shuffled
per axis (McKay, Beckman & Conover 1979). A range axis is sampled continuously in [from, to]; a
list axis's value is the stratum's share of the list (index floor(u * n)). numpy's PCG64
Generator seeded with `sample.seed`: the same spec gives the same points.
"""
from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass

from .spec import SweepSpec, _tidy

__all__ = ["Point", "Flight", "points_of", "flights_of", "flight_key"]


@dataclass(frozen=True)
class Point:
    index: int
    values: dict                  # axis key -> value, then linked key -> value

    def overrides(self) -> dict:
        return dict(self.values)


@dataclass(frozen=True)
class Flight:
    point: Point
    seed: int
    key: str


def _with_links(spec: SweepSpec, axis_values: dict) -> dict:
    values = dict(axis_values)
    for link in spec.links:
        values[link.key] = link.value(axis_values[link.axis])
    return values


def _unit_samples(spec: SweepSpec):
    import numpy as np
    s = spec.sample
    rng = np.random.default_rng(s.seed)
    n, d = s.count, len(spec.axes)
    if s.method == "random":
        return rng.random((n, d))
    u = np.empty((n, d))
    for j in range(d):
        u[:, j] = (rng.permutation(n) + rng.random(n)) / n
    return u


def points_of(spec: SweepSpec) -> list[Point]:
    """The grid (itertools.product of the axes, the last axis fastest) or the sample."""
    if spec.sample is None:
        combos = itertools.product(*(a.values for a in spec.axes))
        return [Point(i, _with_links(spec, dict(zip((a.key for a in spec.axes), c))))
                for i, c in enumerate(combos)]
    out = []
    for i, row in enumerate(_unit_samples(spec)):
        values = {}
        for axis, u in zip(spec.axes, row):
            u = float(u)
            if axis.is_range:
                values[axis.key] = _tidy(axis.low + u * (axis.high - axis.low))
            else:
                values[axis.key] = axis.values[min(int(u * len(axis.values)), len(axis.values) - 1)]
        out.append(Point(i, _with_links(spec, values)))
    return out


def flight_key(values: dict, seed: int, duration_s: float, scenario_sha256: str) -> str:
    text = json.dumps({"values": sorted(values.items()), "seed": seed, "duration_s": duration_s,
                       "scenario_sha256": scenario_sha256}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def flights_of(spec: SweepSpec, points: list[Point] | None = None) -> list[Flight]:
    """Every (point, seed), sorted by point then seed (the table's order)."""
    points = points_of(spec) if points is None else points
    sha = spec.scenario_sha256
    return [Flight(p, s, flight_key(p.values, s, spec.duration_s, sha))
            for p in points for s in spec.seeds]
