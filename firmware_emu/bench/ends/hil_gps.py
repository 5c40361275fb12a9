"""Hardware in the loop on UART2: a recorded UBX log replayed at 57600, or a real receiver on a
serial port, instead of the emulated GPS receiver (`--gps FILE|PORT`).

Replay (`UbxReplay`): the file is cut into UBX frames (bytes between frames travel with the
frame after them, so garbage in a log reaches the firmware as it did the receiver's UART). A
frame that carries a time of week (every NAV message: iTOW, the payload's first U4) starts an
epoch; each epoch is sent back to back at 57600 at `start_s + (iTOW - first iTOW) / 1000` s of
virtual time, or when the previous epoch's last stop bit has gone if that is later; frames
without an iTOW ride with the epoch before them. A log without any NAV frame is sent back to
back from `start_s`. At the end of the file the line falls silent. A file without a single UBX
frame (empty, or not a UBX log) is refused.

Serial (`SerialGps`): a pyserial port (any `serial_for_url` URL or device) at 57600, serviced in
real time: bytes read from it enter the gps line at the current virtual time; bytes the
firmware sends on UART2 TX (CFG messages) are written to it.
"""
from __future__ import annotations

import pathlib
import struct

from protocol import ubx

from firmware_emu.bench.kernel.line import LineReceiver, LineSender

__all__ = ["UbxReplay", "SerialGps", "ubx_epochs", "gps_source_kind"]

GPS_BAUD = 57600
NAV_CLASS = 0x01


def gps_source_kind(spec: str) -> str:
    """'file' if `spec` is a regular file, else 'port' (a device path or a pyserial URL);
    ValueError for a path that does not exist (a URL, `scheme://...`, is left to pyserial)."""
    path = pathlib.Path(spec)
    if path.is_file():
        return "file"
    if "://" not in spec and not path.exists():
        raise ValueError(f"--gps {spec}: no such file or serial port")
    return "port"


def ubx_epochs(data: bytes) -> list[tuple[int | None, bytes]]:
    """Cut a UBX byte stream into epochs: [(iTOW ms or None, bytes)], in file order."""
    parser = ubx.UbxParser()
    frames = parser.feed(data) + parser.finish()
    epochs: list[list] = []
    pos = 0
    for f in frames:
        end = f.offset + len(f.raw)
        chunk = data[pos:end]
        pos = end
        itow = None
        if f.msg_class == NAV_CLASS and len(f.payload) >= 4:
            itow = struct.unpack_from("<I", f.payload)[0]
        if itow is not None and (not epochs or epochs[-1][0] != itow):
            epochs.append([itow, bytearray(chunk)])
        elif epochs:
            epochs[-1][1] += chunk
        else:
            epochs.append([None, bytearray(chunk)])
    if pos < len(data):
        if epochs:
            epochs[-1][1] += data[pos:]
        else:
            epochs.append([None, bytearray(data[pos:])])
    return [(itow, bytes(b)) for itow, b in epochs]


class UbxReplay:
    """Replays a UBX file into the gps wire, one scheduler event per epoch."""

    def __init__(self, path: str, sched, wire, fcy_hz: int, start_s: float = 0.0):
        self.path = path
        self.sched = sched
        self.fcy_hz = fcy_hz
        self.sender = LineSender(wire, GPS_BAUD)
        data = pathlib.Path(path).read_bytes()
        parser = ubx.UbxParser()
        if not (parser.feed(data) + parser.finish()):   # not a UBX log: replaying it would
            raise ValueError(f"--gps {path}: "              # feed the firmware noise, silently
                             + ("the file is empty" if not data else
                                f"no UBX frame in its {len(data)} bytes (not a u-blox binary log?)"))
        self.epochs = ubx_epochs(data)
        first = next((e[0] for e in self.epochs if e[0] is not None), None)
        self._first_itow = first
        self.start_s = start_s
        self._i = 0
        self.bytes_sent = 0
        self.epochs_sent = 0
        self._cb = self._send_next

    def _time_of(self, itow):
        if itow is None or self._first_itow is None:
            return self.start_s
        dt_ms = (itow - self._first_itow) % (7 * 24 * 3600 * 1000)     # iTOW wraps each week
        return self.start_s + dt_ms / 1000.0

    def start(self) -> None:
        self._schedule()

    def _schedule(self):
        if self._i >= len(self.epochs):
            return
        itow, _ = self.epochs[self._i]
        cycle = max(round(self._time_of(itow) * self.fcy_hz), self.sched.now)
        self.sched.at(cycle, self._cb)

    def _send_next(self):
        _, data = self.epochs[self._i]
        self._i += 1
        self.sender.send(self.sched.now, data)
        self.bytes_sent += len(data)
        self.epochs_sent += 1
        self._schedule()

    def stats(self) -> dict:
        return {"kind": "replay", "file": str(self.path), "epochs": len(self.epochs),
                "epochs_sent": self.epochs_sent, "bytes_sent": self.bytes_sent}


class SerialGps:
    """A real receiver on a serial port, bound to UART2 (real-time modes only)."""

    def __init__(self, url: str, rx_wire, tx_wire, fcy_hz: int, port=None):
        if port is None:
            import serial
            try:
                port = serial.serial_for_url(url, baudrate=GPS_BAUD, timeout=0)
            except (serial.SerialException, ValueError) as e:
                raise ValueError(f"--gps {url}: cannot open the port: {e}") from None
        self.url = url
        self.port = port
        self.fcy_hz = fcy_hz
        self.sender = LineSender(rx_wire, GPS_BAUD)
        self.receiver = LineReceiver(tx_wire, GPS_BAUD)
        self.bytes_in = 0
        self.bytes_out = 0

    def service(self, cycle: int) -> None:
        n = self.port.in_waiting
        if n:
            data = self.port.read(n)
            self.sender.send(cycle, data)
            self.bytes_in += len(data)
        out = self.receiver.take(cycle)
        if out:
            self.port.write(out)
            self.bytes_out += len(out)

    def close(self) -> None:
        self.port.close()

    def stats(self) -> dict:
        return {"kind": "serial", "port": self.url, "bytes_in": self.bytes_in, "bytes_out": self.bytes_out}
