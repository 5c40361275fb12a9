"""The terminal UI (textual): the thesis's ground-station GUI (fig 4.5, 4.7-4.10) in a terminal.

Blocks, as in the thesis: Sensors (calibrated values with each port's packet counters, and the
gondola's own counters totalled across its resets), Faults (every fault in force: rig addition),
Control Manager (each controller on/off, red/green; heading source; Set Reference Point; Align
with camera x-axis), Controller's Data, Motor Thrust (with manual motor control), Files (start
and stop logging, convert a log to CSV) and the reset buttons. The live loop runs on a textual
timer in the app's own event loop (the reads never block); the display refreshes at 5 Hz.
"""
from __future__ import annotations

import os

from textual.app import App, ComposeResult
from textual.css.query import NoMatches
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.widgets import Button, Footer, Input, Label, Static

from groundstation.core.snapshot import ControllerView, Snapshot
from groundstation.flightlog.csv_export import export_csv
from groundstation.links.live import LiveStation

REFRESH_S = 0.2


def _f(value, fmt: str = ".2f", unit: str = "") -> str:
    if value is None:
        return "--"
    return f"{value:{fmt}}{(' ' + unit) if unit else ''}"


def sensors_text(s: Snapshot) -> str:
    imu, gps, cam = s.imu, s.gps, s.camera
    rc, cc = s.radio_counters, s.camera_counters
    lines = [f"radio  [{s.link.radio}]  good {rc.good}  faulty {rc.faulty} "
             f"(checksum {rc.checksum_errors}, stop {rc.stop_errors}, length {rc.length_errors}, "
             f"field {rc.field_errors})  implausible {rc.implausible}  missed {rc.missed_packets}",
             f"camera [{s.link.camera}]  good {cc.good}  faulty {cc.faulty} "
             f"(checksum {cc.checksum_errors}, stop {cc.stop_errors}, length {cc.length_errors}, "
             f"field {cc.field_errors})  implausible {cc.implausible}  missed {cc.missed_packets}"]
    g = s.gondola
    if g is not None:
        lines.append(f"gondola (totals across {g.resets} reset(s), last cause {g.reset_cause}): "
                     f"commands good {g.cmd_good} bad {g.cmd_bad}  GPS frames good {g.gps_good} "
                     f"bad {g.gps_bad}  overruns {g.uart_overruns}")
    if imu is not None:
        lines += [
            f"compass {_f(imu.compass_deg, '.1f', 'deg')}   yaw rate {_f(imu.yaw_rate_dps, '.2f', 'deg/s')}"
            f"   gyro {_f(imu.gyro_temperature_c, '.1f', 'C')}",
            f"accel x {_f(imu.accel_x_mps2, '.2f')} y {_f(imu.accel_y_mps2, '.2f')} m/s^2   "
            f"pitch {_f(imu.pitch_deg, '.1f')} roll {_f(imu.roll_deg, '.1f')} deg",
            f"wind {_f(imu.wind_speed_mps, '.2f', 'm/s')} from {_f(imu.wind_from_deg, '.0f')} "
            f"(filtered {_f(s.wind_from_filtered_deg, '.0f')}"
            f"{'' if s.wind_vane_steady else ', UNSTEADY'}) deg   status {' '.join(imu.status) or '-'}",
        ]
    else:
        lines.append("no IMU packet yet")
    if gps is not None:
        lines.append(f"GPS fix {gps.fix_type} sv {gps.num_sv}  N {gps.north_m:.1f} E {gps.east_m:.1f} "
                     f"D {gps.down_m:.1f} m  v {gps.vel_north_mps:.2f} {gps.vel_east_mps:.2f} "
                     f"{gps.vel_down_mps:.2f} m/s")
    if cam is not None:
        lines.append(f"camera {'fix' if cam.valid else 'LOST'} ({cam.x_px}, {cam.y_px}) px  "
                     f"x {cam.x_m:.2f} y {cam.y_m:.2f} m at h {cam.height_m:.1f} m")
    return "\n".join(lines)


def faults_text(s: Snapshot) -> str:
    """Every fault in force, one per line (the snapshot's `faults`; docs/faults.md)."""
    if not s.faults:
        return "no faults"
    return "\n".join(f"{key}: {text}" for key, text in s.faults.items())


def controller_text(name: str, c: ControllerView, ref_unit: str, out_unit: str) -> str:
    return (f"{name}: {c.state}  [{c.design}]\n"
            f"  ref {_f(c.reference, '.2f', ref_unit)}  meas {_f(c.measurement, '.2f', ref_unit)}"
            f"  err {_f(c.error, '.2f', ref_unit)}  out {_f(c.output, '.3f', out_unit)}"
            f"{'  SATURATED' if c.saturated else ''}")


class GroundStationApp(App):
    CSS = """
    .block { border: round $primary; padding: 0 1; height: auto; }
    .row { height: auto; }
    .indicator { width: 12; height: 3; content-align: center middle; }
    .on { background: green; color: white; }
    .off { background: red; color: white; }
    Button { min-width: 8; margin: 0 1 0 0; }
    Input { width: 20; }
    #motors { width: 30; height: 3; }
    /* fixed heights: the layout must not jump when a text grows a line (a moving button is
       a button the operator misses) */
    #sensors { height: 8; }
    #faults { height: 5; }
    #controllers { height: 5; }
    #events { height: 7; }
    """
    BINDINGS = [("q", "quit", "Quit (motors stopped)")]

    def __init__(self, live: LiveStation) -> None:
        super().__init__()
        self.live = live

    def compose(self) -> ComposeResult:
        with VerticalScroll():
            with Vertical(classes="block"):
                yield Label("[b]Sensors[/b]")
                yield Static(id="sensors")
            with Vertical(classes="block"):
                yield Label("[b]Control Manager[/b]")
                with Horizontal(classes="row"):
                    yield Static("HEADING", id="heading-indicator", classes="indicator off")
                    yield Button("Heading on/off", id="heading-toggle")
                    yield Static("POSITION", id="position-indicator", classes="indicator off")
                    yield Button("Position on/off", id="position-toggle")
                    yield Button("Compass", id="source-compass")
                    yield Button("Wind vane", id="source-vane")
                with Horizontal(classes="row"):
                    yield Button("Set Reference Point", id="set-ref")
                    yield Button("Align with camera x-axis", id="align")
                    yield Button("Reset PIC", id="reset-pic", variant="warning")
                    yield Button("Reset Compass", id="reset-compass", variant="warning")
            with Vertical(classes="block"):
                yield Label("[b]Controller's Data[/b]")
                yield Static(id="controllers")
            with Vertical(classes="block"):
                yield Label("[b]Motor Thrust[/b]")
                with Horizontal(classes="row"):
                    yield Static(id="motors")
                    yield Input(placeholder="motor 1 %", id="m1")
                    yield Input(placeholder="motor 2 %", id="m2")
                    yield Button("Manual", id="motors-set")
                    yield Button("Stop", id="motors-stop", variant="error")
            with Vertical(classes="block"):
                yield Label("[b]Files[/b]")
                with Horizontal(classes="row"):
                    yield Input(placeholder="log file", id="log-path", value="flight.ashlog")
                    yield Button("Start", id="log-start")
                    yield Button("Stop", id="log-stop")
                    yield Input(placeholder="log to convert", id="csv-log")
                    yield Input(placeholder="CSV folder", id="csv-dir", value="csv")
                    yield Button("Convert", id="csv-convert")
            with Vertical(classes="block"):
                yield Label("[b]Faults[/b]")
                yield Static(id="faults")
            yield Static(id="events", classes="block")
        yield Footer()

    def on_mount(self) -> None:
        self.set_interval(self.live.max_wait_s, self._poll)
        self.set_interval(REFRESH_S, self.refresh_view)
        self.refresh_view()

    def _poll(self) -> None:
        self.live.poll()

    def refresh_view(self) -> None:
        if not self.is_running or not self.screen.is_mounted:
            return
        try:
            self._draw(self.live.core.snapshot())
        except NoMatches:      # a timer firing while the screen is being torn down
            pass

    def _draw(self, s: Snapshot) -> None:
        self.query_one("#sensors", Static).update(sensors_text(s))
        self.query_one("#faults", Static).update(faults_text(s))
        self.query_one("#controllers", Static).update(
            controller_text("Heading", s.heading, "deg", "N m") + "\n"
            + controller_text("Position", s.position, "m", "N")
            + f"\nsource {s.heading_source}  heading ref {_f(s.heading_reference_deg, '.1f', 'deg')}"
            f"  point ({s.position_reference_m[0]:.2f}, {s.position_reference_m[1]:.2f}) m"
            f"  camera x at {s.camera_x_heading_deg:.1f} deg  tether {s.tether_length_m:g} m")
        m = s.motors
        self.query_one("#motors", Static).update(
            f"Motor Thrust ({m.mode})\n 1: {m.motor1_pct:6.1f} % {m.motor1_thrust_n:5.2f} N\n"
            f" 2: {m.motor2_pct:6.1f} % {m.motor2_thrust_n:5.2f} N")
        for name, on in (("heading", s.heading.on), ("position", s.position.on)):
            indicator = self.query_one(f"#{name}-indicator", Static)
            indicator.set_class(on, "on")
            indicator.set_class(not on, "off")
        log = f"logging to {self.live.log_path}" if s.logging else "not logging"
        self.query_one("#events", Static).update(log + "\n" + "\n".join(s.events[-5:]))

    def on_button_pressed(self, event: Button.Pressed) -> None:
        core = self.live.core
        button = event.button.id
        try:
            if button == "heading-toggle":
                core.set_heading_control(not core.loop.heading_on)
            elif button == "position-toggle":
                core.set_position_control(not core.loop.position_on)
            elif button == "source-compass":
                core.select_heading_source("compass")
            elif button == "source-vane":
                core.select_heading_source("wind_vane")
            elif button == "set-ref":
                core.set_reference_point()
            elif button == "align":
                core.align_with_camera_x_axis()
            elif button == "motors-set":
                m1 = float(self.query_one("#m1", Input).value or 0)
                m2 = float(self.query_one("#m2", Input).value or 0)
                core.set_manual_motors(m1, m2)
            elif button == "motors-stop":
                core.stop_motors()
            elif button == "reset-pic":
                core.reset_pic()
            elif button == "reset-compass":
                core.reset_compass()
            elif button == "log-start":
                self.live.start_logging(self.query_one("#log-path", Input).value)
            elif button == "log-stop":
                self.live.stop_logging()
            elif button == "csv-convert":
                path = self.query_one("#csv-log", Input).value or self.live.log_path or ""
                out = self.query_one("#csv-dir", Input).value or "csv"
                if not path or not os.path.exists(path):
                    raise ValueError(f"convert: no log file {path!r}")
                report = export_csv(path, out)
                self.notify(f"wrote {len(report.files)} CSV files to {out}"
                            + ("; " + "; ".join(report.damage) if report.damage else ""))
        except (ValueError, TypeError, OSError) as exc:
            self.notify(str(exc), severity="error")
        # send at once (a button's packet should not wait for the next poll)
        self.live.poll()
        self.refresh_view()

    async def action_quit(self) -> None:
        self.exit()
