"""One serial port's receiving side, the same for the radio and the camera tracker (thesis 4.2.1).

    port = Port("radio", "radio-down", LinkParser("down"), {"IMU": ("seq", 256)}, timeout_us,
                events)
    port.consume("IMU", measurements.on_imu)          # f(fields, t_us) per accepted packet
    came_up = port.feed(data, t_us)                    # True if the link came (back) up

A port is protocol's state machine (`SignatureParser`) with its counters (receiver.py), the
plausibility checks on what it accepts (`tracks`, groundstation/plausibility.py: a packet that
cannot follow the previous one is counted per check and never used), its link monitor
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
from groundstation.plausibility import TRACKS, PlausibilityLimits

RAW_FLUSH_BYTES = 4096           # log garbage in bounded records even if no packet completes
_NO_ROUTE = (None, None, None)


class Port:
    def __init__(self, name: str, stream: str, parser: SignatureParser,
                 sequence_fields: dict[str, tuple[str, int]] | None, timeout_us: int,
                 events: EventLog, limits: PlausibilityLimits | None = None) -> None:
        self.name = name                  # "radio" or "camera": the listeners' port name
        self.stream = stream              # the log's stream: "radio-down" or "camera"
        self.parser = parser
        self._parse = parser.feed
        self.sequence = SequenceCounter(sequence_fields)
        self.link = LinkMonitor(name, timeout_us)
        self.listeners: list[Callable[[str, Packet, float], None]] = []
        self.rejected_listeners: list[Callable[[str, Packet, float, str], None]] = []
        self._consumers: dict[str, Callable[[dict[str, Any], int], None]] = {}
        # the plausibility checks, one track per packet type (none when disabled)
        self.tracks = ({name: TRACKS[name](limits) for name in parser.table.by_name if name in TRACKS}
                       if limits is not None and limits.enabled else {})
        for name, track in self.tracks.items():
            track.on_verdict = self._verdict_noter(name)
        # per packet name: (its check, its sequence counter, its consumer), each or None
        self._counters = {name: self.sequence.counter(name) for name in self.sequence.fields}
        self._routes: dict[str, tuple[Any, Any, Any]] = {}
        self._route_all()
        self.implausible: dict[str, int] = {}       # per failed check
        self.log: LogSink | None = None
        self._pending = bytearray()
        self._events = events
        self._now_us = 0

    def feed(self, data: bytes, t_us: int) -> bool:
        """Bytes received at t_us; True if they brought the link (back) up."""
        self._now_us = t_us
        packets = self._parse(data)
        if self.log is not None:
            self._log_raw(data, t_us, bool(packets))
        if not packets:
            return False
        listeners, routes = self.listeners, self._routes
        accepted = False
        for p in packets:
            check, count, consume = routes.get(p.name, _NO_ROUTE)
            fields = p.fields
            if check is not None:
                problem = check(fields, t_us)
                if problem is not None:
                    self._reject(p, problem, t_us)
                    continue
            accepted = True
            if count is not None:
                count(fields)
            for listener in listeners:
                listener(self.name, p, t_us / 1e6)
            if consume is not None:
                consume(fields, t_us)
        if not accepted:
            return False
        if self.link.saw_valid(t_us):
            self._events.add(t_us, "link", port=self.name, state="ok")
            return True
        return False

    def consume(self, packet: str, consumer: Callable[[dict[str, Any], int], None]) -> None:
        """`consumer(fields, t_us)` for every accepted packet of that name."""
        self._consumers[packet] = consumer
        self._route_all()

    def _route_all(self) -> None:
        names = set(self.tracks) | set(self._counters) | set(self._consumers)
        self._routes = {
            name: (self.tracks[name].check if name in self.tracks else None,
                   self._counters.get(name), self._consumers.get(name)) for name in names}

    def expire(self, t_us: int) -> bool:
        """At t_us: True if the link is lost at this instant (an event is noted)."""
        if self.link.expire(t_us):
            self._events.add(t_us, "link", port=self.name, state="lost")
            return True
        return False

    def counters(self) -> PortCounters:
        tracks = self.tracks.values()
        return port_counters(self.name, self.parser, self.sequence, self.implausible,
                             sum(t.resyncs for t in tracks))

    def _verdict_noter(self, packet: str) -> Callable[[str], None]:
        """An event for a plausible reset or a resync of `packet`'s track (at the port's now)."""
        def note(verdict: str) -> None:
            self._events.add(self._now_us, "plausibility", port=self.name, packet=packet,
                             verdict=verdict)
        return note

    def _reject(self, packet: Packet, problem: str, t_us: int) -> None:
        """A packet that passed the parser but cannot follow the previous one: counted, shown,
        never used."""
        self.implausible[problem] = self.implausible.get(problem, 0) + 1
        self._events.add(t_us, "implausible", port=self.name, packet=packet.name, check=problem)
        for listener in self.rejected_listeners:
            listener(self.name, packet, t_us / 1e6, problem)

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
