"""The ground station's state for a user interface: plain frozen dataclasses, JSON-ready.

`GroundStation.snapshot()` builds one; the terminal UI draws it and the headless mode prints
`to_dict()` as a JSON line. Units are in the field names; None means "not available".
"""
from __future__ import annotations

import dataclasses
import enum
import math
from dataclasses import dataclass
from typing import Any

from groundstation.control.mixing import MixerParameters
from groundstation.core.readings import CameraReading, GpsReading, ImuReading
from groundstation.core.receiver import PortCounters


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

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON values: NaN and infinities become None."""
        return _clean(dataclasses.asdict(self))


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
