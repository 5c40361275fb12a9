"""The ground camera tracker (thesis 3.3, 4.2.1; docs/architecture.md "Sensors", camera row).

A camera on the ground at the tether's anchor looks straight up; every 20 ms its software finds the
brightest pixel of a 1000 x 1000 image, the airship's ultra-bright LED, and sends a TRACK packet
(protocol.camera) on its own serial line at 115200 baud.

- The LED is on the gondola, under the hull's centre (`led_body_m` = (0, 0, 1.0) m: the plant's
  gondola_distance_m below the centre of volume). 3.3 asks for it "close to the centre of the
  airship"; seen from below, the gondola is where a light can be.
- Pinhole projection looking up: with the LED at height h above the camera and horizontal offsets
  (x_c, y_c) along the image axes, pixel u = 500 + x_c f / h, v = 500 + y_c f / h with
  f = 500 / tan(fov / 2) pixels, i.e. metres per pixel 2 h tan(fov / 2) / 1000 (the calibration's
  inverse). Image x points along `x_heading_deg` (0 = north), image y 90 deg clockwise from it
  seen from above (east when aligned): camera x, y are NED's x, y when x_heading_deg = 0.
- Pixel noise `pixel_noise_px` rms per axis (the brightest pixel jitters), then rounded to the
  nearest pixel. Out of the image (u or v outside 0..999), or the LED at or below the camera:
  valid = 0, and x, y, velocity hold their last values (500, 500, 0, 0 before any valid frame).
- Velocity: the difference of the last two valid frames' pixels over the frame period (3.3:
  "by differentiation"), in px/s; 0 on the first frame after the target was lost.
- The tracker's clock `time_ms` (a different computer, so its own epoch and rate: `clock_start_ms`,
  `clock_drift_ppm`), wrapping at 2^32; the frame counter wraps at 2^16. The packet's first byte
  leaves `latency_s` after the exposure.

Fault target `camera` (`CameraFault`, from the next frame): "no_packets" (the tracker's program
has stopped or its cable is out: nothing on the line; the frame counter still advances, as the
camera's frames go on) or "lost" (the tracker cannot find the LED: packets flow with valid = 0,
the position holding its last value, as for a target out of the image).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from protocol import camera as camera_packets
from protocol.sigframe import frame as sig_frame

from firmware_emu.devices.frames import body_to_ned
from firmware_emu.devices.noise import NormalDraws, sequential_generator
from firmware_emu.devices.params import MAX_LATENCY_S, DeviceParams, require
from firmware_emu.devices.serial_tx import SerialTransmitter
from firmware_emu.devices.truth_access import fields_reader

__all__ = ["CameraParams", "CameraTracker", "CameraFault"]


@dataclass(frozen=True)
class CameraParams(DeviceParams):
    frame_period_s: float = 0.020
    fov_deg: float = 60.0
    image_px: int = 1000
    x_heading_deg: float = 0.0
    position_ned_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    led_body_m: tuple[float, float, float] = (0.0, 0.0, 1.0)
    pixel_noise_px: float = 0.5
    baud: int = 115_200
    latency_s: float = 0.010
    clock_start_ms: int = 0
    clock_drift_ppm: float = 0.0
    start_s: float = 0.0

    def check(self, section: str) -> None:
        require(section, "frame_period_s", self.frame_period_s > 0, "must be > 0", self.frame_period_s)
        require(section, "fov_deg", 0 < self.fov_deg < 180, "must be in (0, 180)", self.fov_deg)
        # TRACK's x_px/y_px are 0..999 (protocol.camera)
        require(section, "image_px", 2 <= self.image_px <= 1000, "must be 2..1000", self.image_px)
        require(section, "pixel_noise_px", self.pixel_noise_px >= 0, "must be >= 0", self.pixel_noise_px)
        require(section, "baud", self.baud > 0, "must be > 0", self.baud)
        require(section, "latency_s", 0 <= self.latency_s <= MAX_LATENCY_S,
                f"must be >= 0 and <= {MAX_LATENCY_S:g} s", self.latency_s)
        require(section, "clock_start_ms", 0 <= self.clock_start_ms <= 0xFFFF_FFFF,
                "must fit 32 bits", self.clock_start_ms)
        require(section, "start_s", self.start_s >= 0, "must be >= 0", self.start_s)


@dataclass(frozen=True)
class CameraFault(DeviceParams):
    mode: str = "lost"                       # "lost" | "no_packets"

    def check(self, section: str) -> None:
        require(section, "mode", self.mode in ("lost", "no_packets"), "must be lost or no_packets",
                self.mode)


class CameraTracker:
    def __init__(self, params: CameraParams = CameraParams(), seed: int = 0,
                 truth_at: Callable | None = None) -> None:
        if truth_at is None:
            raise ValueError("CameraTracker: truth_at is required (a function t_s -> plant.Truth)")
        self.params = p = params
        self.truth_at = truth_at
        # the LED's pose: one request for the four fields (the bench's feed builds no Truth)
        self._pose_at = fields_reader(truth_at, ("position_ned_m", "roll_rad", "pitch_rad", "yaw_rad"))
        self._pixel_noise = NormalDraws(sequential_generator(seed, "camera.pixels"))
        self.focal_px = (p.image_px / 2.0) / math.tan(math.radians(p.fov_deg) / 2.0)
        a = math.radians(p.x_heading_deg)
        self._ex = (math.cos(a), math.sin(a))
        self._ey = (-math.sin(a), math.cos(a))
        self.frame = 0
        self.frames_valid = 0
        self.frames_invalid = 0
        self._last = (p.image_px // 2, p.image_px // 2, 0, 0)
        self._prev_valid: tuple[int, int] | None = None
        self.last_packet: dict | None = None
        self._tx = None
        self.fault: CameraFault | None = None
        self.frames_not_sent = 0

    fault_settings = CameraFault

    def set_fault(self, fault: CameraFault | None, t_s: float) -> None:
        """Fault target `camera`: in force from the next frame (None: back to normal)."""
        self.fault = fault

    def project(self, t_s: float) -> tuple[float, float] | None:
        """The LED's ideal image position (u, v) in pixels at t_s, None if at or below the camera."""
        p = self.params
        pos, roll, pitch, yaw = self._pose_at(t_s)
        off = body_to_ned(p.led_body_m, roll, pitch, yaw)
        cam = p.position_ned_m
        h = -(pos[2] + off[2] - cam[2])
        if h <= 0:
            return None
        rx = pos[0] + off[0] - cam[0]
        ry = pos[1] + off[1] - cam[1]
        ex, ey = self._ex, self._ey
        xc = rx * ex[0] + ry * ex[1]
        yc = rx * ey[0] + ry * ey[1]
        centre = p.image_px / 2.0
        return centre + self.focal_px * xc / h, centre + self.focal_px * yc / h

    def attach(self, sched, wire) -> "CameraTracker":
        """Start the frames on `sched` (the first at `start_s`, or now if later) and send on `wire`."""
        p = self.params
        self._sched = sched
        self._fcy = wire.fcy_hz
        self._tx = SerialTransmitter(wire, sched, p.baud)
        self._period_cycles = p.frame_period_s * self._fcy
        self._latency_cycles = round(p.latency_s * self._fcy)
        # the frame grid starts at start_s, or now if the tracker is attached later
        self._first_cycle = max(round(p.start_s * self._fcy), sched.now)
        sched.at(self._first_cycle, self._exposure)
        return self

    def _exposure(self) -> None:
        p = self.params
        now = self._sched.now
        t = now / self._fcy
        packet = self.measure(t)
        if self.fault is not None and self.fault.mode == "no_packets":
            self.frames_not_sent += 1
        else:
            self._tx.send(encode_track(packet), now + self._latency_cycles)
        nxt = self._first_cycle + round(self.frame * self._period_cycles)
        self._sched.at(max(nxt, now + 1), self._exposure)

    def measure(self, t_s: float) -> dict:
        """One frame at t_s: the TRACK packet's fields (advances the frame counter)."""
        p = self.params
        uv = self.project(t_s)
        n = p.image_px
        valid = 0
        if self.fault is not None and self.fault.mode == "lost":
            uv = None
        if uv is not None:
            u, v = uv
            if p.pixel_noise_px:
                du, dv = self._pixel_noise.pair()
                u += p.pixel_noise_px * du
                v += p.pixel_noise_px * dv
            x, y = round(u), round(v)
            if 0 <= x < n and 0 <= y < n:
                valid = 1
        if valid:
            if self._prev_valid is None:
                vx = vy = 0
            else:
                vx = _i16(round((x - self._prev_valid[0]) / p.frame_period_s))
                vy = _i16(round((y - self._prev_valid[1]) / p.frame_period_s))
            self._prev_valid = (x, y)
            self._last = (x, y, vx, vy)
            self.frames_valid += 1
        else:
            self._prev_valid = None
            self.frames_invalid += 1
        x, y, vx, vy = self._last
        time_ms = (p.clock_start_ms + round(t_s * 1000.0 * (1.0 + p.clock_drift_ppm * 1e-6))) & 0xFFFF_FFFF
        packet = {"time_ms": time_ms, "frame": self.frame & 0xFFFF, "x_px": x, "y_px": y,
                  "vx_px_s": vx, "vy_px_s": vy, "valid": valid}
        self.frame += 1
        self.last_packet = packet
        return packet


_TRACK = camera_packets.TRACK


def encode_track(packet: dict) -> bytes:
    """The TRACK packet of `measure`'s fields: protocol.camera.encode's bytes without its range
    checks, which `measure`'s fields pass by construction (pixels 0..image_px - 1 <= 999, the
    velocities clipped to 16 bits, frame and time wrapped, valid 0/1; test_camera.py compares
    the two on the extremes). The checks were a fifth of the tracker's per-frame work."""
    return sig_frame(_TRACK.signature, _TRACK.layout.pack_unchecked(packet))


def _i16(v: int) -> int:
    return -0x8000 if v < -0x8000 else 0x7FFF if v > 0x7FFF else v
