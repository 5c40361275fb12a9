"""`[report] least = AXIS`: for each combination of the other axes, the least value of AXIS at
which the station is held, in every seed, at that value and at every larger value flown (so a
lucky hold below a failing one does not count). DIR/least_AXIS.csv and plots/least_AXIS.png.

Each row of the table: the other axes' values, `least` (empty: no value flown holds), and at
that least value the mean over the seeds of the worst position error and of the saturation
seconds (motor, yaw, thrust): which limit the least actuator that holds is working against.
An error row counts as not held (nothing is known of that flight).
"""
from __future__ import annotations

import math
import pathlib

from .plots import levels_of, safe_name
from .results import write_table_csv
from .spec import SweepSpec

__all__ = ["least_table", "least_columns", "write_least_csv", "write_least", "plot_least", "AT_LEAST"]

AT_LEAST = ("position_error_max_m", "motor_saturated_s", "yaw_saturated_s", "thrust_saturated_s")


def least_columns(spec: SweepSpec) -> list[str]:
    others = [a.key for a in spec.axes if a.key != spec.least]
    return others + ["least", "values_flown", "values_held"] + [f"{m}_at_least" for m in AT_LEAST]


def least_table(spec: SweepSpec, rows: list[dict]) -> list[dict]:
    target = spec.least
    others = [a.key for a in spec.axes if a.key != target]
    groups: dict = {}
    for r in rows:
        g = groups.setdefault(tuple(r[k] for k in others), {})
        g.setdefault(r[target], []).append(r)
    out = []
    for combo, by_value in groups.items():
        values = sorted(by_value)
        holds = {v: all(r["status"] == "ok" and r["held"] for r in by_value[v]) for v in values}
        least = None
        for v in reversed(values):          # from the top down, while every one holds
            if not holds[v]:
                break
            least = v
        row = dict(zip(others, combo))
        row.update(least=least, values_flown=len(values), values_held=sum(holds.values()))
        for m in AT_LEAST:
            if least is None:
                row[f"{m}_at_least"] = None
            else:
                vals = [float(r[m]) for r in by_value[least]]
                row[f"{m}_at_least"] = sum(vals) / len(vals)
        out.append(row)
    return out


def write_least_csv(path, spec: SweepSpec, table: list[dict]) -> str:
    write_table_csv(path, least_columns(spec), table)
    return path.name


YAW_SATURATED_SHARE = 0.1      # a flight whose yaw moment was at its limit this share of its time


def plot_least(plt, path, spec: SweepSpec, rows: list[dict]) -> None:
    """One panel per combination of the axes after the first other one: every flight's verdict
    on (first other axis, AXIS), filled green where every seed held, red where not, a triangle
    where the yaw moment was at its limit for >= 10 % of the flight (in any seed), and the least
    value that holds as a line (a cross at the top where nothing flown holds)."""
    import numpy as np
    target = spec.least
    others = [a.key for a in spec.axes if a.key != target]
    if not others:
        others = [target]
    x_key, rest = others[0], others[1:]
    combos = list(dict.fromkeys(tuple(r[k] for k in rest) for r in rows))
    ncol = min(len(combos), 2)
    nrow = -(-len(combos) // ncol)
    fig, axs = plt.subplots(nrow, ncol, figsize=(6.5 * ncol, 4.2 * nrow), squeeze=False,
                            constrained_layout=True, sharey=True)
    table = least_table(spec, rows)
    ts, tl, ti = levels_of([r[target] for r in rows], True)
    xs, xl, xi = levels_of([r[x_key] for r in rows], spec.axis(x_key).kind == "number")
    top = ts[-1] + (ts[-1] - ts[0]) * 0.08 if len(ts) > 1 else ts[0] + 1
    for ax, combo in zip(axs.flat, combos):
        cells: dict = {}
        for r in rows:
            if tuple(r[k] for k in rest) == combo:
                cells.setdefault((r[x_key], r[target]), []).append(r)
        for (x, t), members in cells.items():
            held = all(m["status"] == "ok" and m["held"] for m in members)
            yaw = any(m["status"] == "ok" and m["yaw_saturated_s"] >= YAW_SATURATED_SHARE * m["simulated_s"]
                      for m in members)
            ax.plot(xs[xi(x)], ts[ti(t)], "^" if yaw else "o", markersize=9,
                    color="tab:green" if held else "tab:red", alpha=0.8)
        line = sorted((xs[xi(r[x_key])], r["least"]) for r in table if tuple(r[k] for k in rest) == combo)
        ax.plot([u for u, _ in line], [np.nan if v is None else ts[ti(v)] for _, v in line], "k-", lw=1.5)
        none = [u for u, v in line if v is None]
        ax.plot(none, [top] * len(none), "kx", markersize=9)
        ax.set_xticks(xs, xl)
        ax.set_yticks(ts, tl)
        ax.set_xlabel(x_key)
        ax.set_ylabel(target)
        ax.set_title(", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}"
                               for k, v in zip(rest, combo)) or spec.scenario_name, fontsize=9)
        ax.set_ylim(ts[0] - (top - ts[0]) * 0.06, top + (top - ts[0]) * 0.06)
    for ax in list(axs.flat)[len(combos):]:
        ax.set_visible(False)
    fig.suptitle(f"{spec.scenario_name}: green held (every seed), red not; triangle: yaw moment at "
                 f"its limit >= {YAW_SATURATED_SHARE:.0%} of the flight; line: the least {target} "
                 "held there and above (x: none)", fontsize=9)
    fig.savefig(path, dpi=90)
    plt.close(fig)


def write_least(out_dir, spec: SweepSpec, rows: list[dict]) -> str:
    """DIR/least_AXIS.csv; returns its name."""
    return write_least_csv(pathlib.Path(out_dir) / f"least_{safe_name(spec.least)}.csv", spec,
                           least_table(spec, rows))
