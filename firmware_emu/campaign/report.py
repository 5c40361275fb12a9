"""A campaign's outputs: DIR/faults.csv (a row per fault, every figure), DIR/faults.md (the table
docs/faults.md shows) and DIR/summary.json (everything, with the definitions). Each is written
under a temporary name and renamed into place when complete, as `airship-emu run`'s outputs
are (the bench's partial files: firmware_emu/bench/outputs/run.py)."""
from __future__ import annotations

import csv
import io
import os

from ..bench.outputs.run import finish_partial, partial_path, write_summary

__all__ = ["write_report", "CSV_COLUMNS", "markdown_table", "OUTPUT_FILES"]

OUTPUT_FILES = ("faults.csv", "faults.md", "summary.json")

CSV_COLUMNS = ("name", "target", "at_s", "until_s", "settings", "survived", "motors_safe",
               "thrust_excess_max_n", "stop_delay_max_s", "corrupt_acted_on", "corrupt_rejected",
               "detected", "detection_latency_s", "recovered", "recovery_s", "heading_band_deg",
               "position_band_m", "heading_rms_during_deg", "heading_max_during_deg",
               "heading_rms_after_deg", "heading_max_after_deg", "position_rms_during_m",
               "position_max_during_m", "position_rms_after_m", "position_max_after_m",
               "must_hold", "failed", "error")


def _settings_text(settings: dict) -> str:
    return ", ".join(f"{k}={v!r}".replace("True", "true").replace("False", "false")
                     for k, v in settings.items())


def csv_row(r: dict) -> dict:
    m = r.get("motors") or {}
    return {"name": r["name"], "target": r["target"], "at_s": r["at_s"], "until_s": r["until_s"],
            "settings": _settings_text(r["settings"]), "survived": r["survived"],
            "motors_safe": r["motors_safe"], "thrust_excess_max_n": m.get("thrust_excess_max_n"),
            "stop_delay_max_s": m.get("stop_delay_max_s"), "corrupt_acted_on": r["corrupt_acted_on"],
            "corrupt_rejected": r["corrupt_rejected"], "detected": r["detected"],
            "detection_latency_s": r["detection_latency_s"], "recovered": r["recovered"],
            "recovery_s": r["recovery_s"], "heading_band_deg": r["bands"]["heading_deg"],
            "position_band_m": r["bands"]["position_m"],
            "heading_rms_during_deg": r["heading_deg_during"]["rms"],
            "heading_max_during_deg": r["heading_deg_during"]["max_abs"],
            "heading_rms_after_deg": r["heading_deg_after"]["rms"],
            "heading_max_after_deg": r["heading_deg_after"]["max_abs"],
            "position_rms_during_m": r["position_m_during"]["rms"],
            "position_max_during_m": r["position_m_during"]["max_abs"],
            "position_rms_after_m": r["position_m_after"]["rms"],
            "position_max_after_m": r["position_m_after"]["max_abs"],
            "must_hold": " ".join(r["must_hold"]), "failed": " ".join(r["failed"]), "error": r["error"]}


def _f(v, fmt: str) -> str:
    return "n/a" if v is None else format(v, fmt)


def _verdict(r: dict, name: str, text: str) -> str:
    held = r["held"][name]
    if name in r["failed"]:
        return f"**FAIL** {text}".strip()
    mark = "yes" if held else "no"
    return f"{mark} {text}".strip() if name in r["must_hold"] else f"({mark}) {text}".strip()


def markdown_table(rows: list[dict]) -> str:
    """The verdicts per row (a verdict in brackets is not required by the row's must_hold)."""
    lines = ["| row | target | on..off (s) | settings | survived | motors safe (max stop delay) "
             "| corrupt acted on (rejected) | detected (latency) | recovered (after off) "
             "| heading error rms during / after (deg) | position error rms during / after (m) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        m = r.get("motors") or {}
        stop = m.get("stop_delay_max_s")
        stop_text = f"({stop:.2f} s)" if stop is not None else ""
        corrupt = f"{_f(r['corrupt_acted_on'], 'd')} ({_f(r['corrupt_rejected'], 'd')})"
        latency = f"({_f(r['detection_latency_s'], '.2f')} s)" if r["detected"] else ""
        recovery = f"({_f(r['recovery_s'], '.1f')} s)" if r["recovered"] else ""
        heading = f"{_f(r['heading_deg_during']['rms'], '.2f')} / {_f(r['heading_deg_after']['rms'], '.2f')}"
        position = f"{_f(r['position_m_during']['rms'], '.2f')} / {_f(r['position_m_after']['rms'], '.2f')}"
        cells = [r["name"], r["target"], f"{r['at_s']:g}..{r['until_s']:g}", _settings_text(r["settings"]),
                 _verdict(r, "survived", ""), _verdict(r, "motors_safe", stop_text),
                 _verdict(r, "no_corrupt_acted_on", corrupt), _verdict(r, "detected", latency),
                 _verdict(r, "recovered", recovery), heading, position]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _write_text(out_dir: str, name: str, text: str) -> str:
    path = os.path.join(out_dir, name)
    with open(partial_path(path), "w", encoding="utf-8", newline="") as f:
        f.write(text)
    return finish_partial(path)


def write_report(out_dir: str, rows: list[dict], summary: dict, heading: str) -> list[str]:
    """The three files; returns their paths."""
    os.makedirs(out_dir, exist_ok=True)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=CSV_COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if v is None else v) for k, v in csv_row(r).items()})
    paths = [_write_text(out_dir, "faults.csv", buf.getvalue()),
             _write_text(out_dir, "faults.md", f"{heading}\n\n{markdown_table(rows)}")]
    paths.append(write_summary(summary, out_dir))
    return paths
