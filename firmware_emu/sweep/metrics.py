"""What a sweep records of each flight: the metrics (columns of results.csv) and how each is
read from the flight's summary (firmware_emu/bench/outputs/summary.py, bench.summary) or from the
saturation record the sweep keeps during the flight (flight.py).

| metric | from |
|---|---|
| position_error_rms_m, _max_m | summary errors.position_m rms, max_abs (horizontal distance of the centre of volume from the reference point, every plant step, the whole flight) |
| heading_error_rms_deg, _max_deg | errors.heading_deg rms, max_abs (reference - heading, wrapped) |
| heading_vs_wind_rms_deg, _max_deg | errors.heading_vs_wind_deg (the real wind's from-direction - heading) |
| position_error_final_m | errors.position_m final |
| position_error_rms_settled_m, _max_settled_m, heading_error_rms_settled_deg, _max_settled_deg | the same over the samples from `[summary] settle_after_s` on (after_settling): what is held once the onset is over |
| motor_saturated_s | seconds in which the ground station commanded either motor at +-100 % |
| yaw_saturated_s | seconds in which the heading controller's u1 was at its limit (max_yaw_moment_nm) |
| thrust_saturated_s | seconds in which the position controller's u2 was at its limit (the motors' forward or reverse force) |
| packets_lost | packets the receivers' counters say never arrived: radio-down (IMU sequence) and camera (TRACK counter) at the ground |
| packets_bad | packets rejected by a receiver's checks: radio-down and camera at the ground, radio-up at the firmware |
| corrupt_packets_accepted | trust.*.accepted_corrupt, both radio directions (the audit: accepted packets that were never sent) |
| simulated_s | virtual seconds flown |

NaN where a figure does not exist (no reference held: a controller off). `held` is computed from
the spec's criteria (results.py): every criterion's metric <= its bound (NaN: not held).
"""
from __future__ import annotations

import math

__all__ = ["METRICS", "NUMERIC_METRICS", "INTEGER_METRICS", "metrics_from_summary", "held"]

NAN = math.nan

# (name, "float" | "int")
METRICS = (
    ("position_error_rms_m", "float"),
    ("position_error_max_m", "float"),
    ("position_error_final_m", "float"),
    ("heading_error_rms_deg", "float"),
    ("heading_error_max_deg", "float"),
    ("position_error_rms_settled_m", "float"),
    ("position_error_max_settled_m", "float"),
    ("heading_error_rms_settled_deg", "float"),
    ("heading_error_max_settled_deg", "float"),
    ("heading_vs_wind_rms_deg", "float"),
    ("heading_vs_wind_max_deg", "float"),
    ("motor_saturated_s", "float"),
    ("yaw_saturated_s", "float"),
    ("thrust_saturated_s", "float"),
    ("packets_lost", "int"),
    ("packets_bad", "int"),
    ("corrupt_packets_accepted", "int"),
    ("simulated_s", "float"),
)
NUMERIC_METRICS = tuple(name for name, _ in METRICS)
INTEGER_METRICS = tuple(name for name, kind in METRICS if kind == "int")


def _stat(errors: dict, key: str, field: str, settled: bool = False) -> float:
    d = errors.get(key)
    if d is not None and settled:
        d = d.get("after_settling")
    return NAN if d is None else float(d[field])


def metrics_from_summary(summary: dict, saturated_s: dict) -> dict:
    """The metrics of one flight from its summary and the saturation seconds
    ({"motor": s, "yaw": s, "thrust": s})."""
    e = summary["errors"]
    links = summary["links"]
    down = links["radio-down"].get("peer") or {}
    cam = links["camera"].get("peer") or {}
    up = links["radio-up"].get("firmware") or {}
    trust = summary.get("trust") or {}
    return {
        "position_error_rms_m": _stat(e, "position_m", "rms"),
        "position_error_max_m": _stat(e, "position_m", "max_abs"),
        "position_error_final_m": _stat(e, "position_m", "final"),
        "heading_error_rms_deg": _stat(e, "heading_deg", "rms"),
        "heading_error_max_deg": _stat(e, "heading_deg", "max_abs"),
        "position_error_rms_settled_m": _stat(e, "position_m", "rms", True),
        "position_error_max_settled_m": _stat(e, "position_m", "max_abs", True),
        "heading_error_rms_settled_deg": _stat(e, "heading_deg", "rms", True),
        "heading_error_max_settled_deg": _stat(e, "heading_deg", "max_abs", True),
        "heading_vs_wind_rms_deg": _stat(e, "heading_vs_wind_deg", "rms"),
        "heading_vs_wind_max_deg": _stat(e, "heading_vs_wind_deg", "max_abs"),
        "motor_saturated_s": float(saturated_s["motor"]),
        "yaw_saturated_s": float(saturated_s["yaw"]),
        "thrust_saturated_s": float(saturated_s["thrust"]),
        "packets_lost": int(down.get("missed_packets", 0) + cam.get("missed_packets", 0)),
        "packets_bad": int(down.get("bad", 0) + cam.get("bad", 0) + up.get("bad", 0)),
        "corrupt_packets_accepted": int(sum(a.get("accepted_corrupt", 0) for a in trust.values())),
        "simulated_s": float(summary["simulated_s"]),
    }


def held(metrics: dict, criteria: dict) -> bool:
    """Every criterion's metric within its bound (a NaN metric is not within any bound)."""
    return all(metrics[name] <= bound for name, bound in criteria.items())
