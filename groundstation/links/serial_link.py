"""One serial port for the live ground station: non-blocking, and reconnecting when it goes away.

Any pyserial port or URL (`serial.serial_for_url`): a pty path from `airship-emu serve`, a real
`/dev/ttyUSB0`, `socket://host:port`, `loop://`. Reads never block (timeout 0); a read or write
that fails (a USB adapter unplugged, a pty whose other side closed, a socket reset) closes the
port and a new open is tried every `reconnect_interval_s` on the caller's clock. What happens is
reported as text in `take_events()`, which the driver shows in the UI and writes to the log.
"""
from __future__ import annotations

from typing import Any, Callable

import serial

READ_CHUNK = 65536
RADIO_BAUD = 115200    # docs/architecture.md "The wires": radio and camera lines are 115200 8N1


class SerialLink:
    def __init__(self, name: str, url: str, *, baudrate: int = RADIO_BAUD,
                 reconnect_interval_s: float = 1.0, write_timeout_s: float = 0.2,
                 open_port: Callable[..., Any] = serial.serial_for_url) -> None:
        if not url:
            raise ValueError(f"{name}: expected a port path or URL, got {url!r}")
        self.name = name
        self.url = url
        self.baudrate = baudrate
        self.reconnect_interval_s = reconnect_interval_s
        self.write_timeout_s = write_timeout_s
        self._open_port = open_port
        self._port: Any = None
        self._next_attempt_s = 0.0
        self._last_failure: str | None = None
        self._events: list[str] = []
        self._closed = False
        self.bytes_read = 0
        self.bytes_written = 0
        self.bytes_dropped = 0      # not written: port down, or the write timed out
        self.connects = 0
        self.losses = 0

    @staticmethod
    def url_problem(url: str, baudrate: int = RADIO_BAUD) -> str | None:
        """Why `url` can never be opened (an unknown URL scheme, an invalid baud rate), without
        opening it; None if it may (a missing device or an absent server is retried, not this)."""
        try:
            serial.serial_for_url(url, do_not_open=True, baudrate=baudrate)
        except ValueError as exc:
            return str(exc)
        except serial.SerialException:
            return None
        return None

    @property
    def connected(self) -> bool:
        return self._port is not None

    def take_events(self) -> list[str]:
        events, self._events = self._events, []
        return events

    def ensure_open(self, now_s: float) -> bool:
        """Open the port if it is down and a retry is due; True if it is open."""
        if self._port is not None:
            return True
        if self._closed or now_s < self._next_attempt_s:
            return False
        try:
            self._port = self._open_port(self.url, baudrate=self.baudrate, timeout=0,
                                         write_timeout=self.write_timeout_s)
        except (serial.SerialException, OSError, ValueError) as exc:
            self._next_attempt_s = now_s + self.reconnect_interval_s
            failure = str(exc)
            if failure != self._last_failure:   # say it once, not every second
                self._events.append(f"{self.name}: cannot open {self.url}: {failure}; "
                                    f"retrying every {self.reconnect_interval_s:g} s")
                self._last_failure = failure
            return False
        self._last_failure = None
        self.connects += 1
        self._events.append(f"{self.name}: {'reconnected to' if self.connects > 1 else 'opened'} "
                            f"{self.url}")
        return True

    def read(self, now_s: float) -> bytes:
        """Whatever has arrived (maybe nothing); never blocks."""
        if not self.ensure_open(now_s):
            return b""
        try:
            data = self._port.read(READ_CHUNK)
        except (serial.SerialException, OSError) as exc:
            self._lost(now_s, exc)
            return b""
        self.bytes_read += len(data)
        return bytes(data)

    def write(self, data: bytes, now_s: float) -> int:
        """Write data; returns the bytes written (0 if the port is down)."""
        if not data:
            return 0
        if not self.ensure_open(now_s):
            self.bytes_dropped += len(data)
            return 0
        try:
            written = self._port.write(data)
        except serial.SerialTimeoutException:
            # the other side is not reading: drop rather than stall the control loop
            self.bytes_dropped += len(data)
            return 0
        except (serial.SerialException, OSError) as exc:
            self.bytes_dropped += len(data)
            self._lost(now_s, exc)
            return 0
        written = len(data) if written is None else written
        self.bytes_written += written
        return written

    def close(self) -> None:
        """Close for good (no more reconnects)."""
        self._closed = True
        if self._port is not None:
            try:
                self._port.close()
            except (serial.SerialException, OSError):
                pass
            self._port = None

    def _lost(self, now_s: float, exc: BaseException) -> None:
        try:
            self._port.close()
        except (serial.SerialException, OSError):
            pass
        self._port = None
        self.losses += 1
        self._next_attempt_s = now_s + self.reconnect_interval_s
        self._events.append(f"{self.name}: port {self.url} went away ({exc}); reconnecting")
