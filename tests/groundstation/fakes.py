"""Test stand-ins: packet builders, a tiny gondola and camera on pseudo-terminals.

The gondola stand-in is not the emulator: it is the least that makes the ground station's live
side testable end to end. It writes IMU packets at 50 Hz from a yaw model that turns the
MOTORS it receives into a yaw rate (so a heading controller can be seen to work), and records
every uplink packet it receives. The real e2e test against `airship-emu serve` replaces it.
"""
from __future__ import annotations

import os
import select
import threading
import time
import tty

from protocol import camera as camera_proto
from protocol import link

from groundstation.control.mixing import MixerParameters
from groundstation.core.snapshot import estimated_thrust_n

IMU_DEFAULTS = dict(seq=0, status=0b10, tick=0, accel_x_raw=512, accel_y_raw=512, gyro_raw=512,
                    gyro_temp_raw=512, vane_raw=0, compass_tenths_deg=0, anemo_period_ticks=0,
                    motor1_permille=0, motor2_permille=0, cmd_good=0, cmd_bad=0, gps_good=0,
                    gps_bad=0, reset_cause=1, uart_overruns=0)
TRACK_DEFAULTS = dict(time_ms=0, frame=0, x_px=500, y_px=500, vx_px_s=0, vy_px_s=0, valid=1)
GPS_DEFAULTS = dict(itow_ms=0, lat_1e7deg=-339328000, lon_1e7deg=188644000, hmsl_mm=105000,
                    hacc_mm=4000, vel_n_cms=0, vel_e_cms=0, vel_d_cms=0, fix_type=3, num_sv=7)


def imu_packet(n: int | None = None, **fields) -> bytes:
    """An IMU packet; `n` = the gondola's n-th packet since its reset: seq = n mod 256 and
    tick = n + 1, as the firmware counts them (what the plausibility checks expect)."""
    if n is not None:
        fields = {"seq": n & 0xFF, "tick": (n + 1) & 0xFFFF, **fields}
    return link.encode("IMU", {**IMU_DEFAULTS, **fields})


def gps_packet(**fields) -> bytes:
    return link.encode("GPS", {**GPS_DEFAULTS, **fields})


def track_packet(n: int | None = None, **fields) -> bytes:
    """A TRACK packet; `n` = the tracker's n-th frame: frame = n, time_ms = 20 n."""
    if n is not None:
        fields = {"frame": n & 0xFFFF, "time_ms": (20 * n) & 0xFFFF_FFFF, **fields}
    return camera_proto.encode({**TRACK_DEFAULTS, **fields})


class PtyEnd:
    """The device side of a pseudo-terminal pair; `path` is what the ground station opens."""

    def __init__(self) -> None:
        self.master, self._slave = os.openpty()
        tty.setraw(self._slave)     # no echo, no line discipline before the station opens it
        self.path = os.ttyname(self._slave)
        os.set_blocking(self.master, False)

    def read_available(self) -> bytes:
        chunks = []
        while True:
            ready, _, _ = select.select([self.master], [], [], 0)
            if not ready:
                break
            try:
                data = os.read(self.master, 65536)
            except (BlockingIOError, OSError):
                break
            if not data:
                break
            chunks.append(data)
        return b"".join(chunks)

    def write(self, data: bytes) -> None:
        try:
            os.write(self.master, data)
        except (BlockingIOError, OSError):
            pass    # nobody reading: the bytes are lost, as on a real line

    def close(self) -> None:
        for fd in (self.master, self._slave):
            try:
                os.close(fd)
            except OSError:
                pass


class GondolaStandIn:
    """IMU at 50 Hz from a yaw model driven by the MOTORS it receives, over a pty."""

    def __init__(self, heading_deg: float = 20.0, yaw_gain_dps_per_nm: float = 20.0) -> None:
        self.pty = PtyEnd()
        self.path = self.pty.path
        self.heading_deg = heading_deg
        self.gain = yaw_gain_dps_per_nm
        self.mixer = MixerParameters()
        self.parser = link.LinkParser("up")
        self.received: list[tuple[float, object]] = []   # (time, Packet)
        self.motors = (0, 0)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._lock = threading.Lock()

    def start(self) -> "GondolaStandIn":
        self._thread.start()
        return self

    def packets(self, name: str | None = None) -> list:
        with self._lock:
            return [p for _, p in self.received if name is None or p.name == name]

    def _run(self) -> None:
        seq = 0
        t0 = time.monotonic()
        next_t = t0
        while not self._stop.is_set():
            now = time.monotonic()
            data = self.pty.read_available()
            for p in self.parser.feed(data):
                with self._lock:
                    self.received.append((now - t0, p))
                if p.name == "MOTORS":
                    self.motors = (p.fields["motor1_permille"], p.fields["motor2_permille"])
            t1 = estimated_thrust_n(self.motors[0], self.mixer)
            t2 = estimated_thrust_n(self.motors[1], self.mixer)
            yaw_moment_nm = 0.6 * (t1 - t2)     # eq 2.12: motor 1 port, motor 2 starboard
            self.heading_deg = (self.heading_deg + self.gain * yaw_moment_nm * 0.02) % 360.0
            self.pty.write(imu_packet(seq=seq & 0xFF, tick=seq & 0xFFFF,
                                      compass_tenths_deg=int(round(self.heading_deg * 10)) % 3600,
                                      motor1_permille=self.motors[0],
                                      motor2_permille=self.motors[1]))
            seq += 1
            next_t += 0.02
            self._stop.wait(max(0.0, next_t - time.monotonic()))

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=2)
        self.pty.close()


class CameraStandIn:
    """TRACK packets at 50 Hz at a fixed pixel, over a pty."""

    def __init__(self, x_px: int = 500, y_px: int = 500) -> None:
        self.pty = PtyEnd()
        self.path = self.pty.path
        self.x_px, self.y_px = x_px, y_px
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def start(self) -> "CameraStandIn":
        self._thread.start()
        return self

    def _run(self) -> None:
        frame = 0
        next_t = time.monotonic()
        while not self._stop.is_set():
            self.pty.read_available()
            self.pty.write(track_packet(frame=frame & 0xFFFF, time_ms=(frame * 20) & 0xFFFFFFFF,
                                        x_px=self.x_px, y_px=self.y_px))
            frame += 1
            next_t += 0.02
            self._stop.wait(max(0.0, next_t - time.monotonic()))

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=2)
        self.pty.close()
