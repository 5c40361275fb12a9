"""The contract every streaming parser here shares (sans-IO, in the style of h11/wsproto).

- ``feed(data) -> list[frame]``: any bytes, any chunking; never raises; returns the frames that
  became complete, in stream order.
- ``finish() -> list[frame]``: end of stream. A candidate still waiting for bytes can never
  complete, so it is rejected (``truncated``) and the bytes after its sync are rescanned: a
  false sync with a long bogus length must not hide real frames at the end of a capture.
- ``stats``: a snapshot dict: ``frames``, the error counters, ``bytes_in``, ``bytes_skipped``
  (bytes that are part of no delivered frame), ``pending`` (buffered, undecided) and
  ``messages`` (frames per message name). Always ``bytes_in == bytes in delivered frames +
  bytes_skipped + pending`` and ``frames == sum(messages.values())``.

Resynchronisation: a rejected candidate (bad length, stop byte or checksum) discards only its
first byte; the scan restarts at the next byte. So garbage that looks like a partial header
can delay, but never swallow, the real frame behind it.

Subclasses implement ``_scan(final)``, which consumes ``self._buf`` from the front.
"""
from __future__ import annotations

from typing import Any

__all__ = ["StreamParser"]


class StreamParser:
    """Base class: buffering, the per-call fast path and the statistics."""

    #: error counters this family reports (all start at 0)
    COUNTERS: tuple[str, ...] = ("checksum_errors", "length_errors")

    def __init__(self) -> None:
        self._buf = bytearray()
        self._need = 1          # don't scan until the buffer holds this many bytes
        self._base = 0          # stream offset of _buf[0]
        self._counts: dict[str, int] = dict.fromkeys(
            ("frames", *self.COUNTERS, "truncated", "bytes_in", "bytes_skipped"), 0)
        self._messages: dict[str, int] = {}
        self.last_error: str | None = None

    def feed(self, data: bytes | bytearray | memoryview) -> list:
        """Add received bytes; return the frames they completed (maybe none)."""
        buf = self._buf
        buf += data
        if len(buf) < self._need:
            return []            # the UART-ISR fast path: one byte, nothing to decide yet
        return self._scan(False)

    def finish(self) -> list:
        """End of stream: decide every buffered byte; return the last frames."""
        out = self._scan(True)
        if self._buf:            # undecidable leftovers (shorter than any header)
            self._counts["bytes_skipped"] += len(self._buf)
            self._base += len(self._buf)
            self._buf.clear()
        self._need = 1
        return out

    @property
    def stats(self) -> dict[str, Any]:
        out: dict[str, Any] = dict(self._counts)
        # Every byte fed is behind _base (decided) or in _buf (pending): bytes_in is not counted
        # per feed, where a one-byte feed would pay for it (its key only keeps the order).
        out["bytes_in"] = self._base + len(self._buf)
        out["pending"] = len(self._buf)
        out["messages"] = dict(self._messages)
        return out

    def _scan(self, final: bool) -> list:  # pragma: no cover - abstract
        raise NotImplementedError
