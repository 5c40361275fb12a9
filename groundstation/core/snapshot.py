"""The ground station's state for a user interface: plain frozen dataclasses, JSON-ready.

`GroundStation.snapshot()` builds one; the terminal UI draws it and the headless mode prints
`to_dict()` as a JSON line. Units are in the field names; None means "not available".
"""
from __future__ import annotations

import dataclasses
import enum
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from groundstation.control.mixing import MixerParameters
from groundstation.core.control_loop import HOLDING
from groundstation.core.link_monitor import LinkState
from groundstation.core.readings import CameraReading, GpsReading, ImuReading
from groundstation.core.receiver import PortCounters
from groundstation.core.status import FAULTS_OF_STATUS

if TYPE_CHECKING:
    from groundstation.core.station import GroundStation


@dataclass(frozen=True)
class ControllerView:
    """Thesis fig 4.8's "Controller's Data" for one controller.

    The heading's `reference` is the one in force now; everything else (and the position's
    reference, which is the reference point turned into body x at that sample's heading) is as
    of the controller's last sample.
    """

    on: bool
    state: str                  # "off", "running" or "waiting: <why>"
    design: str
    sample_period_s: float
    reference: float | None     # heading: deg; position: reference point along body x, m
    measurement: float | None   # heading: compass deg; position: body x, m
    error: float | None         # heading: deg, wrapped to +-180; position: m along body x
    output: float | None        # heading u1: N m; position u2: N (mixer's position_force)
    saturated: bool
    last_sample_t_s: float | None


@dataclass(frozen=True)
class MotorView:
    """Thesis fig 4.9's "Motor Thrust": the command sent and the thrust it should give."""

    mode: str                   # "controllers" or "manual"
    motor1_pct: float
    motor2_pct: float
    motor1_thrust_n: float      # from the command: dead band, 2.1 N forward, 70 % in reverse
    motor2_thrust_n: float
    motor1_applied_pct: float | None   # what the gondola reports it applies
    motor2_applied_pct: float | None


@dataclass(frozen=True)
class LinkView:
    radio: str                  # "waiting", "ok" or "lost"
    camera: str
    radio_age_s: float | None   # since the last valid packet
    camera_age_s: float | None
    radio_losses: int
    camera_losses: int


@dataclass(frozen=True)
class GondolaView:
    """The gondola's own counters as the station totals them, across the gondola's resets
    (the firmware's restart at 0; these do not: groundstation/core/gondola.py)."""

    resets: int                 # resets seen since the station first heard the gondola
    reset_cause: str | None     # of the latest reset (the IMU packet's reset_cause)
    cmd_good: int               # uplink packets the gondola accepted
    cmd_bad: int                # uplink candidates it rejected
    gps_good: int               # UBX frames it accepted from the receiver
    gps_bad: int
    uart_overruns: int
    uart_overrun_packets: int   # packets with the uart_overrun latch set
    tick_overrun_packets: int   # packets with the tick_overrun latch set


@dataclass(frozen=True)
class Snapshot:
    t_s: float
    imu: ImuReading | None
    gps: GpsReading | None
    camera: CameraReading | None
    wind_from_filtered_deg: float | None
    wind_vane_steady: bool      # resultant length >= vane_min_resultant (else the vane ref holds)
    radio_counters: PortCounters
    camera_counters: PortCounters
    sent: dict[str, int]
    link: LinkView
    heading: ControllerView
    position: ControllerView
    motors: MotorView
    heading_source: str
    heading_reference_deg: float | None
    position_reference_m: tuple[float, float]
    camera_x_heading_deg: float
    tether_length_m: float
    logging: bool
    events: tuple[str, ...]     # the latest notes, oldest first
    # every fault in force now: its key -> what the operator reads (docs/faults.md); a
    # gondola status bit's (status.py), the links', the sensors' and the controllers' holds
    faults: dict[str, str] = dataclasses.field(default_factory=dict)
    gondola: GondolaView | None = None

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON values: NaN and infinities become None."""
        return _clean(dataclasses.asdict(self))


def station_snapshot(gs: "GroundStation") -> Snapshot:
    """The core's state now, as the UI and the headless status show it."""
    loop = gs.loop
    m = gs._measurements
    radio, camera = gs._radio.link, gs._camera.link
    sample = loop.last_sample
    t_us = gs._timeline.now_us
    command = loop.command(radio.state is LinkState.OK)
    mixer = gs.config.mixer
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
    imu = m.imu
    tally = m.gondola
    motors = MotorView(
        mode="manual" if loop.manual else "controllers",
        motor1_pct=command.motor1_pct, motor2_pct=command.motor2_pct,
        motor1_thrust_n=estimated_thrust_n(command.motor1_permille, mixer),
        motor2_thrust_n=estimated_thrust_n(command.motor2_permille, mixer),
        motor1_applied_pct=imu.motor1_applied_pct if imu else None,
        motor2_applied_pct=imu.motor2_applied_pct if imu else None)
    link = LinkView(
        radio=radio.state.value, camera=camera.state.value,
        radio_age_s=radio.age_s(t_us), camera_age_s=camera.age_s(t_us),
        radio_losses=radio.losses, camera_losses=camera.losses)
    return Snapshot(
        t_s=t_us / 1e6, imu=imu, gps=m.gps, camera=m.camera,
        wind_from_filtered_deg=m.vane.direction_deg,
        wind_vane_steady=m.vane_steady,
        radio_counters=gs._radio.counters(), camera_counters=gs._camera.counters(),
        sent=dict(gs._uplink.sent), link=link, heading=heading_view,
        position=position_view, motors=motors,
        heading_source=loop.references.heading_source.value,
        heading_reference_deg=loop.references.heading_reference_deg(),
        position_reference_m=loop.references.position_reference_m,
        camera_x_heading_deg=loop.alignment.camera_x_heading_deg,
        tether_length_m=m.tether_length_m, logging=gs.logging,
        events=gs._events.texts(), faults=station_faults(gs, t_us),
        gondola=GondolaView(resets=tally.resets, reset_cause=tally.reset_cause,
                            uart_overrun_packets=tally.latched["uart_overrun"],
                            tick_overrun_packets=tally.latched["tick_overrun"],
                            **tally.totals))


def station_faults(gs: "GroundStation", t_us: int) -> dict[str, str]:
    """The faults in force at t_us, by key (docs/faults.md has the list)."""
    m = gs._measurements
    loop = gs.loop
    faults: dict[str, str] = {}
    for key, link in (("radio", gs._radio.link), ("camera_link", gs._camera.link)):
        if link.state is LinkState.LOST:
            faults[key] = f"link lost (no valid packet for {link.timeout_us / 1e6:g} s)"
        elif link.state is LinkState.WAITING:
            faults[key] = "no valid packet yet"
    if m.status is not None:
        for bit in FAULTS_OF_STATUS[m.status]:
            faults[bit.fault] = bit.text
    if "compass" not in faults and m.compass_problem(t_us) is not None:
        faults["compass"] = m.compass_problem(t_us)  # type: ignore[assignment]
    camera = m.camera_problem(t_us)
    if camera is not None:
        faults["camera"] = camera
    if m.vane_stuck:
        faults["wind_vane"] = (f"stuck: code {m.vane_code} unchanged since "
                               f"{m.vane_code_since_s:.2f} s")
    elif not m.vane_steady:
        faults["wind_vane"] = (f"unsteady (resultant length {m.vane.resultant_length:.2f}): "
                               f"the vane reference holds")
    for key, state in (("heading_control", loop.heading_state),
                       ("position_control", loop.position_state)):
        if state.startswith(HOLDING):
            faults[key] = state
    return faults


def _opt(value: float) -> float | None:
    return None if math.isnan(value) else value


def estimated_thrust_n(permille: int, mixer: MixerParameters) -> float:
    """The thrust a command should give: none inside the ESC dead band (5.1.3), 2.1 N at full
    forward (5.2.4), `reverse_efficiency` of that in reverse (chapter 5)."""
    if abs(permille) < mixer.dead_band_pct * 10.0:
        return 0.0
    fraction = permille / 1000.0
    if fraction >= 0:
        return fraction * mixer.max_forward_thrust_n
    return fraction * mixer.max_forward_thrust_n * mixer.reverse_efficiency


def _clean(value: Any) -> Any:
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if hasattr(value, "_asdict"):       # the readings are NamedTuples
        return {k: _clean(v) for k, v in value._asdict().items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    return value
