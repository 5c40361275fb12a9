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

import contextlib
import csv
import math
import os
from dataclasses import dataclass, field
from typing import Any

from protocol.camera import TRACK
from protocol.control_record import CONTROL, CONTROL_FLAGS
from protocol.link import GPS, IMU

from groundstation.core.snapshot import estimated_thrust_n
from groundstation.flightlog.external_sort import ExternalSort
from groundstation.flightlog.partial_file import finish_partial, partial_path
from groundstation.flightlog.replay import FlightData, LogReplay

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
               data: FlightData | LogReplay | None = None) -> ExportReport:
    """Write the four CSV files into out_dir (created if needed), in one streaming pass over
    the log (`data`: a LogReplay or a FlightData already read; default LogReplay(log_path)).

    NotAFlightLog if log_path is not a flight log (nothing written: such a file yields no
    event, and the files are opened at the first one); OSError (with the filename) if the log
    cannot be read or a CSV file cannot be written.

    Memory: the rows are written as the log is read; control.csv's rows are put in time order
    through an ExternalSort (at most its run of rows in memory), and its MOTORS rows' thrust is
    computed at the end, with the mixer of the configuration in force at the end of the log
    (what the whole-log export always used).
    """
    source = data if data is not None else LogReplay(log_path)
    files = _CsvFiles(out_dir)
    control_fields = [f for f in CONTROL.fields if f.name != "flags"]
    headers = {
        "imu.csv": ["t [s]"] + _raw_header(IMU.layout.fields)
        + [_h(n, u) for n, u, _ in IMU_CALIBRATED],
        "gps.csv": ["t [s]"] + _raw_header(GPS.layout.fields)
        + [_h(n, u) for n, u, _ in GPS_CALIBRATED],
        "camera.csv": ["t [s]"] + _raw_header(TRACK.layout.fields)
        + [_h(n, u) for n, u, _ in CAMERA_CALIBRATED],
        "control.csv": (["t [s]", _h("record", "")] + [_h(f.name, f.unit) for f in control_fields]
                        + ["flags [hex]"] + [_h(flag, "0/1") for flag in CONTROL_FLAGS]
                        + [_h(n, u) for n, u in UPLINK_COLUMNS]
                        + ["motor1_thrust [N]", "motor2_thrust [N]"]),
    }
    packet_files = {"imu": ("imu.csv", IMU.layout.fields, IMU_CALIBRATED),
                    "gps": ("gps.csv", GPS.layout.fields, GPS_CALIBRATED),
                    "camera": ("camera.csv", TRACK.layout.fields, CAMERA_CALIBRATED)}
    blank_control = [None] * (len(control_fields) + 1 + len(CONTROL_FLAGS))
    blank_uplink = [None] * len(UPLINK_COLUMNS)
    # control.csv: CONTROL samples and the packets sent, by time; within one instant the
    # logged order is kept per kind, and a sample comes before the MOTORS packet it caused (the
    # core samples, then sends): the key (t, kind, index) is that stable order
    control = ExternalSort()
    index = 0
    try:
        for kind, t, a, b in source.events():
            if not files.opened:
                files.open(headers)
            if kind in packet_files:
                name, raw_fields, calibrated = packet_files[kind]
                files.row(name, [t] + [a.fields[f.name] for f in raw_fields]
                          + [getattr(b, attr) for _, _, attr in calibrated])
            elif kind == "control":
                flags = a["flags"]
                cells = [_cell(v) for v in
                         [t, "CONTROL"] + [a[f.name] for f in control_fields]
                         + [f"0x{flags:04x}"] + [(flags >> i) & 1 for i in range(len(CONTROL_FLAGS))]
                         + blank_uplink]
                control.add((t, 0, index), (cells, None))
                index += 1
            elif kind == "uplink":
                cells = [_cell(v) for v in
                         [t, a.name] + blank_control + [a.fields.get(n) for n, _ in UPLINK_COLUMNS]]
                permille = ((a.fields["motor1_permille"], a.fields["motor2_permille"])
                            if a.name == "MOTORS" else None)
                control.add((t, 1, index), (cells, permille))
                index += 1
        source.require_flight_log(log_path)
        if not files.opened:
            files.open(headers)         # a log with no packet in it: the files, headers only
        mixer = source.config.mixer
        for _, (cells, permille) in control:
            thrust = ["", ""] if permille is None else \
                [_cell(estimated_thrust_n(permille[0], mixer)), _cell(estimated_thrust_n(permille[1], mixer))]
            files.cells("control.csv", cells + thrust)
        return ExportReport(files=files.close(), damage=source.damage())
    finally:
        control.close()
        files.abort()


class _CsvFiles:
    """The four CSV files, opened together when the first row is due, rows counted."""

    def __init__(self, out_dir: str | os.PathLike):
        self.out_dir = os.fspath(out_dir)
        self.opened = False
        self._files: dict[str, Any] = {}
        self._writers: dict[str, Any] = {}
        self._counts: dict[str, int] = {}

    def open(self, headers: dict[str, list[str]]) -> None:
        os.makedirs(self.out_dir, exist_ok=True)
        self.opened = True
        for name, header in headers.items():
            f = self._files[name] = open(partial_path(os.path.join(self.out_dir, name)), "w",
                                         newline="", encoding="utf-8")
            w = self._writers[name] = csv.writer(f)
            w.writerow(header)
            self._counts[name] = 0

    def row(self, name: str, values: list[Any]) -> None:
        self.cells(name, [_cell(v) for v in values])

    def cells(self, name: str, cells: list[Any]) -> None:
        self._writers[name].writerow(cells)
        self._counts[name] += 1

    def close(self) -> dict[str, int]:
        """Close every file and rename it into place; path -> data rows (imu, gps, camera,
        control)."""
        for name, f in self._files.items():
            f.close()
            finish_partial(os.path.join(self.out_dir, name))
        self._files = {}
        return {os.path.join(self.out_dir, name): n for name, n in self._counts.items()}

    def abort(self) -> None:
        """After a failure: the files not finished are removed (nothing half-written stays)."""
        for name, f in self._files.items():
            f.close()
            with contextlib.suppress(FileNotFoundError):
                os.remove(partial_path(os.path.join(self.out_dir, name)))
        self._files = {}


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
