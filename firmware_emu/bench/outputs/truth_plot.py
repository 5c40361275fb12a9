"""`truth_vs_reference.png`: what the airship really did (the plant's truth) against the
references the ground station held, one figure of four panels: heading (with the wind's real
direction), position north and east (with the reference point), the ground track, and the
thrust the plant was given. The ground station's own plots (groundstation/flightlog/plots.py)
show what its sensors saw; this one shows what happened. It is drawn from truth.csv read back
row by row (truth_record.read_truth_rows) into the plots' bounded min/max envelopes
(groundstation/flightlog/envelope.py: every row for up to 16 384 rows, 27 min of the 10 Hz
truth; past that at most 4096 buckets a line), so its memory does not grow with the flight."""
from __future__ import annotations

import math
import os

import matplotlib

matplotlib.use("Agg")  # files only

import matplotlib.pyplot as plt  # noqa: E402

from groundstation.flightlog.envelope import Envelope  # noqa: E402
from groundstation.flightlog.plots import save_figure  # noqa: E402

from firmware_emu.bench.outputs.truth_record import read_truth_rows  # noqa: E402

__all__ = ["plot_truth", "plot_truth_csv"]

# truth.csv's columns (TRUTH_HEADER order)
T, NORTH, EAST, HEADING, HEADING_REF, REF_NORTH, REF_EAST, WIND_FROM = 0, 1, 2, 4, 5, 6, 7, 8
MOTOR1, MOTOR2 = 10, 11


class _UnwrapNear:
    """Headings shown within +-180 deg of their reference (or of the previous value), so a
    step through north is not drawn as a 360 deg jump; one value at a time. Before any
    reference: near the series' first reference (`first_ref`, 0 if it has none)."""

    def __init__(self, first_ref: float):
        self.prev = first_ref

    def __call__(self, v: float, r: float) -> float:
        centre = r if not math.isnan(r) else self.prev
        if not math.isnan(v):
            v = centre + (v - centre + 180.0) % 360.0 - 180.0
            self.prev = v
        return v


def plot_truth_csv(csv_path: str | os.PathLike, path: str | os.PathLike, title: str = "") -> str:
    """truth.csv (TruthRecord's) drawn into `path`; returns the path written. Two passes over
    the file: the first only as far as its first reference (where the headings are unwrapped
    about before any reference is in force)."""
    first_ref = next((r[HEADING_REF] for r in read_truth_rows(csv_path)
                      if not math.isnan(r[HEADING_REF])), 0.0)
    return plot_truth(read_truth_rows(csv_path), path, first_ref, title)


def plot_truth(rows, path: str | os.PathLike, first_ref: float, title: str = "") -> str:
    """rows: truth.csv's rows (read_truth_rows: TRUTH_HEADER order, NaN where a cell is empty),
    read once, none kept. first_ref: the rows' first heading reference (0 if none), what the
    headings before it are shown near. Returns the path written."""
    heading, wind_from = _UnwrapNear(first_ref), _UnwrapNear(first_ref)
    drawn = {name: Envelope() for name in ("heading", "ref", "wind", "north", "east",
                                           "ref_north", "ref_east", "motor1", "motor2")}
    track = Envelope(2)                        # (east, north) against time
    any_wind = False
    reference_point = None                     # (east, north) of the last reference in force
    puts = [(drawn[name].add, col) for name, col in (
        ("north", NORTH), ("east", EAST), ("ref", HEADING_REF), ("ref_north", REF_NORTH),
        ("ref_east", REF_EAST), ("motor1", MOTOR1), ("motor2", MOTOR2))]
    for r in rows:
        t, ref = r[T], r[HEADING_REF]
        drawn["heading"].add(t, heading(r[HEADING], ref))
        for put, col in puts:
            put(t, r[col])
        wind = r[WIND_FROM]
        drawn["wind"].add(t, wind_from(wind, ref))
        any_wind = any_wind or not math.isnan(wind)
        track.add(t, r[EAST], r[NORTH])
        if not math.isnan(r[REF_NORTH]):
            reference_point = (r[REF_EAST], r[REF_NORTH])

    def line(name):
        t, (v,) = drawn[name].drawn()
        return t, v

    fig, axes = plt.subplots(2, 2, figsize=(12, 8))
    ax = axes[0][0]
    ax.plot(*line("heading"), label="heading (truth)", linewidth=1)
    ax.plot(*line("ref"), "--", label="reference in force", linewidth=1)
    if any_wind:
        ax.plot(*line("wind"), ":", label="wind from (truth)", linewidth=1)
    ax.set_ylabel("deg")
    ax.set_title("Heading")
    ax = axes[0][1]
    ax.plot(*line("north"), label="north (truth)", linewidth=1)
    ax.plot(*line("east"), label="east (truth)", linewidth=1)
    ax.plot(*line("ref_north"), "--", label="reference north", linewidth=1)
    ax.plot(*line("ref_east"), "--", label="reference east", linewidth=1)
    ax.set_ylabel("m")
    ax.set_title("Position of the centre of volume")
    ax = axes[1][0]
    ax.plot(*line("motor1"), label="motor 1 (port)", linewidth=1)
    ax.plot(*line("motor2"), label="motor 2 (starboard)", linewidth=1)
    ax.set_ylabel("N")
    ax.set_title("Thrust applied to the plant")
    for a in (axes[0][0], axes[0][1], axes[1][0]):
        a.set_xlabel("t [s]")
        a.grid(True, alpha=0.3)
        a.legend(loc="best", fontsize=8)
    ax = axes[1][1]
    _, (east, north) = track.drawn()
    ax.plot(east, north, linewidth=1, label="track (truth)")
    if reference_point is not None:     # the reference point in force at the end
        ax.plot([reference_point[0]], [reference_point[1]], "rx", markersize=10,
                label="reference point")
    ax.plot([0], [0], "k+", markersize=12, label="anchor")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_title("Ground track (north up)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    if title:
        fig.suptitle(title)
    decimated = not (track.exact and all(e.exact for e in drawn.values()))
    save_figure(fig, os.fspath(path), 100, decimated=decimated)
    return os.fspath(path)
