"""The ground station's sans-IO core (thesis 4.2): bytes and times in, bytes and state out.

    gs = GroundStation(GroundStationConfig.from_mapping(scenario.get("groundstation")), clock)
    gs.feed_radio(data, t_s)     # bytes from the radio port, any chunking
    gs.feed_camera(data, t_s)    # bytes from the camera tracker's port
    out = gs.tick(t_s)           # bytes to write to the radio port now
    gs.next_deadline_s()         # when tick() next has something to do (for an event loop)
    gs.snapshot()                # state for a UI

Time. Every call takes the time it happens at (`t_s`, seconds on the injected clock; omitted, the
clock is asked). Time must not run backwards. Internally all instants are integer microseconds
on grids that share the first time the core saw as origin: MOTORS every 0.1 s, HEARTBEAT every
1 s, heading samples every Ts (0.5 or 1.0 s), position samples every 1.0 s. Each call first
handles every instant that has come due, in time order, *then* its own bytes, so a sample at t_k
uses the latest reading received strictly before t_k however the calls are interleaved and
however late they come (a zero-order hold, as the thesis's simulations sampled the model). A
late tick does not burst repeats: only the last due MOTORS and HEARTBEAT instant sends; every
controller instant still steps.

Faulty packets. The receivers hand out only packets that passed signature, stop byte,
Fletcher-8 and field-range checks (protocol's parser builds no object for anything else), and
readings, link health and so the controllers are fed from those alone. A fault is a number in
the counters, nothing more.

Link health. No valid radio packet for `link_timeout_s` -> the radio link is lost: the
controllers are reset and stop commanding, a manual command falls to STOP, MOTORS keeps going at
10 Hz with zero thrust (an explicit stop is faster than the firmware's 500 ms motor timeout and
holds if only the downlink died). The next valid packet restores the link; controllers that are
on resume from their reset state at their next sample. The camera port has its own monitor:
the position controller waits (zero output, reset) without a fresh valid camera fix.

Wind vane. The vane's direction is low-passed on the unit circle (`WindVaneFilter`); while the
filter's resultant length is below `vane_min_resultant` (a gust spinning the vane, thesis 6.1)
its direction means nothing, so the vane-source heading reference holds the last steady direction
and "Set Reference Point" is refused; the change each way is an event ("wind_vane").
"""
from __future__ import annotations

import json
import math
import numbers
from collections import deque
from typing import Any, Callable

from protocol.camera import CameraParser
from protocol.link import LinkParser
from protocol.sigframe import Packet

from groundstation.calibration import Calibration
from groundstation.clock import Clock
from groundstation.config import GroundStationConfig, parse_heading_source
from groundstation.control.mixing import MotorCommand
from groundstation.control.references import HeadingSource
from groundstation.core.control_loop import ControlInputs, ControlLoop
from groundstation.core.link_monitor import LinkMonitor, LinkState
from groundstation.core.log_sink import LogSink
from groundstation.core.readings import (CameraReading, GpsReading, ImuReading, camera_reading,
                                         gps_reading, imu_reading)
from groundstation.core.receiver import PortReceiver
from groundstation.core.schedule import PeriodicSchedule
from groundstation.core.snapshot import (ControllerView, LinkView, MotorView, Snapshot,
                                         estimated_thrust_n)
from groundstation.core.uplink import Uplink

MOTOR_PERIOD_US = 100_000        # MOTORS repeated at 10 Hz (docs/architecture.md)
HEARTBEAT_PERIOD_US = 1_000_000  # at least 1 Hz
POSITION_PERIOD_US = 1_000_000   # 5.2.2: Ts = 1.0 s
RAW_FLUSH_BYTES = 4096           # log garbage in bounded records even if no packet completes
MAX_EVENTS = 50                  # notes kept for the UI


def _us(seconds: float) -> int:
    return int(round(seconds * 1e6))


class GroundStation:
    def __init__(self, config: GroundStationConfig | None = None, clock: Clock | None = None,
                 log: LogSink | None = None) -> None:
        if config is None:
            config = GroundStationConfig()
        if not isinstance(config, GroundStationConfig):
            raise TypeError(f"config: expected a GroundStationConfig, got {config!r}")
        if clock is None or not callable(getattr(clock, "now_s", None)):
            raise TypeError(f"clock: expected a Clock (with now_s()), got {clock!r}")
        self.config = config
        self.clock = clock
        self.calibration = Calibration(config.calibration)
        self._vane = self.calibration.wind_vane_filter()
        self._vane_steady = True       # the first sample has resultant length 1
        self._radio = PortReceiver("radio", LinkParser("down"), {"IMU": ("seq", 256)})
        self._camera = PortReceiver("camera", CameraParser(), {"TRACK": ("frame", 65536)})
        timeout_us = _us(config.link_timeout_s)
        self._timeout_us = timeout_us
        self._radio_link = LinkMonitor("radio", timeout_us)
        self._camera_link = LinkMonitor("camera", timeout_us)
        self.loop = ControlLoop(
            heading_ts_s=config.heading_ts_s, tether_length_m=config.tether_length_m,
            heading_source=config.heading_source,
            heading_reference_deg=config.heading_reference_deg,
            position_reference_m=config.position_reference_m, calibration=config.calibration,
            mixer=config.mixer, heading_on=config.heading_on, position_on=config.position_on)
        self._uplink = Uplink()
        # packets decided but not yet handed out by tick(): (t_us, kind, what)
        self._out: list[tuple[int, str, Any]] = []
        self._tether_length_m = config.tether_length_m
        self._heading_ts_us = _us(config.heading_ts_s)
        # latest readings (the zero-order hold) and when each arrived
        self._imu: ImuReading | None = None
        self._gps: GpsReading | None = None
        self._camera_reading: CameraReading | None = None
        self._compass: tuple[float, int] | None = None        # last valid compass, its time
        self._camera_fix: tuple[float, float, int] | None = None  # last valid fix (camera axes)
        # time and schedules: created at the first time seen
        self._origin_us: int | None = None
        self._now_us = 0
        self._wake_us = 0
        self._motor_sched: PeriodicSchedule | None = None
        self._heartbeat_sched: PeriodicSchedule | None = None
        self._heading_sched: PeriodicSchedule | None = None
        self._position_sched: PeriodicSchedule | None = None
        self._log: LogSink | None = None
        self._raw_pending = {"radio-down": bytearray(), "camera": bytearray()}
        self._events: deque[str] = deque(maxlen=MAX_EVENTS)
        self._event_count = 0
        self._packet_listeners: list[Callable[[str, Packet, float], None]] = []
        if log is not None:
            self.start_logging(log)

    # == bytes in, bytes out ================================================================
    def feed_radio(self, data: bytes, t_s: float | None = None) -> None:
        """Bytes received on the radio port (IMU and GPS packets), at t_s."""
        t_us = self._time_us(t_s)
        self._advance(t_us)
        packets = self._radio.feed(data)
        self._log_raw("radio-down", data, t_us, bool(packets))
        if not packets:
            return
        t = t_us / 1e6
        for listener in self._packet_listeners:
            for p in packets:
                listener("radio", p, t)
        cal = self.calibration
        for p in packets:
            if p.name == "IMU":
                reading = imu_reading(p.fields, t, cal)
                self._imu = reading
                if reading.compass_deg is not None:
                    self._compass = (reading.compass_deg, t_us)
                self._vane.update(reading.wind_from_deg, t)
                self._follow_wind_vane(t_us)
            elif p.name == "GPS":
                self._gps = gps_reading(p.fields, t, cal)
        if self._radio_link.saw_valid(t_us):
            self._event(t_us, "link", port="radio", state="ok")
            self._wake_us = 0

    def feed_camera(self, data: bytes, t_s: float | None = None) -> None:
        """Bytes received on the camera tracker's port (TRACK packets), at t_s."""
        t_us = self._time_us(t_s)
        self._advance(t_us)
        packets = self._camera.feed(data)
        self._log_raw("camera", data, t_us, bool(packets))
        if not packets:
            return
        t = t_us / 1e6
        for listener in self._packet_listeners:
            for p in packets:
                listener("camera", p, t)
        for p in packets:
            reading = camera_reading(p.fields, t, self.calibration, self._tether_length_m,
                                     self.config.camera_height_m)
            self._camera_reading = reading
            if reading.valid:
                self._camera_fix = (reading.x_m, reading.y_m, t_us)
        if self._camera_link.saw_valid(t_us):
            self._event(t_us, "link", port="camera", state="ok")
            self._wake_us = 0

    def tick(self, t_s: float | None = None) -> bytes:
        """Everything due up to t_s; returns the bytes to write to the radio port now.

        Repeats decided since the last tick (feeds advance time too) are coalesced: only the
        latest MOTORS and the latest HEARTBEAT go out, so a rarely called tick never bursts
        stale commands; one-shot commands (resets) are all sent, in order.
        """
        self._advance(self._time_us(t_s))
        pending = self._out
        if not pending:
            return b""
        self._out = []
        last = {kind: i for i, (_, kind, _) in enumerate(pending)}
        uplink = self._uplink
        out = bytearray()
        for i, (t_us, kind, what) in enumerate(pending):
            if kind == "MOTORS":
                if last[kind] != i:
                    continue
                packet = uplink.motors(what)
            elif kind == "HEARTBEAT":
                if last[kind] != i:
                    continue
                packet = uplink.heartbeat(what)
            else:
                packet = what
            out += packet
            if self._log is not None:
                self._log.write("radio-up", t_us, packet)
        return bytes(out)

    def add_packet_listener(self, listener: Callable[[str, Packet, float], None]) -> None:
        """`listener(port, packet, t_s)` for every packet the receivers deliver ("radio" or
        "camera"), before the core uses it: what a test rig audits (were any of the packets
        that reached the controllers corrupt?). Delivered packets only; faults stay counters."""
        self._packet_listeners.append(listener)

    def next_deadline_s(self) -> float | None:
        """The next instant at which tick() has something to do (None before the first call)."""
        if self._origin_us is None:
            return None
        return self._next_instant()[0] / 1e6

    # == operator commands ==================================================================
    def set_heading_control(self, on: bool) -> None:
        """Switch the heading controller on (from its reset state, at the next sample) or off."""
        t_us = self._command_time_us()
        self.loop.set_heading_on(bool(on))
        self._heading_sched = self._schedule_after(self._heading_ts_us, t_us) if on else None
        self._event(t_us, "heading_control", on=bool(on))
        self._command_changed()

    def set_position_control(self, on: bool) -> None:
        t_us = self._command_time_us()
        self.loop.set_position_on(bool(on))
        self._position_sched = self._schedule_after(POSITION_PERIOD_US, t_us) if on else None
        self._event(t_us, "position_control", on=bool(on))
        self._command_changed()

    def select_heading_source(self, source: HeadingSource | str) -> None:
        """Compass (a fixed heading reference) or wind vane (follow the wind, 4.2.6)."""
        t_us = self._command_time_us()
        source = parse_heading_source(source, "heading source")
        self.loop.references.select_heading_source(source)
        if source is HeadingSource.WIND_VANE and self._vane_steady:
            self.loop.references.update_wind_vane(self._vane.direction_deg)
        self._event(t_us, "heading_source", source=source.value)

    def set_reference_point(self) -> None:
        """4.2.6: both references := the current position and heading-sensor reading.

        ValueError (nothing changed) if the selected heading sensor has no fresh reading.
        """
        t_us = self._command_time_us()
        compass = self._fresh_compass(t_us)
        fix = self._fresh_camera(t_us)
        if (self.loop.references.heading_source is HeadingSource.WIND_VANE
                and self._vane.direction_deg is not None and not self._vane_steady):
            raise ValueError(
                f"set_reference_point: the wind vane is unsteady (resultant length "
                f"{self._vane.resultant_length:.2f} < vane_min_resultant "
                f"{self.config.vane_min_resultant:g}): its direction is no reference")
        self.loop.references.set_reference_point(fix, compass, self._steady_vane_deg())
        refs = self.loop.references
        self._event(t_us, "reference_point", heading_ref_deg=refs.heading_reference_deg(),
                    position_ref_m=list(refs.position_reference_m))

    def set_heading_reference(self, heading_deg: float) -> None:
        """A typed-in heading reference (used while the source is the compass)."""
        t_us = self._command_time_us()
        self.loop.references.set_heading_reference(heading_deg)
        self._event(t_us, "heading_reference", heading_deg=float(heading_deg))

    def set_position_reference(self, x_cam_m: float, y_cam_m: float) -> None:
        """A typed-in reference point, metres along the camera's axes from the image centre."""
        t_us = self._command_time_us()
        self.loop.references.set_position_reference(x_cam_m, y_cam_m)
        self._event(t_us, "position_reference", x_m=float(x_cam_m), y_m=float(y_cam_m))

    def align_with_camera_x_axis(self) -> None:
        """4.2.5: the nose points along the camera's x axis now; store the compass heading."""
        t_us = self._command_time_us()
        compass = self._fresh_compass(t_us)
        if compass is None:
            raise ValueError("align with camera x-axis: no fresh compass reading")
        self.loop.alignment.align_with_camera_x_axis(compass)
        self._event(t_us, "align_camera_x", camera_x_heading_deg=compass)

    def set_manual_motors(self, motor1_pct: float, motor2_pct: float) -> None:
        """The operator's own command per motor (percent, sign = direction); controllers off."""
        t_us = self._command_time_us()
        command = self.loop.set_manual(motor1_pct, motor2_pct)
        self._heading_sched = self._position_sched = None
        self._event(t_us, "manual_motors", motor1_pct=command.motor1_pct,
                    motor2_pct=command.motor2_pct)
        self._command_changed()

    def stop_motors(self) -> None:
        """Both controllers off and both motors stopped."""
        self.set_manual_motors(0.0, 0.0)

    def reset_pic(self) -> None:
        """4.2.3: one RESET_PIC packet, sent with the next tick."""
        t_us = self._command_time_us()
        self._send("RESET_PIC", self._uplink.reset_pic(), t_us)
        self._event(t_us, "reset_pic")

    def reset_compass(self) -> None:
        """4.2.4: one RESET_COMPASS packet, sent with the next tick."""
        t_us = self._command_time_us()
        self._send("RESET_COMPASS", self._uplink.reset_compass(), t_us)
        self._event(t_us, "reset_compass")

    def set_tether_length(self, tether_length_m: float) -> None:
        """Picks the nearest position design (5.2.4; reset) and sets the camera's height."""
        t_us = self._command_time_us()
        if not (isinstance(tether_length_m, numbers.Real) and math.isfinite(tether_length_m)
                and tether_length_m > 0):
            raise ValueError(f"tether_length_m: expected a positive number of metres, "
                             f"got {tether_length_m!r}")
        self.loop.set_tether_length(float(tether_length_m))
        self._tether_length_m = float(tether_length_m)
        self._event(t_us, "tether_length", tether_length_m=float(tether_length_m),
                    design=self.loop.position.design.name)
        self._command_changed()

    def set_heading_ts(self, ts_s: float) -> None:
        """Change the heading design (0.5 s: eq 5.11, 1.0 s: eq 5.13); it starts reset."""
        t_us = self._command_time_us()
        self.loop.set_heading_ts(ts_s)
        self._heading_ts_us = _us(ts_s)
        if self._heading_sched is not None:
            self._heading_sched = self._schedule_after(self._heading_ts_us, t_us)
        self._event(t_us, "heading_ts", ts_s=float(ts_s), design=self.loop.heading.design.name)
        self._command_changed()

    def start_logging(self, sink: LogSink) -> None:
        """Log from now on: packets received and sent, a control record per sample, notes."""
        if not isinstance(sink, LogSink):
            raise TypeError(f"log sink: expected a protocol.log.LogWriter-like object, got {sink!r}")
        for pending in self._raw_pending.values():
            pending.clear()
        self._log = sink   # first: packets due up to now are sent after this call, so logged
        t_us = self._command_time_us()
        self._event(t_us, "log_start", config=self.config.to_dict(),
                    tether_length_m=self._tether_length_m,
                    heading_ts_s=self._heading_ts_us / 1e6,
                    camera_x_heading_deg=self.loop.alignment.camera_x_heading_deg)

    def stop_logging(self) -> LogSink | None:
        """Stop logging; returns the sink (the caller closes it)."""
        t_us = self._command_time_us()
        sink = self._log
        if sink is None:
            return None
        for stream, pending in self._raw_pending.items():
            if pending:
                sink.write(stream, t_us, bytes(pending))
                pending.clear()
        self._event(t_us, "log_stop")
        self._log = None
        return sink

    @property
    def logging(self) -> bool:
        return self._log is not None

    def note(self, text: str, t_s: float | None = None) -> None:
        """A driver's event for the UI and the log (a port lost, reconnected, ...)."""
        t_us = self._time_us(t_s) if t_s is not None else self._command_time_us()
        self._advance(t_us)
        self._event(t_us, "note", text=str(text))

    # == state for a UI =====================================================================
    def snapshot(self) -> Snapshot:
        loop = self.loop
        sample = loop.last_sample
        t_us = self._now_us
        command = loop.command(self._radio_link.state is LinkState.OK)
        mixer = self.config.mixer
        heading_view = ControllerView(
            on=loop.heading_on, state=loop.heading_state, design=loop.heading.design.name,
            sample_period_s=loop.heading.sample_period_s,
            # the reference in force now (a typed one shows at once, not up to one Ts later);
            # measurement, error and output are what the controller last acted on
            reference=loop.references.heading_reference_deg(),
            measurement=_opt(sample.heading_deg) if sample else None,
            error=_opt(sample.heading_error_deg) if sample else None,
            output=loop.u1_nm, saturated=loop.u1_nm is not None and loop.heading.saturated,
            last_sample_t_s=sample.t_us / 1e6 if sample else None)
        position_view = ControllerView(
            on=loop.position_on, state=loop.position_state, design=loop.position.design.name,
            sample_period_s=loop.position.sample_period_s,
            reference=_opt(sample.pos_ref_body_m[0]) if sample else None,
            measurement=_opt(sample.pos_body_m[0]) if sample else None,
            error=_opt(sample.pos_error_m) if sample else None,
            output=loop.u2_n, saturated=loop.u2_n is not None and loop.position.saturated,
            last_sample_t_s=sample.t_us / 1e6 if sample else None)
        imu = self._imu
        motors = MotorView(
            mode="manual" if loop.manual else "controllers",
            motor1_pct=command.motor1_pct, motor2_pct=command.motor2_pct,
            motor1_thrust_n=estimated_thrust_n(command.motor1_permille, mixer),
            motor2_thrust_n=estimated_thrust_n(command.motor2_permille, mixer),
            motor1_applied_pct=imu.motor1_applied_pct if imu else None,
            motor2_applied_pct=imu.motor2_applied_pct if imu else None)
        link = LinkView(
            radio=self._radio_link.state.value, camera=self._camera_link.state.value,
            radio_age_s=self._radio_link.age_s(t_us), camera_age_s=self._camera_link.age_s(t_us),
            radio_losses=self._radio_link.losses, camera_losses=self._camera_link.losses)
        return Snapshot(
            t_s=t_us / 1e6, imu=imu, gps=self._gps, camera=self._camera_reading,
            wind_from_filtered_deg=self._vane.direction_deg,
            wind_vane_steady=self._vane_steady,
            radio_counters=self._radio.counters(), camera_counters=self._camera.counters(),
            sent=dict(self._uplink.sent), link=link, heading=heading_view,
            position=position_view, motors=motors,
            heading_source=loop.references.heading_source.value,
            heading_reference_deg=loop.references.heading_reference_deg(),
            position_reference_m=loop.references.position_reference_m,
            camera_x_heading_deg=loop.alignment.camera_x_heading_deg,
            tether_length_m=self._tether_length_m, logging=self.logging,
            events=tuple(self._events))

    def events_since(self, count: int) -> tuple[int, list[str]]:
        """(events so far, the texts of those after the first `count` that are still kept)."""
        new = self._event_count - count
        if new <= 0:
            return self._event_count, []
        return self._event_count, list(self._events)[-new:]

    @property
    def latest_imu(self) -> ImuReading | None:
        return self._imu

    @property
    def radio_link_state(self) -> LinkState:
        return self._radio_link.state

    @property
    def motor_command(self) -> MotorCommand:
        """The command the next MOTORS packet carries."""
        return self.loop.command(self._radio_link.state is LinkState.OK)

    # == internals ==========================================================================
    def _time_us(self, t_s: float | None) -> int:
        if t_s is None:
            t_s = self.clock.now_s()
        if t_s.__class__ is float and 0.0 <= t_s < math.inf:     # the common case, cheaply
            t_us = int(round(t_s * 1e6))
            if t_us < self._now_us and self._origin_us is not None:
                raise ValueError(f"t_s: time ran backwards ({t_s!r} s after "
                                 f"{self._now_us / 1e6!r} s)")
            return t_us
        if isinstance(t_s, bool) or not isinstance(t_s, numbers.Real) or not math.isfinite(t_s):
            raise ValueError(f"t_s: expected a finite time in seconds, got {t_s!r}")
        if t_s < 0:
            raise ValueError(f"t_s: expected a time >= 0 s, got {t_s!r}")
        t_us = _us(t_s)
        if self._origin_us is not None and t_us < self._now_us:
            raise ValueError(f"t_s: time ran backwards ({t_s!r} s after {self._now_us / 1e6!r} s)")
        return t_us

    def _follow_wind_vane(self, t_us: int) -> None:
        """After a vane sample: the vane reference follows the filter while it is steady and
        holds its last steady direction while it is not (thesis 6.1's gusts spin the vane)."""
        vane = self._vane
        steady = vane.resultant_length >= self.config.vane_min_resultant
        if steady != self._vane_steady:
            self._vane_steady = steady
            held = None if steady else self.loop.references.wind_vane_deg
            self._event(t_us, "wind_vane", state="steady" if steady else "unsteady",
                        resultant_length=round(vane.resultant_length, 3),
                        **({"holding_deg": round(held, 2)} if held is not None else {}))
        if steady:
            self.loop.references.update_wind_vane(vane.direction_deg)

    def _steady_vane_deg(self) -> float | None:
        """The filtered vane direction if it means something now, else None."""
        return self._vane.direction_deg if self._vane_steady else None

    def _command_time_us(self) -> int:
        """Operator commands act at the clock's now, or at the latest time fed if that is later
        (a bench may feed exact arrival times ahead of a coarser clock)."""
        t_s = self.clock.now_s()
        t_us = max(_us(t_s), self._now_us) if self._origin_us is not None else self._time_us(t_s)
        self._advance(t_us)
        return t_us

    def _start(self, t_us: int) -> None:
        self._origin_us = t_us
        self._now_us = t_us
        self._motor_sched = PeriodicSchedule(MOTOR_PERIOD_US, t_us)
        self._heartbeat_sched = PeriodicSchedule(HEARTBEAT_PERIOD_US, t_us)
        if self.loop.heading_on:
            self._heading_sched = PeriodicSchedule(self._heading_ts_us, t_us)
        if self.loop.position_on:
            self._position_sched = PeriodicSchedule(POSITION_PERIOD_US, t_us)

    def _schedule_after(self, period_us: int, t_us: int) -> PeriodicSchedule:
        assert self._origin_us is not None
        sched = PeriodicSchedule(period_us, self._origin_us)
        sched.start_after(t_us)
        self._wake_us = 0
        return sched

    def _next_instant(self) -> tuple[int, int]:
        """(time, kind) of the next thing to do; kinds in tie order: 0 link, 1 control,
        2 motors, 3 heartbeat."""
        best = (self._motor_sched.next_us, 2)  # type: ignore[union-attr]
        hb = self._heartbeat_sched.next_us  # type: ignore[union-attr]
        if hb < best[0]:
            best = (hb, 3)
        for sched in (self._heading_sched, self._position_sched):
            if sched is not None and (sched.next_us, 1) < best:
                best = (sched.next_us, 1)
        for monitor in (self._radio_link, self._camera_link):
            deadline = monitor.deadline_us()
            if deadline is not None and (deadline, 0) < best:
                best = (deadline, 0)
        return best

    def _advance(self, t_us: int) -> None:
        if self._origin_us is None:
            self._start(t_us)
        if t_us < self._wake_us:        # fast path: nothing can be due
            self._now_us = t_us
            return
        while True:
            when, kind = self._next_instant()
            if when > t_us:
                self._wake_us = when
                break
            self._now_us = when
            if kind == 0:
                self._expire_links(when)
            elif kind == 1:
                self._control_instant(when)
            elif kind == 2:
                sched = self._motor_sched
                assert sched is not None
                if sched.is_last_due(t_us):
                    self._send("MOTORS", self.motor_command, when)
                sched.advance()
            else:
                sched = self._heartbeat_sched
                assert sched is not None
                if sched.is_last_due(t_us):
                    self._send("HEARTBEAT", when, when)
                sched.advance()
        self._now_us = t_us

    def _expire_links(self, t_us: int) -> None:
        if self._radio_link.expire(t_us):
            self.loop.drop_to_safe()
            self._event(t_us, "link", port="radio", state="lost")
            self._command_changed()
        if self._camera_link.expire(t_us):
            self._event(t_us, "link", port="camera", state="lost")

    def _control_instant(self, t_us: int) -> None:
        h, p = self._heading_sched, self._position_sched
        heading_due = h is not None and h.next_us == t_us
        position_due = p is not None and p.next_us == t_us
        sample = self.loop.sample(t_us, self._inputs(t_us), heading_due, position_due)
        if heading_due:
            h.advance()  # type: ignore[union-attr]
        if position_due:
            p.advance()  # type: ignore[union-attr]
        if self._log is not None:
            self._log.control(t_us, sample.record_fields())

    def _inputs(self, t_us: int) -> ControlInputs:
        link_ok = self._radio_link.state is LinkState.OK
        fix = self._fresh_camera(t_us)
        imu = self._imu
        return ControlInputs(link_ok=link_ok, compass_deg=self._fresh_compass(t_us),
                             camera_m=fix, gps_fix=bool(imu and imu.gps_fix))

    def _fresh_compass(self, t_us: int) -> float | None:
        c = self._compass
        if c is None or t_us - c[1] > self._timeout_us:
            return None
        return c[0]

    def _fresh_camera(self, t_us: int) -> tuple[float, float] | None:
        f = self._camera_fix
        if f is None or t_us - f[2] > self._timeout_us:
            return None
        return f[0], f[1]

    def _command_changed(self) -> None:
        """Send the new command at once, not at the next 10 Hz repeat."""
        self._send("MOTORS", self.motor_command, self._now_us)
        self._wake_us = 0

    def _send(self, kind: str, what: Any, t_us: int) -> None:
        """Queue a packet for the next tick: MOTORS (a MotorCommand), HEARTBEAT (its time in
        us), or the bytes of a one-shot. Encoded (and logged) when tick() hands it out."""
        self._out.append((t_us, kind, what))

    def _log_raw(self, stream: str, data: bytes, t_us: int, completed: bool) -> None:
        # One record per completed packet (with any garbage before it), at its arrival time:
        # replaying the log through the same parser gives the same packets at the same times.
        if self._log is None:
            return
        pending = self._raw_pending[stream]
        pending += data
        if completed or len(pending) >= RAW_FLUSH_BYTES:
            self._log.write(stream, t_us, bytes(pending))
            pending.clear()

    def _event(self, t_us: int, event: str, **details: Any) -> None:
        """An operator action or a link event: shown in the UI, logged as a JSON note."""
        text = json.dumps({"event": event, **details}, default=str)
        summary = event if not details else f"{event} " + " ".join(
            f"{k}={v}" for k, v in details.items() if k != "config")
        self._events.append(f"{t_us / 1e6:9.2f} s  {summary}")
        self._event_count += 1
        if self._log is not None:
            self._log.note(t_us, text)


def _opt(value: float) -> float | None:
    return None if math.isnan(value) else value

