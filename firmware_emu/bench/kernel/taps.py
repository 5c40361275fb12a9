"""Taps: `--tap STREAM=FILE` records the raw bytes of one stream, in wire order, as they
complete on the line (a retracted, never-sent frame is never recorded).

Streams (docs/gondola.md "Taps"):
  radio-down          what reaches the ground end of the radio (after its latency and faults)
  radio-down@gondola  what the gondola's UART1 sent
  radio-up            what reaches the gondola's UART1 RX (after the radio)
  radio-up@ground     what the ground peer sent
  gps                 the receiver (or --gps replay) -> UART2 RX
  gps-tx              UART2 TX -> the receiver (CFG messages)
  camera              the camera tracker -> the ground peer
"""
from __future__ import annotations

import os

from groundstation.flightlog.partial_file import finish_partial, partial_path

from firmware_emu.bench.kernel.line import LineReceiver

__all__ = ["Tap", "STREAMS", "parse_tap_args"]

STREAMS = ("radio-down", "radio-down@gondola", "radio-up", "radio-up@ground", "gps", "gps-tx",
           "camera")


def parse_tap_args(items: list[str]) -> dict[str, str]:
    """['radio-down=out/down.bin', ...] -> {stream: path}; ValueError names a bad item."""
    out: dict[str, str] = {}
    files: dict[str, str] = {}      # the file, however spelt -> the stream already writing it
    for item in items:
        stream, sep, path = item.partition("=")
        if not sep or not path:
            raise ValueError(f"--tap {item!r}: expected STREAM=FILE")
        if stream not in STREAMS:
            raise ValueError(f"--tap {item!r}: unknown stream {stream!r} (streams: {', '.join(STREAMS)})")
        if stream in out:
            raise ValueError(f"--tap {stream}: given twice")
        key = os.path.realpath(path)
        if key in files:    # two streams' bytes interleaved in one file would be neither
            raise ValueError(f"--tap {item!r}: {path} is already the file of --tap {files[key]}")
        files[key] = stream
        out[stream] = path
    return out


class Tap:
    def __init__(self, stream: str, wire, baud: float, path: str):
        self.stream = stream
        self.path = path
        self.rx = LineReceiver(wire, baud)
        self._f = open(partial_path(path), "wb")      # renamed to `path` by close()
        self.bytes = 0

    def flush(self, cycle: int) -> None:
        data = self.rx.take(cycle)
        if data:
            self._f.write(data)
            self.bytes += len(data)

    def discard(self) -> None:
        """Close without writing: the partial file goes (a run refused before it began; close()
        then does nothing)."""
        if not self._f.closed:
            self._f.close()
            os.remove(partial_path(self.path))

    def close(self, cycle: int) -> None:
        if self._f.closed:
            return
        self.flush(cycle)
        self._f.close()
        finish_partial(self.path)
