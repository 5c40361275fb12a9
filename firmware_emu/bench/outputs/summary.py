"""summary.json: what a run did, measured from the run itself (DESIGN.md's command contract).

Error statistics come from the plant's truth at every lockstep sample (50 Hz by default)
against the references in force: the peer's `references(t_s)` (the ground station's core
reports the references it holds: the compass or filtered-vane heading reference and the
reference point, in NED; the scripted peer states the scenario's `[groundstation]` ones).
- heading error `ref - heading`, wrapped to [-180, 180) (docs/architecture.md, controller signs);
- position error: the horizontal distance of the centre of volume from the reference point,
  and its component along body x (eq 4.5: what the position controller acts on);
- `heading_vs_wind_deg`: the wind's from-direction at the airship (the truth, not the vane)
  minus the heading, whenever the wind blows (> 0.1 m/s): how well the nose is held into the
  real wind, whatever reference the station used.
Each as mean, RMS, max |.|, the final value, and the same over the samples from
`settle_after_s` on (`after_settling`), plus the time to settle within a band: from the latest
change of that controller's reference or switch (the peer's `reference_epochs()`, else the
start) to the first sample after which |error| stays within the band to the end of the run
(null if the run ends outside the band). Null where no reference is in force.

`[summary]` (a section of the bench's): `settle_after_s` (60), `heading_band_deg` (5),
`position_band_m` (0.5).

Everything in the summary is a deterministic function of the scenario and seed except the
keys in WALL_KEYS (wall seconds, real-time factor and the pacer's lag counts).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from plant.config.fields import build, require

__all__ = ["ErrorStats", "ErrorSeries", "SummaryParams", "summary_params_from_table", "WALL_KEYS",
           "interrupt_table", "link_counts", "without_wall"]

WALL_KEYS = ("wall_s", "real_time_factor", "pacer")
CALM_MPS = 0.1          # below this the wind has no direction worth holding the nose into


@dataclass(frozen=True)
class SummaryParams:
    settle_after_s: float = 60.0
    heading_band_deg: float = 5.0
    position_band_m: float = 0.5


def summary_params_from_table(table: dict) -> SummaryParams:
    p = build(SummaryParams, table, "summary")
    require("summary.settle_after_s", p.settle_after_s >= 0, "must be >= 0", p.settle_after_s)
    require("summary.heading_band_deg", p.heading_band_deg > 0, "must be > 0", p.heading_band_deg)
    require("summary.position_band_m", p.position_band_m > 0, "must be > 0", p.position_band_m)
    return p


def _wrap180(a: float) -> float:
    return (a + 180.0) % 360.0 - 180.0


class _Moments:
    __slots__ = ("n", "total", "total_sq", "max_abs", "last")

    def __init__(self):
        self.n = 0
        self.total = 0.0
        self.total_sq = 0.0
        self.max_abs = 0.0
        self.last = None

    def add(self, x: float) -> None:
        self.n += 1
        self.total += x
        self.total_sq += x * x
        ax = abs(x)
        if ax > self.max_abs:
            self.max_abs = ax
        self.last = x

    def to_dict(self) -> dict | None:
        if not self.n:
            return None
        return {"samples": self.n, "mean": self.total / self.n,
                "rms": math.sqrt(self.total_sq / self.n), "max_abs": self.max_abs,
                "final": self.last}


class ErrorSeries:
    """One error signal: whole-run moments, moments after `settle_after_s`, and the time it took
    to settle within `band` since its latest epoch (constant memory)."""

    __slots__ = ("band", "settle_after_s", "whole", "after", "epoch_s", "settled_at_s")

    def __init__(self, band: float, settle_after_s: float):
        self.band = band
        self.settle_after_s = settle_after_s
        self.whole = _Moments()
        self.after = _Moments()
        self.epoch_s = 0.0
        self.settled_at_s = None     # first sample of the in-band stretch that reaches now

    def add(self, t_s: float, x: float, epoch_s: float = 0.0) -> None:
        self.whole.add(x)
        if t_s >= self.settle_after_s:
            self.after.add(x)
        if epoch_s != self.epoch_s:
            self.epoch_s = epoch_s
            self.settled_at_s = None
        if abs(x) > self.band:
            self.settled_at_s = None
        elif self.settled_at_s is None:
            self.settled_at_s = t_s

    def to_dict(self) -> dict | None:
        out = self.whole.to_dict()
        if out is None:
            return None
        out["after_settling"] = self.after.to_dict()
        out["band"] = self.band
        out["epoch_s"] = self.epoch_s
        out["settled_at_s"] = self.settled_at_s
        out["time_to_settle_s"] = (None if self.settled_at_s is None
                                   else max(0.0, self.settled_at_s - self.epoch_s))
        return out


class ErrorStats:
    """A lockstep recorder: heading and position errors of each plant sample."""

    def __init__(self, references, params: SummaryParams = SummaryParams(), epochs=None):
        """`references(t_s) -> (heading_ref_deg | None, (x_m, y_m) | None)` (NED);
        `epochs() -> {"heading": t_s, "position": t_s}` or None (the start)."""
        self.references = references
        self.epochs = epochs
        self.params = params
        hb, pb, after = params.heading_band_deg, params.position_band_m, params.settle_after_s
        self.heading = ErrorSeries(hb, after)
        self.heading_vs_wind = ErrorSeries(hb, after)
        self.position = ErrorSeries(pb, after)
        self.position_body_x = ErrorSeries(pb, after)
        self.end_s = 0.0
        self.last_refs = (None, None)

    def record(self, truth) -> None:
        t = truth.t_s
        self.end_s = t
        href, pref = self.references(t)
        self.last_refs = (href, pref)
        ep = self.epochs() if self.epochs is not None else None
        if href is not None:
            self.heading.add(t, _wrap180(href - truth.heading_deg), ep["heading"] if ep else 0.0)
        wx, wy = truth.wind_ned_mps[0], truth.wind_ned_mps[1]
        if wx * wx + wy * wy > CALM_MPS * CALM_MPS:
            from_deg = math.degrees(math.atan2(-wy, -wx))
            self.heading_vs_wind.add(t, _wrap180(from_deg - truth.heading_deg))
        if pref is not None:
            dx = pref[0] - truth.position_ned_m[0]
            dy = pref[1] - truth.position_ned_m[1]
            pe = ep["position"] if ep else 0.0
            self.position.add(t, math.hypot(dx, dy), pe)
            psi = truth.yaw_rad
            self.position_body_x.add(t, dx * math.cos(psi) + dy * math.sin(psi), pe)

    def to_dict(self) -> dict:
        href, pref = self.last_refs
        p = self.params
        return {"heading_deg": self.heading.to_dict(),
                "heading_vs_wind_deg": self.heading_vs_wind.to_dict(),
                "position_m": self.position.to_dict(),
                "position_body_x_m": self.position_body_x.to_dict(),
                "references": {"heading_deg": href,
                               "position_ned_m": list(pref) if pref is not None else None},
                "settle_after_s": p.settle_after_s}


def interrupt_table(stats, uart_oerr: dict | None = None) -> dict:
    """Per interrupt source from mcu.stats(): count, latency (max, p99, mean) in cycles,
    max nesting depth, CPU load, missed (a flag set again while still pending: an event of that
    source lost), and for the UART receivers the words lost to OERR (`uart_oerr`)."""
    out = {}
    for name, s in stats.sources.items():
        row = {"count": s.count, "latency_max_cycles": s.latency_max_cycles,
               "latency_p99_cycles": s.latency_p99_cycles,
               "latency_mean_cycles": s.latency_mean_cycles,
               "max_nesting": s.max_nesting, "cpu_load": s.cpu_load, "missed": s.missed,
               "service_cycles_max": s.service_cycles_max}
        if uart_oerr and name in uart_oerr:
            row["uart_oerr"] = uart_oerr[name]
        out[name] = row
    return out


def link_counts(parser_stats: dict) -> dict:
    """Good and bad packets from a protocol parser's stats."""
    bad = sum(parser_stats.get(k, 0) for k in
              ("checksum_errors", "length_errors", "stop_errors", "field_errors", "truncated"))
    return {"good": parser_stats.get("frames", 0), "bad": bad,
            "messages": parser_stats.get("messages", {}),
            "errors": {k: parser_stats.get(k, 0) for k in
                       ("checksum_errors", "length_errors", "stop_errors", "field_errors", "truncated")
                       if k in parser_stats},
            "bytes_in": parser_stats.get("bytes_in", 0),
            "bytes_skipped": parser_stats.get("bytes_skipped", 0),
            **{k: parser_stats[k] for k in ("sequence_gaps", "missed_packets") if k in parser_stats}}


def without_wall(summary: dict) -> dict:
    """The summary minus what depends on the host's speed (for determinism checks)."""
    return {k: v for k, v in summary.items() if k not in WALL_KEYS}
