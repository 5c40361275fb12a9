"""`airship-gs plot LOG --out DIR`: thesis 4.3's graphs of a flight, and the ground track, as PNG.

The thesis drew these in MATLAB from the CSV files; here they come straight from the log through
the same replay as the CSV export, so the two always agree. One file per graph:

    gps_position.png  camera_position.png  gps_velocity.png  camera_velocity.png
    acceleration.png  yaw_rate.png  heading.png (with the controller's reference)
    wind.png (speed and direction)  pitch_roll.png  motor_thrust.png  ground_track.png

A graph whose data the log does not hold (no GPS packets, say) is still drawn, empty, with a
note saying so, so that the set of files is always the same. A file that is not a flight log at
all raises `NotAFlightLog` before anything is written.

Each line is drawn from a bounded min/max envelope of its series (`flightlog/envelope.py`): every
sample while a series has at most 16 384 (5.4 min of the 50 Hz IMU or camera, 68 min of the
4 Hz GPS), so a short flight's graphs are exactly as before; past that at most 4096 time buckets
a line, each keeping its first, last, minimum and maximum sample, at least two buckets a pixel
column. The memory the graphs take no longer grows with the flight.
"""
from __future__ import annotations

import gc
import math
import os
from array import array

import matplotlib

matplotlib.use("Agg")  # files only: no display is needed or wanted

import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)

from groundstation.core.snapshot import estimated_thrust_n  # noqa: E402
from groundstation.flightlog.envelope import Envelope  # noqa: E402
from groundstation.flightlog.partial_file import finish_partial, partial_path  # noqa: E402
from groundstation.flightlog.replay import FlightData, LogReplay  # noqa: E402

PLOT_NAMES = ("gps_position", "camera_position", "gps_velocity", "camera_velocity",
              "acceleration", "yaw_rate", "heading", "wind", "pitch_roll", "motor_thrust",
              "ground_track")


def plot_log(log_path: str | os.PathLike, out_dir: str | os.PathLike,
             data: FlightData | LogReplay | None = None, dpi: int = 100) -> list[str]:
    """Draw every graph into out_dir; returns the paths written, in PLOT_NAMES order.

    One streaming pass over the log (`data`: a LogReplay or a FlightData already read; default
    LogReplay(log_path)) keeps only the values drawn, in bounded envelopes (module text), not
    the packets. NotAFlightLog if log_path is not a flight log (nothing written).
    """
    source = data if data is not None else LogReplay(log_path)
    imu, gps, cam, control, motors = _columns(source)
    source.require_flight_log(log_path)
    os.makedirs(out_dir, exist_ok=True)
    mixer = source.config.mixer
    paths = []

    def series(rows, attr):
        return rows.line(attr)

    def save(name: str, fig, *drawn) -> None:
        path = os.path.join(os.fspath(out_dir), f"{name}.png")
        save_figure(fig, path, dpi, decimated=not all(rows.exact for rows in drawn))
        paths.append(path)

    def lines(name, title, ylabel, rows, attrs_labels, empty_what):
        fig, ax = plt.subplots(figsize=(8, 4))
        for attr, label in attrs_labels:
            ax.plot(*series(rows, attr), label=label, linewidth=1)
        _finish(ax, title, ylabel, rows, empty_what)
        save(name, fig, rows)

    lines("gps_position", "Position (GPS, local axes about the anchor)", "m", gps,
          [("north_m", "north"), ("east_m", "east"), ("down_m", "down")], "GPS packets")
    cam_valid = cam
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
        ax.step(*control.line("heading_ref_deg"), where="post", label="reference", linewidth=1)
    _finish(ax, "Heading", "deg", imu, "IMU packets")
    save("heading", fig, imu, control)

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    ax1.plot(*series(imu, "wind_speed_mps"), linewidth=1, label="speed (anemometer)")
    _finish(ax1, "Wind", "m/s", imu, "IMU packets")
    ax2.plot(*series(imu, "wind_from_deg"), ".", markersize=1.5, label="from (wind vane)")
    _finish(ax2, None, "deg", imu, "IMU packets")
    save("wind", fig, imu)

    lines("pitch_roll", "Pitch and roll (from the accelerometer)", "deg", imu,
          [("pitch_deg", "pitch"), ("roll_deg", "roll")], "IMU packets")

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for i, label in ((1, "motor 1 (port)"), (2, "motor 2 (starboard)")):
        # the envelope of the commands is the envelope of both drawings: v / 10 and the
        # thrust (estimated_thrust_n) are non-decreasing in v, so its extremes stay extremes
        t_m, permille = motors.line(f"motor{i}_permille")
        ax1.step(t_m, array("d", (v / 10.0 for v in permille)), where="post",
                 label=f"{label} commanded", linewidth=1)
        ax2.step(t_m, array("d", (estimated_thrust_n(int(v), mixer) for v in permille)),
                 where="post", label=label, linewidth=1)
    if imu:
        ax1.plot(*series(imu, "motor1_applied_pct"), ":", linewidth=1, label="motor 1 applied")
        ax1.plot(*series(imu, "motor2_applied_pct"), ":", linewidth=1, label="motor 2 applied")
    _finish(ax1, "Motor commands and thrust", "%", motors, "MOTORS packets")
    _finish(ax2, None, "N", motors, "MOTORS packets")
    save("motor_thrust", fig, motors, imu)

    fig, ax = plt.subplots(figsize=(6, 6))
    if cam_valid:
        ax.plot(*cam_valid.track(), linewidth=1, label="camera (x, y)")
    if gps:
        ax.plot(*gps.track(), linewidth=1, label="GPS (north, east)")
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
    save("ground_track", fig, cam_valid, gps)
    return paths


#: Agg draws a line of more vertices than this in pieces of this many: its rasteriser keeps a
#: cell for every pixel a line crosses, so one noisy line of N points takes memory in
#: proportion to N and to how far it swings (about 50 MB for 30 000 IMU samples, 10 minutes at
#: 50 Hz). A figure whose lines are all exact (every sample) is drawn with this, so a line up to
#: this length is one path, exactly as before.
AGG_CHUNK_VERTICES = 32768
#: ... and a figure with a decimated line (an envelope past its exact form: a long flight's)
#: with this: an envelope's 16 384 points swing across the axes several times a pixel column
#: (80 MB for the two accelerometer lines of a 600 s flight drawn whole, 9 MB in pieces of
#: this many). The pieces meet at a shared vertex: a difference at the joins only.
DECIMATED_CHUNK_VERTICES = 1024


def save_figure(fig, path: str, dpi: int, decimated: bool = False) -> None:
    """Lay out, write and free one figure (its memory back before the next one is drawn).
    decimated: the figure has a line drawn from a decimated envelope (drawn in pieces of
    DECIMATED_CHUNK_VERTICES rather than AGG_CHUNK_VERTICES)."""
    chunk = DECIMATED_CHUNK_VERTICES if decimated else AGG_CHUNK_VERTICES
    with plt.rc_context({"agg.path.chunksize": chunk}):
        fig.tight_layout()
        fig.savefig(partial_path(path), dpi=dpi, format="png")
    plt.close(fig)
    finish_partial(path)
    gc.collect()        # a figure is a web of cycles: free it now, not at some later collection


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


class _Series:
    """The drawn values of one kind of reading, each a bounded envelope against time
    (`line(name)`), and optionally the ground track of two of them (`track()`: an envelope of
    the pair, so each bucket keeps both coordinates' extremes); true when it has rows. A
    missing value (None) is NaN: a gap in its line."""

    def __init__(self, names, track=None):
        self.rows = 0
        self._lines = {n: Envelope() for n in names}
        self._puts = [e.add for e in self._lines.values()]
        self._track = Envelope(2) if track else None
        self._track_at = tuple(names.index(n) for n in track) if track else ()

    def add(self, t_s, values) -> None:
        """One reading: its time, then its values in `names` order."""
        self.rows += 1
        values = [math.nan if v is None else v for v in values]
        for put, v in zip(self._puts, values):
            put(t_s, v)
        if self._track is not None:
            i, j = self._track_at
            self._track.add(t_s, values[i], values[j])

    @property
    def exact(self) -> bool:
        """Every line drawn point for point (no envelope past its exact form)."""
        return all(e.exact for e in self._lines.values()) and (
            self._track is None or self._track.exact)

    def line(self, name):
        t, (v,) = self._lines[name].drawn()
        return t, v

    def track(self):
        _, (a, b) = self._track.drawn()
        return a, b

    def __bool__(self) -> bool:
        return self.rows > 0


IMU_DRAWN = ("accel_x_mps2", "accel_y_mps2", "yaw_rate_dps", "compass_deg", "wind_speed_mps",
             "wind_from_deg", "pitch_deg", "roll_deg", "motor1_applied_pct", "motor2_applied_pct")
GPS_DRAWN = ("north_m", "east_m", "down_m", "vel_north_mps", "vel_east_mps", "vel_down_mps")
CAMERA_DRAWN = ("x_m", "y_m", "vx_mps", "vy_mps")


def _columns(source):
    """One pass over the log's events: the values the graphs draw, and nothing else."""
    imu = _Series(IMU_DRAWN)
    gps = _Series(GPS_DRAWN, track=("north_m", "east_m"))
    cam = _Series(CAMERA_DRAWN, track=("x_m", "y_m"))
    control = _Series(("heading_ref_deg",))
    motors = _Series(("motor1_permille", "motor2_permille"))
    readings = {"imu": (imu, IMU_DRAWN), "gps": (gps, GPS_DRAWN)}
    for kind, t, a, r in source.events():
        if kind in readings:
            cols, names = readings[kind]
            cols.add(r.t_s, [getattr(r, n) for n in names])
        elif kind == "camera":
            if r.valid:
                cam.add(r.t_s, [getattr(r, n) for n in CAMERA_DRAWN])
        elif kind == "control":
            control.add(a["t_s"], (a["heading_ref_deg"],))
        elif kind == "uplink" and a.name == "MOTORS":
            motors.add(t, (a.fields["motor1_permille"], a.fields["motor2_permille"]))
    return imu, gps, cam, control, motors
