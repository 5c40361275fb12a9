"""The operator's commands (thesis 4.2.3-4.2.8), as methods of the core; each acts at the clock's now.

`OperatorCommands` is the part of `GroundStation` that the UI, the headless commands and the
bench's operator call: switching the controllers, the heading source, "Set Reference Point",
typed references, "Align with camera x-axis", manual motors and stop, the resets, the tether
length and heading Ts, and logging. Every command is an event (shown, and logged as a note). A
command that changes the motors queues a MOTORS at once, so it leaves with the next tick rather
than at the next 10 Hz repeat.
"""
from __future__ import annotations

import math
import numbers
from typing import TYPE_CHECKING

from groundstation.config import parse_heading_source
from groundstation.control.references import HeadingSource
from groundstation.core.log_sink import LogSink
from groundstation.core.timeline import us

if TYPE_CHECKING:       # the attributes the station gives this mixin
    from groundstation.clock import Clock
    from groundstation.config import GroundStationConfig
    from groundstation.core.control_loop import ControlLoop
    from groundstation.core.events import EventLog
    from groundstation.core.measurements import Measurements
    from groundstation.core.port import Port
    from groundstation.core.timeline import Timeline
    from groundstation.core.uplink import Uplink


class OperatorCommands:
    config: GroundStationConfig
    clock: Clock
    loop: ControlLoop
    _timeline: Timeline
    _measurements: Measurements
    _events: EventLog
    _uplink: Uplink
    _ports: tuple[Port, ...]

    def _command_time_us(self) -> int:
        return self._timeline.command_time_us()

    def _command_changed(self) -> None:      # the station's: a MOTORS now
        raise NotImplementedError

    # -- the controllers ----------------------------------------------------------------------
    def set_heading_control(self, on: bool) -> None:
        """Switch the heading controller on (from its reset state, at the next sample) or off."""
        t_us = self._command_time_us()
        self.loop.set_heading_on(bool(on))
        self._timeline.set_heading(bool(on), t_us)
        self._events.add(t_us, "heading_control", on=bool(on))
        self._command_changed()

    def set_position_control(self, on: bool) -> None:
        t_us = self._command_time_us()
        self.loop.set_position_on(bool(on))
        self._timeline.set_position(bool(on), t_us)
        self._events.add(t_us, "position_control", on=bool(on))
        self._command_changed()

    def select_heading_source(self, source: HeadingSource | str) -> None:
        """Compass (a fixed heading reference) or wind vane (follow the wind, 4.2.6)."""
        t_us = self._command_time_us()
        source = parse_heading_source(source, "heading source")
        self.loop.references.select_heading_source(source)
        self._events.add(t_us, "heading_source", source=source.value)

    # -- references -----------------------------------------------------------------------------
    def set_reference_point(self) -> None:
        """4.2.6: both references := the current position and heading-sensor reading.

        ValueError (nothing changed) if the selected heading sensor has no fresh reading.
        """
        t_us = self._command_time_us()
        m = self._measurements
        compass = m.fresh_compass(t_us)
        fix = m.fresh_camera(t_us)
        vane_source = self.loop.references.heading_source is HeadingSource.WIND_VANE
        if vane_source and m.vane_stuck:
            raise ValueError("set_reference_point: the wind vane is stuck (its reading has not "
                             f"moved for {self.config.vane_stuck_s:g} s): its direction is no "
                             "reference")
        if (vane_source and m.vane.direction_deg is not None and not m.vane_steady):
            raise ValueError(
                f"set_reference_point: the wind vane is unsteady (resultant length "
                f"{m.vane.resultant_length:.2f} < vane_min_resultant "
                f"{self.config.vane_min_resultant:g}): its direction is no reference")
        self.loop.references.set_reference_point(fix, compass, m.vane_deg_if_steady())
        refs = self.loop.references
        self._events.add(t_us, "reference_point", heading_ref_deg=refs.heading_reference_deg(),
                         position_ref_m=list(refs.position_reference_m))

    def set_heading_reference(self, heading_deg: float) -> None:
        """A typed-in heading reference (used while the source is the compass)."""
        t_us = self._command_time_us()
        self.loop.references.set_heading_reference(heading_deg)
        self._events.add(t_us, "heading_reference", heading_deg=float(heading_deg))

    def set_position_reference(self, x_cam_m: float, y_cam_m: float) -> None:
        """A typed-in reference point, metres along the camera's axes from the image centre."""
        t_us = self._command_time_us()
        self.loop.references.set_position_reference(x_cam_m, y_cam_m)
        self._events.add(t_us, "position_reference", x_m=float(x_cam_m), y_m=float(y_cam_m))

    def align_with_camera_x_axis(self) -> None:
        """4.2.5: the nose points along the camera's x axis now; store the compass heading."""
        t_us = self._command_time_us()
        compass = self._measurements.fresh_compass(t_us)
        if compass is None:
            raise ValueError("align with camera x-axis: no fresh compass reading")
        self.loop.alignment.align_with_camera_x_axis(compass)
        self._events.add(t_us, "align_camera_x", camera_x_heading_deg=compass)

    # -- the motors ------------------------------------------------------------------------------
    def set_manual_motors(self, motor1_pct: float, motor2_pct: float) -> None:
        """The operator's own command per motor (percent, sign = direction); controllers off."""
        t_us = self._command_time_us()
        command = self.loop.set_manual(motor1_pct, motor2_pct)
        self._timeline.stop_controllers()
        self._events.add(t_us, "manual_motors", motor1_pct=command.motor1_pct,
                         motor2_pct=command.motor2_pct)
        self._command_changed()

    def stop_motors(self) -> None:
        """Both controllers off and both motors stopped."""
        self.set_manual_motors(0.0, 0.0)

    # -- the gondola -----------------------------------------------------------------------------
    def reset_pic(self) -> None:
        """4.2.3: one RESET_PIC packet, sent with the next tick."""
        t_us = self._command_time_us()
        self._uplink.queue_one_shot("RESET_PIC", self._uplink.reset_pic(), t_us)
        self._events.add(t_us, "reset_pic")

    def reset_compass(self) -> None:
        """4.2.4: one RESET_COMPASS packet, sent with the next tick."""
        t_us = self._command_time_us()
        self._uplink.queue_one_shot("RESET_COMPASS", self._uplink.reset_compass(), t_us)
        self._events.add(t_us, "reset_compass")

    # -- designs ---------------------------------------------------------------------------------
    def set_tether_length(self, tether_length_m: float) -> None:
        """Picks the nearest position design (5.2.4; reset) and sets the camera's height."""
        t_us = self._command_time_us()
        if not (isinstance(tether_length_m, numbers.Real) and math.isfinite(tether_length_m)
                and tether_length_m > 0):
            raise ValueError(f"tether_length_m: expected a positive number of metres, "
                             f"got {tether_length_m!r}")
        self.loop.set_tether_length(float(tether_length_m))
        self._measurements.tether_length_m = float(tether_length_m)
        self._events.add(t_us, "tether_length", tether_length_m=float(tether_length_m),
                         design=self.loop.position.design.name)
        self._command_changed()

    def set_heading_ts(self, ts_s: float) -> None:
        """Change the heading design (0.5 s: eq 5.11, 1.0 s: eq 5.13); it starts reset."""
        t_us = self._command_time_us()
        self.loop.set_heading_ts(ts_s)
        self._timeline.set_heading_ts(us(ts_s), t_us)
        self._events.add(t_us, "heading_ts", ts_s=float(ts_s),
                         design=self.loop.heading.design.name)
        self._command_changed()

    # -- the log (4.2.8) -------------------------------------------------------------------------
    def start_logging(self, sink: LogSink) -> None:
        """Log from now on: packets received and sent, a control record per sample, notes."""
        if not isinstance(sink, LogSink):
            raise TypeError(f"log sink: expected a protocol.log.LogWriter-like object, got {sink!r}")
        self._attach_log(sink)  # first: packets due up to now are sent after this call, so logged
        t_us = self._command_time_us()
        self._events.add(t_us, "log_start", config=self.config.to_dict(),
                         tether_length_m=self._measurements.tether_length_m,
                         heading_ts_s=self._timeline.heading_ts_us / 1e6,
                         camera_x_heading_deg=self.loop.alignment.camera_x_heading_deg)

    def stop_logging(self) -> LogSink | None:
        """Stop logging; returns the sink (the caller closes it)."""
        t_us = self._command_time_us()
        sink = self._log
        if sink is None:
            return None
        for port in self._ports:
            port.flush_log(t_us)
        self._events.add(t_us, "log_stop")
        self._attach_log(None)
        return sink

    @property
    def logging(self) -> bool:
        return self._log is not None

    def note(self, text: str, t_s: float | None = None) -> None:
        """A driver's event for the UI and the log (a port lost, reconnected, ...)."""
        if t_s is not None:
            t_us = self._timeline.time_us(t_s)
        else:
            t_us = self._command_time_us()
        self._timeline.advance(t_us)
        self._events.add(t_us, "note", text=str(text))

    _log: LogSink | None

    def _attach_log(self, sink: LogSink | None) -> None:
        raise NotImplementedError
