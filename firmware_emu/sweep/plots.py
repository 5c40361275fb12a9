"""DIR/plots/ of a sweep (matplotlib, Agg):

- `envelope_A__B.png` for each pair of axes (A, B): the fraction of flights held in each cell
  of A x B (over every seed and every other axis's values), and the worst position error
  there, with the held boundary (the cell edges between cells held in at least half their
  flights and the others) drawn on both;
- `metrics_vs_A.png` for each axis A: every metric (and held) of every ok flight against A,
  with the mean at each value;
- with `[report] least = AXIS`: `least_AXIS.png`, a panel per combination of the axes after
  the first other one: each flight's verdict on (that axis, AXIS) and the least value that
  holds (least.py; DIR/least_AXIS.csv holds its numbers).

A numeric axis with more than MAX_LEVELS distinct values (a sampled one) is cut into BINS
equal bins; other axes keep their values as they are (strings and booleans in order of
first appearance).
"""
from __future__ import annotations

import itertools
import math
import pathlib

from .metrics import NUMERIC_METRICS
from .spec import SweepSpec

__all__ = ["write_plots", "levels_of", "safe_name", "MAX_LEVELS", "BINS"]

MAX_LEVELS = 12
BINS = 8


def levels_of(values: list, numeric: bool):
    """(centres, labels, index(v)) of an axis's values as a map cuts them."""
    distinct = list(dict.fromkeys(values))
    if numeric:
        distinct = sorted(distinct)
        if len(distinct) > MAX_LEVELS:
            lo, hi = distinct[0], distinct[-1]
            width = (hi - lo) / BINS
            centres = [lo + (i + 0.5) * width for i in range(BINS)]
            return centres, [f"{c:.3g}" for c in centres], \
                lambda v: min(int((v - lo) / width), BINS - 1)
        where = {v: i for i, v in enumerate(distinct)}
        return [float(v) for v in distinct], [f"{v:g}" for v in distinct], where.__getitem__
    where = {v: i for i, v in enumerate(distinct)}
    return list(range(len(distinct))), [str(v) for v in distinct], where.__getitem__


def _edges(centres: list[float]) -> list[float]:
    if len(centres) == 1:
        return [centres[0] - 0.5, centres[0] + 0.5]
    mids = [(a + b) / 2 for a, b in zip(centres, centres[1:])]
    return [2 * centres[0] - mids[0]] + mids + [2 * centres[-1] - mids[-1]]


def safe_name(key: str) -> str:
    return "".join(c if c.isalnum() or c in "._-" else "_" for c in key)


def _axis_levels(spec: SweepSpec, rows: list[dict], key: str):
    axis = spec.axis(key)
    return levels_of([r[key] for r in rows], axis.kind == "number")


def _boundary(ax, x_edges, y_edges, frac) -> None:
    """The held boundary: the cell edges between cells held in at least half their flights and
    cells held in fewer (or not flown)."""
    import numpy as np
    held = np.nan_to_num(frac, nan=0.0) >= 0.5
    ny, nx = held.shape
    for i in range(ny):
        for j in range(nx):
            if j + 1 < nx and held[i, j] != held[i, j + 1]:
                ax.plot([x_edges[j + 1]] * 2, [y_edges[i], y_edges[i + 1]], "k-", lw=2.5)
            if i + 1 < ny and held[i, j] != held[i + 1, j]:
                ax.plot([x_edges[j], x_edges[j + 1]], [y_edges[i + 1]] * 2, "k-", lw=2.5)


def _envelope(plt, spec, rows, a, b, path):
    import numpy as np
    xs, xl, xi = _axis_levels(spec, rows, a)
    ys, yl, yi = _axis_levels(spec, rows, b)
    held = np.zeros((len(ys), len(xs)))
    count = np.zeros((len(ys), len(xs)))
    worst = np.full((len(ys), len(xs)), -np.inf)
    for r in rows:
        if r["status"] != "ok":
            continue
        i, j = yi(r[b]), xi(r[a])
        count[i, j] += 1
        held[i, j] += bool(r["held"])
        e = r["position_error_max_m"]
        if not math.isnan(e):
            worst[i, j] = max(worst[i, j], e)
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = np.where(count > 0, held / np.maximum(count, 1), np.nan)
    worst[~np.isfinite(worst)] = np.nan
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.8), constrained_layout=True)
    panels = ((frac, "fraction held", "RdYlGn", 0.0, 1.0),
              (worst, "worst position error [m]", "viridis", None, None))
    for ax, (z, label, cmap, vmin, vmax) in zip(axs, panels):
        mesh = ax.pcolormesh(_edges(xs), _edges(ys), np.ma.masked_invalid(z), cmap=cmap,
                             vmin=vmin, vmax=vmax, shading="flat")
        fig.colorbar(mesh, ax=ax, label=label)
        _boundary(ax, _edges(xs), _edges(ys), frac)
        ax.set_xticks(xs, xl, rotation=45 if len(xs) > 6 else 0)
        ax.set_yticks(ys, yl)
        ax.set_xlabel(a)
        ax.set_ylabel(b)
        ax.set_title(label + " (black: the held boundary, >= 1/2 held inside)", fontsize=10)
    fig.suptitle(f"{spec.scenario_name}: over every seed and the other axes", fontsize=10)
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _metrics_vs(plt, spec, rows, a, path):
    xs, xl, xi = _axis_levels(spec, rows, a)
    ok = [r for r in rows if r["status"] == "ok"]
    names = list(NUMERIC_METRICS) + ["held"]
    ncol = 4
    nrow = math.ceil(len(names) / ncol)
    fig, axs = plt.subplots(nrow, ncol, figsize=(4 * ncol, 2.8 * nrow), constrained_layout=True,
                            squeeze=False)
    for ax, name in itertools.zip_longest(axs.flat, names):
        if name is None:
            ax.set_visible(False)
            continue
        x = [xs[xi(r[a])] for r in ok]
        y = [float(r[name]) for r in ok]
        ax.plot(x, y, ".", alpha=0.4, color="tab:blue")
        means = []
        for c in xs:
            vals = [v for u, v in zip(x, y) if u == c and not math.isnan(v)]
            means.append(sum(vals) / len(vals) if vals else math.nan)
        ax.plot(xs, means, "-", color="tab:red", label="mean")
        ax.set_title(name, fontsize=9)
        ax.set_xticks(xs, xl, fontsize=7, rotation=45 if len(xs) > 6 else 0)
        ax.tick_params(axis="y", labelsize=7)
    fig.suptitle(f"{spec.scenario_name}: each metric against {a} (dots: flights; red: mean)", fontsize=10)
    fig.savefig(path, dpi=80)
    plt.close(fig)


def write_plots(plots_dir, spec: SweepSpec, rows: list[dict]) -> list[str]:
    """Every plot of the table `rows` (results.table_rows); returns the file names."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    d = pathlib.Path(plots_dir)
    d.mkdir(parents=True, exist_ok=True)
    for old in d.glob("*.png"):
        old.unlink()
    if not any(r["status"] == "ok" for r in rows):
        return []
    names = []
    keys = [a.key for a in spec.axes]
    for a, b in itertools.combinations(keys, 2):
        name = f"envelope_{safe_name(a)}__{safe_name(b)}.png"
        _envelope(plt, spec, rows, a, b, d / name)
        names.append(name)
    for a in keys:
        name = f"metrics_vs_{safe_name(a)}.png"
        _metrics_vs(plt, spec, rows, a, d / name)
        names.append(name)
    if spec.least is not None:
        from .least import plot_least
        name = f"least_{safe_name(spec.least)}.png"
        plot_least(plt, d / name, spec, rows)
        names.append(name)
    return names
