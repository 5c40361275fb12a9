"""The controllers' references and "Set Reference Point" (thesis 4.2.6).

Position reference: a point in camera axes (metres from the image centre); by default the image
centre, (0, 0) (4.2.6). "Set Reference Point" makes it the airship's current position.

Heading reference: depends on the selected heading sensor (4.2.6, 5.1.4):
- COMPASS: a fixed heading. "Set Reference Point" stores the current compass heading; the
  operator may also type one (`set_heading_reference`). There is no default: until one is set
  `heading_reference_deg` is None and the heading controller must not run (north would be an
  arbitrary and possibly violent choice).
- WIND_VANE: the (filtered) wind direction, followed live, so that the airship turns into the
  wind as it changes (5.1: "The measurements of the wind vane are used to determine the
  reference flight angle"; 4.2.6: "This will allow the heading controller to ... follow the
  wind direction"). "Set Reference Point" records the vane's reading then, which stays the
  reference only until the next vane sample. The core stops updating it while the vane is
  unsteady (groundstation/core/measurements.py "Wind vane"), so the reference then holds; it
  reads the filter's direction when it needs it (`follow_wind_vane`).

The position error is the reference point minus the position, in body axes (eq 4.5); its x
component feeds the position controller (docs/architecture.md).
"""
from __future__ import annotations

import enum
import math
import numbers
from typing import Callable

from groundstation.angles import wrap_deg_360
from groundstation.control.frames import CameraAlignment


class HeadingSource(enum.Enum):
    COMPASS = "compass"
    WIND_VANE = "wind_vane"


class ControlReferences:
    def __init__(self, heading_source: HeadingSource = HeadingSource.COMPASS,
                 position_reference_m: tuple[float, float] = (0.0, 0.0),
                 heading_reference_deg: float | None = None) -> None:
        self.heading_source = _source(heading_source)
        self.position_reference_m = _point("position_reference_m", position_reference_m)
        self._fixed_heading_deg = (None if heading_reference_deg is None
                                   else _angle("heading_reference_deg", heading_reference_deg))
        self._vane_deg: float | None = None
        self._vane_provider: Callable[[], float | None] | None = None

    def follow_wind_vane(self, provider: Callable[[], float | None]) -> None:
        """Read the vane direction from `provider()` whenever it is needed, instead of having it
        pushed at every sample (`update_wind_vane`): the core's filter, which holds its last
        steady direction while the vane is unsteady. A provider makes the vane reference a
        function of the filter alone ("Set Reference Point" on the vane then takes the value
        the provider gives anyway)."""
        self._vane_provider = provider

    def select_heading_source(self, source: HeadingSource) -> None:
        self.heading_source = _source(source)

    def set_heading_reference(self, heading_deg: float) -> None:
        """A typed-in compass heading reference (used when the source is COMPASS)."""
        self._fixed_heading_deg = _angle("heading_deg", heading_deg)

    def set_position_reference(self, x_cam_m: float, y_cam_m: float) -> None:
        self.position_reference_m = _point("position_reference_m", (x_cam_m, y_cam_m))

    def set_reference_point(self, position_cam_m: tuple[float, float] | None,
                            compass_deg: float | None, vane_deg: float | None) -> None:
        """4.2.6's button: references := the current position and heading-sensor reading.

        A reading that is unavailable (None, e.g. the compass's 0xFFFF or no camera fix) leaves
        that reference as it was; if the selected heading sensor has no reading, ValueError,
        since the operator asked for a reference that cannot be taken.
        """
        sensor_deg = compass_deg if self.heading_source is HeadingSource.COMPASS else vane_deg
        if sensor_deg is None:
            raise ValueError(
                f"set_reference_point: no {self.heading_source.value} reading to take the "
                f"heading reference from")
        if position_cam_m is not None:
            self.position_reference_m = _point("position_cam_m", position_cam_m)
        if self.heading_source is HeadingSource.COMPASS:
            self._fixed_heading_deg = _angle("compass_deg", sensor_deg)
        else:
            self._vane_deg = _angle("vane_deg", sensor_deg)

    def update_wind_vane(self, vane_deg: float | None) -> None:
        """The latest filtered wind direction (None: no valid reading)."""
        self._vane_deg = None if vane_deg is None else _angle("vane_deg", vane_deg)

    @property
    def wind_vane_deg(self) -> float | None:
        """The vane direction the WIND_VANE source uses (whatever the source selected now)."""
        if self._vane_provider is not None:
            return self._vane_provider()
        return self._vane_deg

    def heading_reference_deg(self) -> float | None:
        """The heading the controller should hold now, or None if there is none yet."""
        if self.heading_source is HeadingSource.WIND_VANE:
            return self.wind_vane_deg
        return self._fixed_heading_deg

    def position_error_body_m(self, position_cam_m: tuple[float, float], heading_deg: float,
                              alignment: CameraAlignment) -> tuple[float, float]:
        """Reference point minus position, in body x, y (eq 4.5). x > 0: the point is ahead."""
        x, y = _point("position_cam_m", position_cam_m)
        x_ref, y_ref = self.position_reference_m
        return alignment.to_body_m(x_ref - x, y_ref - y, heading_deg)


def _source(source: object) -> HeadingSource:
    if isinstance(source, HeadingSource):
        return source
    try:
        return HeadingSource(source)
    except ValueError:
        raise ValueError(
            f"heading_source: expected one of {[s.value for s in HeadingSource]}, "
            f"got {source!r}") from None


def _angle(name: str, value: object) -> float:
    if not (isinstance(value, numbers.Real) and not isinstance(value, bool)
            and math.isfinite(value)):
        raise ValueError(f"{name}: expected a finite angle in degrees, got {value!r}")
    return wrap_deg_360(float(value))


def _point(name: str, value: object) -> tuple[float, float]:
    try:
        x, y = value  # type: ignore[misc]
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected an (x, y) pair of metres, got {value!r}") from None
    for v in (x, y):
        if not (isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(v)):
            raise ValueError(f"{name}: expected finite metres, got {value!r}")
    return float(x), float(y)
