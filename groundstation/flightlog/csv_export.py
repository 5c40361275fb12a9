"""`airship-gs export LOG --csv DIR`: a flight log as four CSV files (thesis 4.2.9).

    imu.csv      one row per IMU packet: raw fields, then calibrated values
    gps.csv      one row per GPS packet: raw fields, then degrees, metres about the anchor, m/s
    camera.csv   one row per TRACK packet: pixels, then the height used and metres, m/s
    control.csv  one row per controller sample (CONTROL record) and per packet sent to the gondola
                 (MOTORS, HEARTBEAT, RESET_*), in log order, with the commanded thrust

Every header cell is `name [unit]`. Raw integers are written as they arrived; floats with
`repr`, so that they read back bit for bit; a value that is not available is an empty cell.
A damaged log is exported as far as it goes and the damage is reported, not raised; a file that
is not a flight log at all raises `NotAFlightLog` before anything is written.
"""
from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass, field
from typing import Any, Iterable

from protocol.camera import TRACK
from protocol.control_record import CONTROL, CONTROL_FLAGS
from protocol.link import GPS, IMU
from protocol.sigframe import Packet

from groundstation.core.snapshot import estimated_thrust_n
from groundstation.flightlog.replay import FlightData, replay_log

IMU_CALIBRATED = (
    ("accel_x", "m/s^2", "accel_x_mps2"), ("accel_y", "m/s^2", "accel_y_mps2"),
    ("pitch", "deg", "pitch_deg"), ("roll", "deg", "roll_deg"),
    ("yaw_rate", "deg/s", "yaw_rate_dps"), ("gyro_temperature", "degC", "gyro_temperature_c"),
    ("compass_heading", "deg", "compass_deg"), ("wind_from", "deg", "wind_from_deg"),
    ("wind_speed", "m/s", "wind_speed_mps"), ("motor1_applied", "%", "motor1_applied_pct"),
    ("motor2_applied", "%", "motor2_applied_pct"), ("status_bits", "names", "status"),
    ("reset_cause_name", "", "reset_cause"),
)
GPS_CALIBRATED = (
    ("lat", "deg", "lat_deg"), ("lon", "deg", "lon_deg"), ("hmsl", "m", "hmsl_m"),
    ("north", "m", "north_m"), ("east", "m", "east_m"), ("down", "m", "down_m"),
    ("hacc", "m", "hacc_m"), ("vel_north", "m/s", "vel_north_mps"),
    ("vel_east", "m/s", "vel_east_mps"), ("vel_down", "m/s", "vel_down_mps"),
)
CAMERA_CALIBRATED = (
    ("height", "m", "height_m"), ("x", "m", "x_m"), ("y", "m", "y_m"),
    ("vx", "m/s", "vx_mps"), ("vy", "m/s", "vy_mps"),
)
UPLINK_COLUMNS = (("motor1_permille", "per mille"), ("motor2_permille", "per mille"),
                  ("seq", ""), ("gs_time_ms", "ms"), ("magic", ""))


@dataclass
class ExportReport:
    files: dict[str, int] = field(default_factory=dict)   # path -> data rows
    damage: list[str] = field(default_factory=list)


def export_csv(log_path: str | os.PathLike, out_dir: str | os.PathLike,
               data: FlightData | None = None) -> ExportReport:
    """Write the four CSV files into out_dir (created if needed).

    NotAFlightLog if log_path is not a flight log (nothing written); OSError (with the
    filename) if the log cannot be read or a CSV file cannot be written.
    """
    if data is None:
        data = replay_log(log_path)
    data.require_flight_log(log_path)
    os.makedirs(out_dir, exist_ok=True)
    report = ExportReport(damage=data.damage())
    mixer = data.config.mixer

    def write(name: str, header: list[str], rows: Iterable[list[Any]]) -> None:
        path = os.path.join(os.fspath(out_dir), name)
        count = 0
        with open(path, "w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(header)
            for row in rows:
                w.writerow([_cell(v) for v in row])
                count += 1
        report.files[path] = count

    write("imu.csv",
          ["t [s]"] + _raw_header(IMU.layout.fields) + [_h(n, u) for n, u, _ in IMU_CALIBRATED],
          ([r.t_s] + [p.fields[f.name] for f in IMU.layout.fields]
           + [getattr(r, a) for _, _, a in IMU_CALIBRATED] for p, r in data.imu))
    write("gps.csv",
          ["t [s]"] + _raw_header(GPS.layout.fields) + [_h(n, u) for n, u, _ in GPS_CALIBRATED],
          ([r.t_s] + [p.fields[f.name] for f in GPS.layout.fields]
           + [getattr(r, a) for _, _, a in GPS_CALIBRATED] for p, r in data.gps))
    write("camera.csv",
          ["t [s]"] + _raw_header(TRACK.layout.fields)
          + [_h(n, u) for n, u, _ in CAMERA_CALIBRATED],
          ([r.t_s] + [p.fields[f.name] for f in TRACK.layout.fields]
           + [getattr(r, a) for _, _, a in CAMERA_CALIBRATED] for p, r in data.camera))

    control_fields = [f for f in CONTROL.fields if f.name != "flags"]
    header = (["t [s]", _h("record", "")] + [_h(f.name, f.unit) for f in control_fields]
              + ["flags [hex]"] + [_h(flag, "0/1") for flag in CONTROL_FLAGS]
              + [_h(n, u) for n, u in UPLINK_COLUMNS]
              + ["motor1_thrust [N]", "motor2_thrust [N]"])
    blank_control = [None] * (len(control_fields) + 1 + len(CONTROL_FLAGS))

    def control_rows() -> Iterable[list[Any]]:
        events: list[tuple[float, int, Any]] = [(c["t_log_s"], 0, c) for c in data.control]
        events += [(t, 1, p) for t, p in data.uplink]
        # stable sort by time: within one instant the logged order is kept per kind, and a
        # sample comes before the MOTORS packet it caused (the core samples, then sends)
        events.sort(key=lambda e: (e[0], e[1]))
        for t, kind, item in events:
            if kind == 0:
                flags = item["flags"]
                yield ([t, "CONTROL"] + [item[f.name] for f in control_fields]
                       + [f"0x{flags:04x}"] + [(flags >> i) & 1 for i in range(len(CONTROL_FLAGS))]
                       + [None] * len(UPLINK_COLUMNS) + [None, None])
            else:
                p: Packet = item
                values = [p.fields.get(n) for n, _ in UPLINK_COLUMNS]
                thrust = [None, None]
                if p.name == "MOTORS":
                    thrust = [estimated_thrust_n(p.fields["motor1_permille"], mixer),
                              estimated_thrust_n(p.fields["motor2_permille"], mixer)]
                yield [t, p.name] + blank_control + values + thrust

    write("control.csv", header, control_rows())
    return report


def _h(name: str, unit: str) -> str:
    return f"{name} [{unit}]" if unit else f"{name} [-]"


def _raw_header(fields) -> list[str]:
    out = []
    for f in fields:
        unit = f.unit
        if f.scale != 1 and unit:
            # the wire value is an integer count of `scale` units, e.g. tenths of a degree
            unit = f"{f.scale:g} {unit}"
        out.append(_h(f.name, unit))
    return out


def _cell(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    if isinstance(value, tuple):
        return " ".join(value)
    return value
