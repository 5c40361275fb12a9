"""The ground station's sans-IO core (thesis 4.2): bytes and times in, bytes and state out.

    gs = GroundStation(GroundStationConfig.from_mapping(scenario.get("groundstation")), clock)
    gs.feed_radio(data, t_s)     # bytes from the radio port, any chunking
    gs.feed_camera(data, t_s)    # bytes from the camera tracker's port
    out = gs.tick(t_s)           # bytes to write to the radio port now
    gs.next_deadline_s()         # when tick() next has something to do (for an event loop)
    gs.snapshot()                # state for a UI

The core is its parts, wired here:
- `Timeline` (timeline.py): the time, the grids (MOTORS, HEARTBEAT, controller samples) and the
  ports' deadlines, run in order before each call's own bytes (a zero-order hold);
- two `Port`s (port.py), one class for the radio and the camera alike: protocol's parser and
  counters, the link monitor, the listeners, the raw log;
- `Measurements` (measurements.py): the latest readings and what the controllers take from them;
- `ControlLoop` (control_loop.py): the controllers, references and mixing;
- `Uplink` (uplink.py): the packets to the gondola, queued and coalesced per tick;
- `OperatorCommands` (operator.py): the operator's commands, as methods of this class;
- `EventLog` (events.py) and the snapshot (snapshot.py).

Time. Every call takes the time it happens at (`t_s`, seconds on the injected clock; omitted, the
clock is asked). Time must not run backwards.

Faulty packets. The receivers hand out only packets that passed signature, stop byte,
Fletcher-8 and field-range checks (protocol's parser builds no object for anything else), and
of those only the ones that pass the plausibility checks (groundstation/plausibility.py: what
Fletcher-8 lets through); readings, link health and so the controllers are fed from those
alone. A fault is a number in the counters (and an event), nothing more.

Link health. No valid radio packet for `link_timeout_s` -> the radio link is lost: the
controllers are reset and stop commanding, a manual command falls to STOP, MOTORS keeps going at
10 Hz with zero thrust (an explicit stop is faster than the firmware's 500 ms motor timeout and
holds if only the downlink died). The next valid packet restores the link; controllers that are
on resume from their reset state at their next sample. The camera port has its own monitor.
A controller that was running and loses its source (compass flagged or stale, camera fix
lost, vane stuck) holds and resumes bumplessly (control_loop.py, docs/faults.md); the faults in
force are in `snapshot().faults`.
"""
from __future__ import annotations

from typing import Callable

from protocol.camera import CameraParser
from protocol.link import LinkParser
from protocol.sigframe import Packet

from groundstation.calibration import Calibration
from groundstation.clock import Clock
from groundstation.config import GroundStationConfig
from groundstation.control.mixing import MotorCommand
from groundstation.core.control_loop import ControlInputs, ControlLoop
from groundstation.core.events import EventLog
from groundstation.core.link_monitor import LinkState
from groundstation.core.log_sink import LogSink
from groundstation.core.measurements import Measurements
from groundstation.core.operator import OperatorCommands
from groundstation.core.port import Port
from groundstation.core.readings import ImuReading
from groundstation.core.snapshot import Snapshot, station_snapshot
from groundstation.core.timeline import Timeline, us
from groundstation.core.uplink import Uplink

CAMERA_LINK_LOST = "camera link lost"


class GroundStation(OperatorCommands):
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
        timeout_us = us(config.link_timeout_s)
        self._events = EventLog()
        limits = config.plausibility
        self._radio = Port("radio", "radio-down", LinkParser("down"), {"IMU": ("seq", 256)},
                           timeout_us, self._events, limits)
        self._camera = Port("camera", "camera", CameraParser(), {"TRACK": ("frame", 65536)},
                            timeout_us, self._events, limits)
        self._ports = (self._radio, self._camera)
        self.loop = ControlLoop(
            heading_ts_s=config.heading_ts_s, tether_length_m=config.tether_length_m,
            heading_source=config.heading_source,
            heading_reference_deg=config.heading_reference_deg,
            position_reference_m=config.position_reference_m, calibration=config.calibration,
            mixer=config.mixer, heading_on=config.heading_on, position_on=config.position_on,
            position_hold_s=config.position_hold_s)
        self._measurements = m = Measurements(config, self.calibration, timeout_us, self._events)
        self.loop.references.follow_wind_vane(m.steady_vane_deg)
        self._radio.consume("IMU", m.on_imu)
        self._radio.consume("GPS", m.on_gps)
        self._camera.consume("TRACK", m.on_track)
        self._uplink = Uplink()
        imu_track = self._radio.tracks.get("IMU")
        if imu_track is not None:
            imu_track.uplink_sent = self._uplink.sent_since
            m.imu_track = imu_track
        self._timeline = Timeline(
            us(config.heading_ts_s), (self._radio.link, self._camera.link),
            on_links=self._expire_links, on_control=self._control_instant,
            on_motors=self._motors_instant, on_heartbeat=self._heartbeat_instant,
            heading_on=self.loop.heading_on, position_on=self.loop.position_on,
            clock_now_s=clock.now_s)
        self._log: LogSink | None = None
        if log is not None:
            self.start_logging(log)

    # == bytes in, bytes out ================================================================
    def feed_radio(self, data: bytes, t_s: float | None = None) -> None:
        """Bytes received on the radio port (IMU and GPS packets), at t_s."""
        timeline = self._timeline
        t_us = timeline.enter(t_s)
        if self._radio.feed(data, t_us):
            timeline.wake_us = 0        # a link deadline appeared: look again

    def feed_camera(self, data: bytes, t_s: float | None = None) -> None:
        """Bytes received on the camera tracker's port (TRACK packets), at t_s."""
        timeline = self._timeline
        t_us = timeline.enter(t_s)
        if self._camera.feed(data, t_us):
            timeline.wake_us = 0

    def tick(self, t_s: float | None = None) -> bytes:
        """Everything due up to t_s; returns the bytes to write to the radio port now.

        Repeats decided since the last tick (feeds advance time too) are coalesced: only the
        latest MOTORS and the latest HEARTBEAT go out, so a rarely called tick never bursts
        stale commands; one-shot commands (resets) are all sent, in order.
        """
        self._timeline.enter(t_s)
        return self._uplink.take(self._log)

    def add_packet_listener(self, listener: Callable[[str, Packet, float], None]) -> None:
        """`listener(port, packet, t_s)` for every packet the core accepts ("radio" or
        "camera"), before it uses it: what a test rig audits (were any of the packets that
        reached the controllers corrupt?). Accepted packets only: the parser's faults stay
        counters, and so do the packets the plausibility checks reject (see
        `add_rejected_listener`)."""
        for port in self._ports:
            port.listeners.append(listener)

    def add_rejected_listener(self, listener: Callable[[str, Packet, float, str], None]) -> None:
        """`listener(port, packet, t_s, check)` for every packet that passed the parser but
        failed a plausibility check (`check` names it), which the core does not use."""
        for port in self._ports:
            port.rejected_listeners.append(listener)

    def next_deadline_s(self) -> float | None:
        """The next instant at which tick() has something to do (None before the first call)."""
        t_us = self._timeline.next_deadline_us()
        return None if t_us is None else t_us / 1e6

    # == state for a UI =====================================================================
    def snapshot(self) -> Snapshot:
        return station_snapshot(self)

    def events_since(self, count: int) -> tuple[int, list[str]]:
        """(events so far, the texts of those after the first `count` that are still kept)."""
        return self._events.since(count)

    @property
    def latest_imu(self) -> ImuReading | None:
        return self._measurements.imu

    @property
    def radio_link_state(self) -> LinkState:
        return self._radio.link.state

    @property
    def motor_command(self) -> MotorCommand:
        """The command the next MOTORS packet carries."""
        return self.loop.command(self._radio.link.state is LinkState.OK)

    # == the timeline's instants ============================================================
    def _expire_links(self, t_us: int) -> None:
        if self._radio.expire(t_us):
            self.loop.drop_to_safe()
            self._command_changed()
        self._camera.expire(t_us)

    def _control_instant(self, t_us: int, heading_due: bool, position_due: bool) -> None:
        m = self._measurements
        compass, camera = m.fresh_compass(t_us), m.fresh_camera(t_us)
        inputs = ControlInputs(
            link_ok=self._radio.link.state is LinkState.OK, compass_deg=compass,
            camera_m=camera, gps_fix=m.gps_fix,
            compass_problem=None if compass is not None else m.compass_problem(t_us),
            camera_problem=None if camera is not None else self._camera_problem(t_us),
            vane_stuck=m.vane_stuck)
        sample = self.loop.sample(t_us, inputs, heading_due, position_due)
        if self._log is not None:
            self._log.control(t_us, sample.record_fields())

    def _motors_instant(self, t_us: int) -> None:
        self._uplink.queue("MOTORS", self.motor_command, t_us)

    def _heartbeat_instant(self, t_us: int) -> None:
        self._uplink.queue("HEARTBEAT", t_us, t_us)

    # == internals ==========================================================================
    def _camera_problem(self, t_us: int) -> str | None:
        if self._camera.link.state is LinkState.LOST:
            return CAMERA_LINK_LOST
        return self._measurements.camera_problem(t_us)

    def _command_changed(self) -> None:
        """Send the new command at once, not at the next 10 Hz repeat."""
        self._uplink.queue("MOTORS", self.motor_command, self._timeline.now_us)
        self._timeline.wake_us = 0

    def _attach_log(self, sink: LogSink | None) -> None:
        self._log = sink
        self._events.log = sink
        for port in self._ports:
            port.start_log(sink)
