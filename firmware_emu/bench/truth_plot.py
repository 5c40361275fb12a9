"""`truth_vs_reference.png`: what the airship really did (the plant's truth) against the
references the ground station held, one figure of four panels: heading (with the wind's real
direction), position north and east (with the reference point), the ground track, and the
thrust the plant was given. The ground station's own plots (groundstation/flightlog/plots.py)
show what its sensors saw; this one shows what happened. It is drawn from truth.csv read back
(truth_record.read_truth_columns: one pass, 8 bytes a value), not from rows kept in memory."""
from __future__ import annotations

import math
import os
from array import array

import matplotlib

matplotlib.use("Agg")  # files only

import matplotlib.pyplot as plt  # noqa: E402

from groundstation.flightlog.plots import save_figure  # noqa: E402

from .truth_record import read_truth_columns  # noqa: E402

__all__ = ["plot_truth", "plot_truth_csv"]


def _unwrap_near(values, refs):
    """Headings shown within +-180 deg of their reference (or of the previous value), so a
    step through north is not drawn as a 360 deg jump."""
    out = array("d")
    prev = next((r for r in refs if not math.isnan(r)), 0.0)   # before any reference: near the first
    for v, r in zip(values, refs):
        centre = r if not math.isnan(r) else prev
        if centre is not None and not math.isnan(v):
            v = centre + (v - centre + 180.0) % 360.0 - 180.0
        out.append(v)
        prev = v if not math.isnan(v) else prev
    return out


def plot_truth_csv(csv_path: str | os.PathLike, path: str | os.PathLike, title: str = "") -> str:
    """truth.csv (TruthRecord's) drawn into `path`; returns the path written."""
    return plot_truth(read_truth_columns(csv_path), path, title)


def plot_truth(cols, path: str | os.PathLike, title: str = "") -> str:
    """cols: truth.csv's columns (read_truth_columns; NaN where a cell is empty). Returns the
    path written."""
    t = cols[0]
    fig, axes = plt.subplots(2, 2, figsize=(12, 8))
    ax = axes[0][0]
    ref = cols[5]
    ax.plot(t, _unwrap_near(cols[4], ref), label="heading (truth)", linewidth=1)
    ax.plot(t, ref, "--", label="reference in force", linewidth=1)
    wind = cols[8]
    if any(not math.isnan(w) for w in wind):
        ax.plot(t, _unwrap_near(wind, ref), ":", label="wind from (truth)", linewidth=1)
    ax.set_ylabel("deg")
    ax.set_title("Heading")
    ax = axes[0][1]
    ax.plot(t, cols[1], label="north (truth)", linewidth=1)
    ax.plot(t, cols[2], label="east (truth)", linewidth=1)
    ax.plot(t, cols[6], "--", label="reference north", linewidth=1)
    ax.plot(t, cols[7], "--", label="reference east", linewidth=1)
    ax.set_ylabel("m")
    ax.set_title("Position of the centre of volume")
    ax = axes[1][0]
    ax.plot(t, cols[10], label="motor 1 (port)", linewidth=1)
    ax.plot(t, cols[11], label="motor 2 (starboard)", linewidth=1)
    ax.set_ylabel("N")
    ax.set_title("Thrust applied to the plant")
    for a in (axes[0][0], axes[0][1], axes[1][0]):
        a.set_xlabel("t [s]")
        a.grid(True, alpha=0.3)
        a.legend(loc="best", fontsize=8)
    ax = axes[1][1]
    ax.plot(cols[2], cols[1], linewidth=1, label="track (truth)")
    last = next((i for i in range(len(cols[6]) - 1, -1, -1) if not math.isnan(cols[6][i])), None)
    if last is not None:     # the reference point in force at the end
        ax.plot([cols[7][last]], [cols[6][last]], "rx", markersize=10, label="reference point")
    ax.plot([0], [0], "k+", markersize=12, label="anchor")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.set_title("Ground track (north up)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    if title:
        fig.suptitle(title)
    save_figure(fig, os.fspath(path), 100)
    return os.fspath(path)
