"""One serial port's receiving side, the same for the radio and the camera tracker (thesis 4.2.1).

    port = Port("radio", "radio-down", LinkParser("down"), {"IMU": ("seq", 256)}, timeout_us,
                events)
    port.consumers["IMU"] = measurements.on_imu       # f(fields, t_us) per accepted packet
    came_up = port.feed(data, t_us)                    # True if the link came (back) up

A port is protocol's state machine (`SignatureParser`) with its counters (receiver.py), its link
monitor
(only accepted packets keep a link up: a noisy line is as dead as a silent one), the listeners
that see every accepted packet before the core uses it (what a test rig audits), the consumers
that use it, and the raw log: the bytes as received, one record per completed packet with any
garbage before it, at the packet's arrival time, so that replaying the records through the same
parser gives the same packets at the same times, faults included.
"""
from __future__ import annotations

from typing import Any, Callable

from protocol.sigframe import Packet, SignatureParser

from groundstation.core.events import EventLog
from groundstation.core.link_monitor import LinkMonitor
from groundstation.core.log_sink import LogSink
from groundstation.core.receiver import PortCounters, SequenceCounter, port_counters

RAW_FLUSH_BYTES = 4096           # log garbage in bounded records even if no packet completes


class Port:
    def __init__(self, name: str, stream: str, parser: SignatureParser,
                 sequence_fields: dict[str, tuple[str, int]] | None, timeout_us: int,
                 events: EventLog) -> None:
        self.name = name                  # "radio" or "camera": the listeners' port name
        self.stream = stream              # the log's stream: "radio-down" or "camera"
        self.parser = parser
        self._parse = parser.feed
        self.sequence = SequenceCounter(sequence_fields)
        self._counted = frozenset(self.sequence.fields)
        self.link = LinkMonitor(name, timeout_us)
        self.listeners: list[Callable[[str, Packet, float], None]] = []
        self.consumers: dict[str, Callable[[dict[str, Any], int], None]] = {}
        self.log: LogSink | None = None
        self._pending = bytearray()
        self._events = events

    def feed(self, data: bytes, t_us: int) -> bool:
        """Bytes received at t_us; True if they brought the link (back) up."""
        packets = self._parse(data)
        if self.log is not None:
            self._log_raw(data, t_us, bool(packets))
        if not packets:
            return False
        counted, listeners, consumers = self._counted, self.listeners, self.consumers
        for p in packets:
            name = p.name
            if name in counted:
                self.sequence.count(name, p.fields)
            for listener in listeners:
                listener(self.name, p, t_us / 1e6)
            consume = consumers.get(name)
            if consume is not None:
                consume(p.fields, t_us)
        if self.link.saw_valid(t_us):
            self._events.add(t_us, "link", port=self.name, state="ok")
            return True
        return False

    def expire(self, t_us: int) -> bool:
        """At t_us: True if the link is lost at this instant (an event is noted)."""
        if self.link.expire(t_us):
            self._events.add(t_us, "link", port=self.name, state="lost")
            return True
        return False

    def counters(self) -> PortCounters:
        return port_counters(self.name, self.parser, self.sequence)

    # -- the raw log ----------------------------------------------------------------------------
    def start_log(self, sink: LogSink | None) -> None:
        self._pending.clear()
        self.log = sink

    def flush_log(self, t_us: int) -> None:
        """Write what is pending (garbage after the last packet) before the log stops."""
        if self.log is not None and self._pending:
            self.log.write(self.stream, t_us, bytes(self._pending))
            self._pending.clear()

    def _log_raw(self, data: bytes, t_us: int, completed: bool) -> None:
        pending = self._pending
        pending += data
        if completed or len(pending) >= RAW_FLUSH_BYTES:
            self.log.write(self.stream, t_us, bytes(pending))  # type: ignore[union-attr]
            pending.clear()
