"""Raw sensor values -> units (thesis 4.2.2), for the gondola's and the tracker's sensors.

The transfer functions and their defaults are docs/architecture.md's "Sensors" table; the
gondola's device models hold the same defaults and tests/e2e checks that the two agree. Each
function here inverts one row of that table. Parameters are one frozen dataclass so that a real
ground station can be configured for real sensors (`SensorCalibration.from_mapping`).
"""
from __future__ import annotations

import bisect
import dataclasses
import math
import numbers
from dataclasses import dataclass
from typing import Any, Mapping

from groundstation.angles import wrap_deg_180, wrap_deg_360

# Thesis table 4.1: anemometer pulse period (s) -> wind speed (m/s)
ANEMOMETER_TABLE_4_1 = (
    (0.85, 1.0), (0.68, 2.0), (0.55, 2.75), (0.51, 3.0), (0.45, 3.32), (0.39, 3.69),
)

COMPASS_INVALID = 0xFFFF  # HMC6352 "no valid reading" as the firmware sends it

# WGS-84 (NIMA TR8350.2 table 3.1), for the local flat-earth projection
WGS84_A_M = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)


@dataclass(frozen=True)
class SensorCalibration:
    """Every sensor's calibration constants; the defaults are docs/architecture.md's."""

    # dsPIC ADC, ideal 10-bit: code = floor(V * 1024 / 5.0); inverse at the code's centre
    adc_reference_v: float = 5.0
    adc_levels: int = 1024
    # gyro (ADXRS150-class): V = 2.50 + 0.0125 r_dps; temperature V = 2.50 + 0.0084 (T - 25)
    gyro_zero_v: float = 2.50
    gyro_sensitivity_v_per_dps: float = 0.0125
    gyro_temperature_zero_v: float = 2.50
    gyro_temperature_zero_c: float = 25.0
    gyro_temperature_sensitivity_v_per_c: float = 0.0084
    # 2-axis accelerometer: V = 2.50 + 0.27 f_g per axis (not the thesis's eq 4.4, REFERENCE 8.6)
    accel_zero_v: float = 2.50
    accel_sensitivity_v_per_g: float = 0.27
    gravity_mps2: float = 9.81
    # wind vane: V = 5.0 * from_deg / 360, filtered (see WindVaneFilter)
    vane_full_scale_v: float = 5.0
    vane_filter_time_constant_s: float = 2.0
    # anemometer: Timer3 ticks at Fcy / 256 = 28.8 kHz, table 4.1
    anemometer_tick_hz: float = 28800.0
    anemometer_table: tuple[tuple[float, float], ...] = ANEMOMETER_TABLE_4_1
    # HMC6352: tenths of a degree; declination is added to give true heading
    compass_declination_deg: float = 0.0
    # camera tracker at the anchor looking up: square fov over a square image, centre = zenith
    camera_fov_deg: float = 60.0
    camera_image_px: int = 1000
    camera_x_heading_deg: float = 0.0
    # the tracked LED's distance below the point the tether pulls on (the LED is on the gondola,
    # r_gc = 1.0 m below the centre of volume, where the tether acts, eq 2.71): the taut-tether
    # height model needs it (core/camera_height.py)
    camera_led_below_tether_m: float = 1.0
    # GPS local frame origin (the anchor)
    gps_origin_lat_deg: float = -33.9328
    gps_origin_lon_deg: float = 18.8644
    gps_origin_hmsl_m: float = 100.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name == "anemometer_table":
                _check_anemometer_table(value)
            elif f.type in ("int", int):
                if not (isinstance(value, numbers.Integral) and not isinstance(value, bool)):
                    raise TypeError(f"{f.name}: expected an integer, got {value!r}")
            elif not (isinstance(value, numbers.Real) and not isinstance(value, bool)
                      and math.isfinite(value)):
                raise TypeError(f"{f.name}: expected a finite number, got {value!r}")
        positive = ("adc_reference_v", "adc_levels", "gyro_sensitivity_v_per_dps",
                    "gyro_temperature_sensitivity_v_per_c", "accel_sensitivity_v_per_g",
                    "gravity_mps2", "vane_full_scale_v", "vane_filter_time_constant_s",
                    "anemometer_tick_hz", "camera_image_px")
        for name in positive:
            if getattr(self, name) <= 0:
                raise ValueError(f"{name}: expected a positive value, got {getattr(self, name)!r}")
        if not 0 < self.camera_fov_deg < 180:
            raise ValueError(f"camera_fov_deg: expected 0 < fov < 180, got {self.camera_fov_deg!r}")
        if not -90 < self.gps_origin_lat_deg < 90:
            raise ValueError(
                f"gps_origin_lat_deg: expected -90 < lat < 90, got {self.gps_origin_lat_deg!r}")
        if not -180 <= self.gps_origin_lon_deg <= 180:
            raise ValueError(
                f"gps_origin_lon_deg: expected -180..180, got {self.gps_origin_lon_deg!r}")

    @classmethod
    def from_mapping(cls, mapping: Mapping[str, Any],
                     section: str = "calibration") -> "SensorCalibration":
        """From a TOML table: unknown keys and wrong types are refused, naming the field."""
        if not isinstance(mapping, Mapping):
            raise TypeError(f"{section}: expected a table, got {mapping!r}")
        fields = {f.name: f for f in dataclasses.fields(cls)}
        kwargs: dict[str, Any] = {}
        for key, value in mapping.items():
            if key not in fields:
                raise ValueError(f"{section}.{key}: unknown key (known: {', '.join(fields)})")
            if key == "anemometer_table":
                try:
                    value = tuple((float(p), float(v)) for p, v in value)
                except (TypeError, ValueError):
                    raise TypeError(
                        f"{section}.{key}: expected a list of [period_s, speed_mps] pairs, "
                        f"got {value!r}") from None
            elif fields[key].type in ("int", int):
                if not (isinstance(value, int) and not isinstance(value, bool)):
                    raise TypeError(f"{section}.{key}: expected an integer, got {value!r}")
            elif not (isinstance(value, (int, float)) and not isinstance(value, bool)):
                raise TypeError(f"{section}.{key}: expected a number, got {value!r}")
            else:
                value = float(value)
            kwargs[key] = value
        try:
            return cls(**kwargs)
        except (TypeError, ValueError) as exc:
            raise type(exc)(f"{section}.{exc}") from None

    @property
    def anemometer_max_ticks(self) -> int:
        """Ticks in one second: longer gaps than this are sent as 0 (thesis fig 4.2)."""
        return int(round(self.anemometer_tick_hz))


class Calibration:
    """Raw -> units for every sensor, with one SensorCalibration's constants."""

    def __init__(self, params: SensorCalibration | None = None) -> None:
        if params is None:
            params = SensorCalibration()
        if not isinstance(params, SensorCalibration):
            raise TypeError(f"params: expected a SensorCalibration, got {params!r}")
        self.params = params
        table = params.anemometer_table
        # interpolate in pulse frequency, increasing (see anemometer_speed_mps)
        self._anemo_f_hz = [1.0 / period_s for period_s, _ in table]
        self._anemo_v_mps = [speed for _, speed in table]

    # --- ADC -----------------------------------------------------------------------------
    def adc_volts(self, code: int, name: str = "adc code") -> float:
        """The centre of the code's voltage interval: V = (code + 0.5) Vref / levels."""
        p = self.params
        if code.__class__ is int and 0 <= code < p.adc_levels:   # the common case, cheaply
            return (code + 0.5) * p.adc_reference_v / p.adc_levels
        if not (isinstance(code, numbers.Integral) and not isinstance(code, bool)):
            raise TypeError(f"{name}: expected an integer ADC code, got {code!r}")
        if not 0 <= code < p.adc_levels:
            raise ValueError(f"{name}: expected 0..{p.adc_levels - 1}, got {code!r}")
        return (code + 0.5) * p.adc_reference_v / p.adc_levels

    # --- gyro ----------------------------------------------------------------------------
    def gyro_rate_dps(self, code: int) -> float:
        """Yaw rate in deg/s, > 0 nose turning clockwise."""
        p = self.params
        return (self.adc_volts(code, "gyro code") - p.gyro_zero_v) / p.gyro_sensitivity_v_per_dps

    def gyro_temperature_c(self, code: int) -> float:
        p = self.params
        volts = self.adc_volts(code, "gyro temperature code")
        return (p.gyro_temperature_zero_c
                + (volts - p.gyro_temperature_zero_v) / p.gyro_temperature_sensitivity_v_per_c)

    # --- accelerometer -------------------------------------------------------------------
    def accel_specific_force_mps2(self, code: int, axis: str = "x") -> float:
        """Specific force along body x or y in m/s^2 (level at rest: 0)."""
        p = self.params
        volts = self.adc_volts(code, f"accel {axis} code")
        return (volts - p.accel_zero_v) / p.accel_sensitivity_v_per_g * p.gravity_mps2

    def pitch_roll_deg(self, accel_x_code: int, accel_y_code: int) -> tuple[float, float]:
        """Pitch and roll from the two axes, assuming the only specific force is gravity's.

        At rest the accelerometer reads f = -g_body = g (sin theta, -sin phi cos theta, ...),
        so theta = asin(fx / g) and phi = asin(-fy / (g cos theta)). With only x and y there is
        no fz for an atan2: the ratios are clipped to [-1, 1] when manoeuvres push |f| past g,
        and the angles are good only to about 60 deg of tilt, where the sine flattens.
        """
        g = self.params.gravity_mps2
        fx = self.accel_specific_force_mps2(accel_x_code, "x")
        fy = self.accel_specific_force_mps2(accel_y_code, "y")
        pitch_rad = math.asin(_clip_unit(fx / g))
        cos_pitch = math.cos(pitch_rad)
        roll_rad = math.asin(_clip_unit(-fy / (g * cos_pitch))) if cos_pitch > 1e-9 else 0.0
        return math.degrees(pitch_rad), math.degrees(roll_rad)

    # --- compass -------------------------------------------------------------------------
    def compass_heading_deg(self, tenths: int) -> float | None:
        """HMC6352 tenths of a degree -> heading in [0, 360); None if not a valid reading.

        0xFFFF is the firmware's "no valid reading"; anything else above 3599 cannot come from
        the HMC6352 and is treated as invalid too rather than wrapped into a plausible heading.
        """
        if not (tenths.__class__ is int
                or (isinstance(tenths, numbers.Integral) and not isinstance(tenths, bool))):
            raise TypeError(f"compass tenths: expected an integer, got {tenths!r}")
        if not 0 <= tenths <= 0xFFFF:
            raise ValueError(f"compass tenths: expected a u16 0..65535, got {tenths!r}")
        if tenths > 3599:
            return None
        return wrap_deg_360(tenths / 10.0 + self.params.compass_declination_deg)

    # --- wind vane -----------------------------------------------------------------------
    def wind_vane_deg(self, code: int) -> float:
        """Unfiltered wind direction (from, degrees) of one vane sample, in [0, 360)."""
        p = self.params
        return wrap_deg_360(self.adc_volts(code, "wind vane code") * 360.0 / p.vane_full_scale_v)

    def wind_vane_filter(self) -> "WindVaneFilter":
        return WindVaneFilter(self.params.vane_filter_time_constant_s)

    # --- anemometer ----------------------------------------------------------------------
    def anemometer_speed_mps(self, ticks: int) -> float:
        """Timer3 ticks between two pulses -> wind speed at the gondola (table 4.1).

        0 ticks = no pulse for over a second = 0 m/s. Otherwise interpolated linearly in pulse
        frequency f = 1 / T (a cup anemometer turns at a rate proportional to the wind, so f is
        the natural variable; exact at the table's points). Outside the table, the end segments
        are extended in f: faster than 3.69 m/s with the last one's slope (the conservative
        choice, as the table flattens); slower than 1 m/s with the first one's, down to 0 m/s,
        which it reaches at T = 1.13 s, beyond the 1 s after which the firmware sends 0.
        """
        if not (ticks.__class__ is int
                or (isinstance(ticks, numbers.Integral) and not isinstance(ticks, bool))):
            raise TypeError(f"anemometer ticks: expected an integer, got {ticks!r}")
        if not 0 <= ticks <= 0xFFFF:
            raise ValueError(f"anemometer ticks: expected a u16 0..65535, got {ticks!r}")
        if ticks == 0:
            return 0.0
        f_hz = self.params.anemometer_tick_hz / ticks
        fs, vs = self._anemo_f_hz, self._anemo_v_mps
        i = bisect.bisect_right(fs, f_hz)
        i = min(max(i, 1), len(fs) - 1)  # the segment [i-1, i], or an end one to extrapolate
        slope = (vs[i] - vs[i - 1]) / (fs[i] - fs[i - 1])
        return max(0.0, vs[i - 1] + slope * (f_hz - fs[i - 1]))

    def anemometer_period_s(self, speed_mps: float) -> float | None:
        """The inverse: the pulse period this calibration expects at speed_mps (None at 0).

        For device models and tests: `anemometer_speed_mps(round(T * tick_hz))` returns
        speed_mps to within one tick's quantisation.
        """
        if not (isinstance(speed_mps, numbers.Real) and math.isfinite(speed_mps)
                and speed_mps >= 0):
            raise ValueError(f"speed_mps: expected a finite speed >= 0, got {speed_mps!r}")
        fs, vs = self._anemo_f_hz, self._anemo_v_mps
        v_at_zero_f = vs[0] - (vs[1] - vs[0]) / (fs[1] - fs[0]) * fs[0]
        if speed_mps <= max(0.0, v_at_zero_f):
            return None
        i = bisect.bisect_right(vs, speed_mps)
        i = min(max(i, 1), len(vs) - 1)
        slope = (vs[i] - vs[i - 1]) / (fs[i] - fs[i - 1])
        return 1.0 / (fs[i - 1] + (speed_mps - vs[i - 1]) / slope)

    # --- camera tracker ------------------------------------------------------------------
    def camera_metres_per_pixel(self, height_m: float) -> float:
        """2 h tan(fov / 2) / pixels: a pinhole's footprint at height h (architecture.md)."""
        if not (isinstance(height_m, numbers.Real) and math.isfinite(height_m) and height_m > 0):
            raise ValueError(f"height_m: expected a positive height in metres, got {height_m!r}")
        p = self.params
        return 2.0 * height_m * math.tan(math.radians(p.camera_fov_deg) / 2.0) / p.camera_image_px

    def camera_position_m(self, x_px: float, y_px: float, height_m: float) -> tuple[float, float]:
        """Image pixel -> metres along the camera's x and y axes from the zenith (image centre).

        Linear in pixels: for a pinhole the image offset is proportional to tan(angle) and so
        is the ground distance at a fixed height.
        """
        scale = self.camera_metres_per_pixel(height_m)
        centre_px = self.params.camera_image_px / 2.0
        return (x_px - centre_px) * scale, (y_px - centre_px) * scale

    def camera_velocity_mps(self, vx_px_s: float, vy_px_s: float,
                            height_m: float) -> tuple[float, float]:
        """Image velocity (pixels/s) -> m/s along camera x, y, at a constant height.

        The tracker differentiates pixel positions (3.3); the height's rate of change, which
        would add a radial term, is neglected (it is small on a taut tether).
        """
        scale = self.camera_metres_per_pixel(height_m)
        return vx_px_s * scale, vy_px_s * scale

    # --- GPS -----------------------------------------------------------------------------
    def _radii_m(self) -> tuple[float, float]:
        # WGS-84 meridian (M) and prime-vertical (N) radii of curvature at the origin
        lat = math.radians(self.params.gps_origin_lat_deg)
        w = 1.0 - WGS84_E2 * math.sin(lat) ** 2
        return WGS84_A_M * (1.0 - WGS84_E2) / w ** 1.5, WGS84_A_M / math.sqrt(w)

    def gps_local_ned_m(self, lat_deg: float, lon_deg: float,
                        hmsl_m: float) -> tuple[float, float, float]:
        """Geodetic -> local NED metres about the origin, by a flat-earth projection.

        north = dlat (M + h0), east = dlon (N + h0) cos(lat0), down = h0 - h: the tangent plane
        at the origin; its error grows like d^2 / R (about 1 mm at d = 100 m), far below GPS's
        4 m (3.2.7).
        """
        for name, value in (("lat_deg", lat_deg), ("lon_deg", lon_deg), ("hmsl_m", hmsl_m)):
            if not (isinstance(value, numbers.Real) and math.isfinite(value)):
                raise ValueError(f"{name}: expected a finite number, got {value!r}")
        p = self.params
        m, n = self._radii_m()
        h0 = p.gps_origin_hmsl_m
        north = math.radians(lat_deg - p.gps_origin_lat_deg) * (m + h0)
        east = (math.radians(wrap_deg_180(lon_deg - p.gps_origin_lon_deg)) * (n + h0)
                * math.cos(math.radians(p.gps_origin_lat_deg)))
        return north, east, h0 - hmsl_m

    def gps_geodetic(self, north_m: float, east_m: float,
                     down_m: float) -> tuple[float, float, float]:
        """The inverse projection: local NED metres -> (lat_deg, lon_deg, hmsl_m)."""
        p = self.params
        m, n = self._radii_m()
        h0 = p.gps_origin_hmsl_m
        lat = p.gps_origin_lat_deg + math.degrees(north_m / (m + h0))
        lon = p.gps_origin_lon_deg + math.degrees(
            east_m / ((n + h0) * math.cos(math.radians(p.gps_origin_lat_deg))))
        return lat, wrap_deg_180(lon), h0 - down_m


class WindVaneFilter:
    """Low-pass filter for the wind vane's direction, on the unit circle.

    The vane on its long cable is noisy (5.1.5, 6.1) and a gust can spin it through 360 deg.
    Averaging angles directly fails at north (359 and 1 average to 180), so the filter
    averages the unit vector (cos, sin) with a first-order exponential of time constant tau,
    alpha = 1 - exp(-dt / tau) for samples dt apart (so the result does not depend on the
    sample rate), and returns its direction. `resultant_length` (0..1) says how consistent the
    recent directions were: near 0 the vane has been spinning and the direction means little (the
    core then holds the vane heading reference: `vane_min_resultant`, groundstation/core/measurements.py).
    tau = 2 s by default: it removes most of the noise at the 50 Hz IMU rate and adds ~2 s of lag,
    small against the heading loop's 25 s settling design.
    """

    def __init__(self, time_constant_s: float = 2.0) -> None:
        if not (isinstance(time_constant_s, numbers.Real) and math.isfinite(time_constant_s)
                and time_constant_s > 0):
            raise ValueError(
                f"time_constant_s: expected a positive number of seconds, got {time_constant_s!r}")
        self.time_constant_s = float(time_constant_s)
        self.reset()

    def reset(self) -> None:
        self._c = 0.0
        self._s = 0.0
        self._t_s: float | None = None

    @property
    def direction_deg(self) -> float | None:
        """The filtered direction in [0, 360), None before the first sample."""
        if self._t_s is None:
            return None
        return wrap_deg_360(math.degrees(math.atan2(self._s, self._c)))

    @property
    def resultant_length(self) -> float:
        return math.hypot(self._c, self._s)

    def update(self, direction_deg: float, t_s: float) -> float:
        """Feed one sample (degrees from north) taken at t_s; returns the filtered direction."""
        if not (isinstance(direction_deg, numbers.Real) and math.isfinite(direction_deg)):
            raise ValueError(f"direction_deg: expected a finite angle, got {direction_deg!r}")
        if not (isinstance(t_s, numbers.Real) and math.isfinite(t_s)):
            raise ValueError(f"t_s: expected a finite time in seconds, got {t_s!r}")
        rad = math.radians(direction_deg)
        self.update_unit(math.cos(rad), math.sin(rad), float(t_s))
        direction = self.direction_deg
        assert direction is not None
        return direction

    def update_unit(self, cos_dir: float, sin_dir: float, t_s: float) -> None:
        """`update` with the sample as its unit vector and a float time, unchecked: the core's
        per-packet path (its vectors come from a table of the vane's codes)."""
        if self._t_s is None:
            self._c, self._s = cos_dir, sin_dir
        else:
            dt_s = t_s - self._t_s
            if dt_s < 0:
                raise ValueError(f"t_s: samples must not go back in time ({t_s!r} < {self._t_s!r})")
            alpha = -math.expm1(-dt_s / self.time_constant_s)
            self._c += alpha * (cos_dir - self._c)
            self._s += alpha * (sin_dir - self._s)
        self._t_s = t_s

    @property
    def state_cs(self) -> tuple[float, float]:
        """The filtered unit vector's (cos, sin) components (length = resultant_length)."""
        return self._c, self._s


def _clip_unit(x: float) -> float:
    return -1.0 if x < -1.0 else 1.0 if x > 1.0 else x


def _check_anemometer_table(table: object) -> None:
    try:
        pairs = [(float(p), float(v)) for p, v in table]  # type: ignore[union-attr]
    except (TypeError, ValueError):
        raise TypeError(
            f"anemometer_table: expected (period_s, speed_mps) pairs, got {table!r}") from None
    if len(pairs) < 2:
        raise ValueError("anemometer_table: at least two (period_s, speed_mps) points are needed")
    for (p0, v0), (p1, v1) in zip(pairs, pairs[1:]):
        if not (p1 < p0 and v1 > v0 and p1 > 0):
            raise ValueError(
                "anemometer_table: periods must fall and speeds rise from row to row, "
                f"got ({p0}, {v0}) then ({p1}, {v1})")
