"""`airship-gs plot LOG --out DIR`: thesis 4.3's graphs of a flight, and the ground track, as PNG.

The thesis drew these in MATLAB from the CSV files; here they come straight from the log through
the same replay as the CSV export, so the two always agree. One file per graph:

    gps_position.png  camera_position.png  gps_velocity.png  camera_velocity.png
    acceleration.png  yaw_rate.png  heading.png (with the controller's reference)
    wind.png (speed and direction)  pitch_roll.png  motor_thrust.png  ground_track.png

A graph whose data the log does not hold (no GPS packets, say) is still drawn, empty, with a
note saying so, so that the set of files is always the same. A file that is not a flight log at
all raises `NotAFlightLog` before anything is written.
"""
from __future__ import annotations

import math
import os

import matplotlib

matplotlib.use("Agg")  # files only: no display is needed or wanted

import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)

from groundstation.core.snapshot import estimated_thrust_n  # noqa: E402
from groundstation.flightlog.replay import FlightData, replay_log  # noqa: E402

PLOT_NAMES = ("gps_position", "camera_position", "gps_velocity", "camera_velocity",
              "acceleration", "yaw_rate", "heading", "wind", "pitch_roll", "motor_thrust",
              "ground_track")


def plot_log(log_path: str | os.PathLike, out_dir: str | os.PathLike,
             data: FlightData | None = None, dpi: int = 100) -> list[str]:
    """Draw every graph into out_dir; returns the paths written, in PLOT_NAMES order.

    NotAFlightLog if log_path is not a flight log (nothing written).
    """
    if data is None:
        data = replay_log(log_path)
    data.require_flight_log(log_path)
    os.makedirs(out_dir, exist_ok=True)
    imu = [r for _, r in data.imu]
    gps = [r for _, r in data.gps]
    cam = [r for _, r in data.camera]
    control = data.control
    motors = [(t, p) for t, p in data.uplink if p.name == "MOTORS"]
    mixer = data.config.mixer
    paths = []

    def series(rows, attr):
        return [r.t_s for r in rows], [_nan(getattr(r, attr)) for r in rows]

    def save(name: str, fig) -> None:
        path = os.path.join(os.fspath(out_dir), f"{name}.png")
        fig.tight_layout()
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        paths.append(path)

    def lines(name, title, ylabel, rows, attrs_labels, empty_what):
        fig, ax = plt.subplots(figsize=(8, 4))
        for attr, label in attrs_labels:
            ax.plot(*series(rows, attr), label=label, linewidth=1)
        _finish(ax, title, ylabel, rows, empty_what)
        save(name, fig)

    lines("gps_position", "Position (GPS, local axes about the anchor)", "m", gps,
          [("north_m", "north"), ("east_m", "east"), ("down_m", "down")], "GPS packets")
    cam_valid = [r for r in cam if r.valid]
    lines("camera_position", "Position (camera tracker, camera axes)", "m", cam_valid,
          [("x_m", "x"), ("y_m", "y")], "camera fixes")
    lines("gps_velocity", "Velocity (GPS)", "m/s", gps,
          [("vel_north_mps", "north"), ("vel_east_mps", "east"), ("vel_down_mps", "down")],
          "GPS packets")
    lines("camera_velocity", "Velocity (camera tracker, camera axes)", "m/s", cam_valid,
          [("vx_mps", "vx"), ("vy_mps", "vy")], "camera fixes")
    lines("acceleration", "Acceleration (accelerometer, body axes)", "m/s^2", imu,
          [("accel_x_mps2", "x (forward)"), ("accel_y_mps2", "y (starboard)")], "IMU packets")
    lines("yaw_rate", "Yaw rate (gyroscope)", "deg/s", imu,
          [("yaw_rate_dps", "yaw rate")], "IMU packets")

    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(*series(imu, "compass_deg"), label="heading (compass)", linewidth=1)
    if control:
        ax.step([c["t_s"] for c in control], [c["heading_ref_deg"] for c in control],
                where="post", label="reference", linewidth=1)
    _finish(ax, "Heading", "deg", imu, "IMU packets")
    save("heading", fig)

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    ax1.plot(*series(imu, "wind_speed_mps"), linewidth=1, label="speed (anemometer)")
    _finish(ax1, "Wind", "m/s", imu, "IMU packets")
    ax2.plot(*series(imu, "wind_from_deg"), ".", markersize=1.5, label="from (wind vane)")
    _finish(ax2, None, "deg", imu, "IMU packets")
    save("wind", fig)

    lines("pitch_roll", "Pitch and roll (from the accelerometer)", "deg", imu,
          [("pitch_deg", "pitch"), ("roll_deg", "roll")], "IMU packets")

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    t_m = [t for t, _ in motors]
    for i, label in ((1, "motor 1 (port)"), (2, "motor 2 (starboard)")):
        ax1.step(t_m, [p.fields[f"motor{i}_permille"] / 10.0 for _, p in motors], where="post",
                 label=f"{label} commanded", linewidth=1)
        ax2.step(t_m, [estimated_thrust_n(p.fields[f"motor{i}_permille"], mixer)
                       for _, p in motors], where="post", label=label, linewidth=1)
    if imu:
        ax1.plot(*series(imu, "motor1_applied_pct"), ":", linewidth=1, label="motor 1 applied")
        ax1.plot(*series(imu, "motor2_applied_pct"), ":", linewidth=1, label="motor 2 applied")
    _finish(ax1, "Motor commands and thrust", "%", motors, "MOTORS packets")
    _finish(ax2, None, "N", motors, "MOTORS packets")
    save("motor_thrust", fig)

    fig, ax = plt.subplots(figsize=(6, 6))
    if cam_valid:
        ax.plot([r.x_m for r in cam_valid], [r.y_m for r in cam_valid], linewidth=1,
                label="camera (x, y)")
    if gps:
        ax.plot([r.north_m for r in gps], [r.east_m for r in gps], linewidth=1,
                label="GPS (north, east)")
    ax.plot([0], [0], "k+", markersize=12, label="anchor")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x / north [m]")
    ax.set_ylabel("y / east [m]")
    ax.set_title("Ground track")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    if not cam_valid and not gps:
        ax.text(0.5, 0.5, "no camera fixes or GPS packets in this log", transform=ax.transAxes,
                ha="center")
    save("ground_track", fig)
    return paths


def _finish(ax, title, ylabel, rows, empty_what) -> None:
    if title:
        ax.set_title(title)
    ax.set_ylabel(ylabel)
    ax.set_xlabel("t [s]")
    ax.grid(True, alpha=0.3)
    if rows:
        ax.legend(loc="best", fontsize=8)
    else:
        ax.text(0.5, 0.5, f"no {empty_what} in this log", transform=ax.transAxes, ha="center")


def _nan(value):
    return math.nan if value is None else value
