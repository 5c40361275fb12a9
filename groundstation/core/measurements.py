"""The latest readings (the zero-order hold) and what the controllers take from them.

Per accepted packet only what the control needs is computed: the compass heading and its time,
the wind vane's filter step (and whether the vane is steady), the last camera fix's time. The
calibrated readings a user interface shows (`ImuReading`, `GpsReading`, `CameraReading`) are
built from the stored packet fields when asked for, with the same functions and the values
in force when the packet arrived (its time, the tether length), so they are exactly what
building them on arrival would give; the same goes for the camera fix in metres, built at the
first controller sample that uses it. At 50 IMU and 50 camera packets a second and a user
interface refreshing at 5 Hz, that is most of the calibration work saved.

Wind vane. The vane's direction is low-passed on the unit circle (`WindVaneFilter`); while the
filter's resultant length is below `vane_min_resultant` (a gust spinning the vane, thesis 6.1)
its direction means nothing, so the vane-source heading reference holds the last steady direction
and "Set Reference Point" is refused; the change each way is an event ("wind_vane"). The
references read the steady direction from here when they need it (`steady_vane_deg`).
"""
from __future__ import annotations

import math
from typing import Any

from protocol.link import STATUS_COMPASS_OK, STATUS_GPS_FIX

from groundstation.angles import wrap_deg_360
from groundstation.calibration import Calibration, SensorCalibration
from groundstation.config import GroundStationConfig
from groundstation.core.camera_height import taut_tether_height_m
from groundstation.core.events import EventLog
from groundstation.core.gondola import GondolaTally
from groundstation.core.readings import (CameraReading, GpsReading, ImuReading, camera_reading,
                                         gps_reading, imu_reading)
from groundstation.core.status import status_changes
from groundstation.core.timeline import us

# why a measurement the controllers need is missing
COMPASS_FLAGGED = "compass flagged by the gondola (compass_ok = 0)"
COMPASS_STALE = "no fresh compass reading"
VANE_STUCK = "wind vane stuck"
CAMERA_LOST = "tracker lost the airship (valid = 0)"
CAMERA_STALE = "no fresh camera fix"

_VANE_UNIT: dict[SensorCalibration, tuple[tuple[float, ...], tuple[float, ...]]] = {}


def vane_unit_vectors(cal: Calibration) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(cos, sin) of each vane code's direction, exactly as `WindVaneFilter.update` computes
    them from `Calibration.wind_vane_deg` (a table: this is per packet)."""
    table = _VANE_UNIT.get(cal.params)
    if table is None:
        rads = [math.radians(cal.wind_vane_deg(code)) for code in range(cal.params.adc_levels)]
        table = _VANE_UNIT[cal.params] = (tuple(math.cos(r) for r in rads),
                                          tuple(math.sin(r) for r in rads))
    return table


class Measurements:
    def __init__(self, config: GroundStationConfig, calibration: Calibration,
                 timeout_us: int, events: EventLog) -> None:
        self._cal = calibration
        self._events = events
        self._timeout_us = timeout_us
        self._declination_deg = calibration.params.compass_declination_deg
        self._camera_height_m = config.camera_height_m
        self._vane_min_resultant = config.vane_min_resultant
        self.tether_length_m = config.tether_length_m
        # IMU: the latest packet's fields, its reading when built; the last valid compass
        self._imu_fields: dict[str, Any] | None = None
        self._imu_t_us = 0
        self._imu: ImuReading | None = None
        self._compass_raw: tuple[int, int] | None = None  # last valid (tenths, arrival us)
        self._compass: tuple[object, Any] = (None, None)  # (its raw, in degrees), when asked
        self.gps_fix = False
        self.compass_flagged = False      # the latest packet's compass_ok is 0
        self.status: int | None = None    # the latest packet's status byte
        self.gondola = GondolaTally()
        self.imu_track: Any = None        # the radio port's plausibility track for IMU, if any
        # the wind vane: the filter, steadiness, the filter's state at the last steady sample
        self.vane = calibration.wind_vane_filter()
        self._vane_cos, self._vane_sin = vane_unit_vectors(calibration)
        self.vane_steady = True        # the first sample has resultant length 1
        self._vane_stuck_us = us(config.vane_stuck_s)
        self._vane_code = -1
        self._vane_code_since_us = 0
        self.vane_stuck = False
        self._steady_cs: tuple[float, float] | None = None
        self._steady_cached: tuple[tuple[float, float] | None, float | None] = (None, None)
        # GPS
        self._gps_fields: dict[str, Any] | None = None
        self._gps_t_us = 0
        self._gps: GpsReading | None = None
        # camera: the latest packet (with the tether length then), the last valid fix
        self._track: tuple[dict[str, Any], int, float] | None = None
        self._camera: CameraReading | None = None
        self._fix: tuple[dict[str, Any], int, float] | None = None
        self._fix_m: tuple[float, float] | None = None

    # -- packets in -----------------------------------------------------------------------------
    def on_imu(self, fields: dict[str, Any], t_us: int) -> None:
        self._imu_fields = fields
        self._imu_t_us = t_us
        self._imu = None
        status = fields["status"]
        if status != self.status:
            self._status_changed(status, t_us)
        track = self.imu_track
        if self.gondola.on_imu(fields, None if track is None else track.last_verdict):
            self._events.add(t_us, "gondola_reset", cause=self.gondola.reset_cause,
                             resets=self.gondola.resets)
        tenths = fields["compass_tenths_deg"]
        if self.compass_flagged:    # the gondola says its compass failed: no reading is valid
            self._compass_raw = None
        elif tenths <= 3599:    # Calibration.compass_heading_deg: 0xFFFF (or > 3599) is invalid
            self._compass_raw = (tenths, t_us)
        code = fields["vane_raw"]
        if code != self._vane_code:
            self._vane_code = code
            self._vane_code_since_us = t_us
            if self.vane_stuck:
                self._vane_stuck_changed(False, t_us)
        elif (not self.vane_stuck and self._vane_stuck_us
              and t_us - self._vane_code_since_us >= self._vane_stuck_us):
            self._vane_stuck_changed(True, t_us)
        vane = self.vane
        vane.update_unit(self._vane_cos[code], self._vane_sin[code], t_us / 1e6)
        resultant = vane.resultant_length
        steady = resultant >= self._vane_min_resultant
        if steady != self.vane_steady:
            self.vane_steady = steady
            held = None if steady else self.steady_vane_deg()
            self._events.add(t_us, "wind_vane", state="steady" if steady else "unsteady",
                             resultant_length=round(resultant, 3),
                             **({"holding_deg": round(held, 2)} if held is not None else {}))
        if steady:
            self._steady_cs = vane.state_cs

    def _status_changed(self, status: int, t_us: int) -> None:
        old, self.status = self.status, status
        self.gps_fix = bool(status & STATUS_GPS_FIX)
        self.compass_flagged = not status & STATUS_COMPASS_OK
        if old is None:
            return                  # the first packet: the state, not a change
        for bit, raised in status_changes(old, status):
            self._events.add(t_us, "gondola_status", fault=bit.fault, bit=bit.name,
                             state="raised" if raised else "cleared")

    def _vane_stuck_changed(self, stuck: bool, t_us: int) -> None:
        self.vane_stuck = stuck
        details = {"code": self._vane_code, "since_s": self._vane_code_since_us / 1e6} if stuck else {}
        self._events.add(t_us, "wind_vane_stuck", state="stuck" if stuck else "moving",
                         **details)

    def on_gps(self, fields: dict[str, Any], t_us: int) -> None:
        self._gps_fields = fields
        self._gps_t_us = t_us
        self._gps = None

    def on_track(self, fields: dict[str, Any], t_us: int) -> None:
        entry = (fields, t_us, self.tether_length_m)
        self._track = entry
        self._camera = None
        if fields["valid"]:
            self._fix = entry
            self._fix_m = None

    # -- what the controllers take ----------------------------------------------------------------
    @property
    def compass(self) -> tuple[float, int] | None:
        """The last valid compass reading: (heading in degrees, its arrival in us)."""
        raw = self._compass_raw
        if raw is None:
            return None
        key, c = self._compass
        if key is not raw:
            c = (wrap_deg_360(raw[0] / 10.0 + self._declination_deg), raw[1])
            self._compass = (raw, c)
        return c

    def fresh_compass(self, t_us: int) -> float | None:
        """The last valid compass heading if not older than the link timeout."""
        raw = self._compass_raw
        if raw is None or t_us - raw[1] > self._timeout_us:
            return None
        return self.compass[0]  # type: ignore[index]

    def compass_problem(self, t_us: int) -> str | None:
        """Why `fresh_compass(t_us)` is None (None if it is not)."""
        if self.compass_flagged:
            return COMPASS_FLAGGED
        if self.fresh_compass(t_us) is None:
            return COMPASS_STALE
        return None

    def camera_problem(self, t_us: int) -> str | None:
        """Why `fresh_camera(t_us)` is None (None if it is not)."""
        track = self._track
        if track is not None and not track[0]["valid"]:
            return CAMERA_LOST
        if self.fresh_camera(t_us) is None:
            return CAMERA_STALE
        return None

    def fresh_camera(self, t_us: int) -> tuple[float, float] | None:
        """The last valid camera fix (metres, camera axes) if not older than the link timeout
        and not since overruled: a tracker that says it lost the airship (valid = 0) has no fix."""
        f = self._fix
        if f is None or f is not self._track or t_us - f[1] > self._timeout_us:
            return None
        if self._fix_m is None:
            fields, _, tether_m = f
            x_px, y_px = fields["x_px"], fields["y_px"]
            height_m = self._camera_height_m
            if height_m is None:
                height_m = taut_tether_height_m(x_px, y_px, tether_m, self._cal.params)
            self._fix_m = self._cal.camera_position_m(x_px, y_px, height_m)
        return self._fix_m

    def steady_vane_deg(self) -> float | None:
        """The filtered vane direction at its last steady sample (None before one)."""
        cs, deg = self._steady_cached
        if cs is not self._steady_cs:
            cs = self._steady_cs
            deg = None if cs is None else wrap_deg_360(math.degrees(math.atan2(cs[1], cs[0])))
            self._steady_cached = (cs, deg)
        return deg

    @property
    def vane_code(self) -> int:
        """The latest vane code (-1 before any)."""
        return self._vane_code

    @property
    def vane_code_since_s(self) -> float:
        """Since when the vane code has not changed."""
        return self._vane_code_since_us / 1e6

    def vane_deg_if_steady(self) -> float | None:
        """The filtered vane direction if it means something now, else None."""
        return self.vane.direction_deg if self.vane_steady else None

    # -- what a user interface shows ----------------------------------------------------------------
    @property
    def imu(self) -> ImuReading | None:
        if self._imu is None and self._imu_fields is not None:
            self._imu = imu_reading(self._imu_fields, self._imu_t_us / 1e6, self._cal)
        return self._imu

    @property
    def gps(self) -> GpsReading | None:
        if self._gps is None and self._gps_fields is not None:
            self._gps = gps_reading(self._gps_fields, self._gps_t_us / 1e6, self._cal)
        return self._gps

    @property
    def camera(self) -> CameraReading | None:
        if self._camera is None and self._track is not None:
            fields, t_us, tether_m = self._track
            self._camera = camera_reading(fields, t_us / 1e6, self._cal, tether_m,
                                          self._camera_height_m)
        return self._camera
