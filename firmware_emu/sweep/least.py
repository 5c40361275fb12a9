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


def plot_least(plt, path, spec: SweepSpec, table: list[dict]) -> None:
    """The least value against the first other axis, one line per combination of the rest;
    a cross at the top where nothing flown holds."""
    target = spec.least
    others = [a.key for a in spec.axes if a.key != target]
    top = spec.axis(target).high if spec.axis(target).is_range else max(spec.axis(target).values)
    fig, ax = plt.subplots(figsize=(8, 5), constrained_layout=True)
    if not others:
        ax.axhline(math.nan if table[0]["least"] is None else table[0]["least"])
    else:
        x_key, rest = others[0], others[1:]
        numeric = spec.axis(x_key).kind == "number"
        xs, xl, xi = levels_of([r[x_key] for r in table], numeric)
        lines: dict = {}
        for r in table:
            lines.setdefault(tuple(r[k] for k in rest), []).append(r)
        for combo, members in lines.items():
            members.sort(key=lambda r: xs[xi(r[x_key])])
            label = ", ".join(f"{k} = {v}" for k, v in zip(rest, combo)) or target
            x = [xs[xi(r[x_key])] for r in members]
            y = [math.nan if r["least"] is None else r["least"] for r in members]
            (line,) = ax.plot(x, y, "o-", label=label)
            none = [u for u, r in zip(x, members) if r["least"] is None]
            if none:
                ax.plot(none, [top * 1.05] * len(none), "x", color=line.get_color(), markersize=9)
        ax.set_xticks(xs, xl)
        ax.set_xlabel(x_key)
        ax.legend(fontsize=8)
    ax.axhline(top, color="grey", lw=0.8, ls=":")
    ax.set_ylabel(f"least {target} that holds")
    ax.set_title(f"{spec.scenario_name}: least {target} held in every seed at it and above "
                 f"(x at the top: none flown holds)", fontsize=9)
    fig.savefig(path, dpi=90)
    plt.close(fig)


def write_least(out_dir, spec: SweepSpec, rows: list[dict]) -> str:
    """DIR/least_AXIS.csv; returns its name."""
    return write_least_csv(pathlib.Path(out_dir) / f"least_{safe_name(spec.least)}.csv", spec,
                           least_table(spec, rows))
