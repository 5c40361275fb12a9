"""Corrupt packets that got through: a figure the rig can give and a real system cannot.

A receiver's checks (signature, length, Fletcher-8, stop byte, field ranges) reject almost every
damaged packet; with an 8-bit Fletcher checksum a few damaged ones still pass (docs/protocol.md
section 10). On the bench both ends of a line are in view, so each packet a receiver accepted
can be compared with what its sender really sent:

    audit = PacketAudit("radio-down", source_wire, baud, LinkParser("down"), now_cycle)
    core.add_packet_listener(lambda port, p, t: port == "radio" and audit.delivered(p))
    audit.stats -> {"accepted": n, "accepted_genuine": n, "accepted_corrupt": n, ...}

The sender's bytes are taken from its own end of the Wire (before the radio's faults), as they
complete, and parsed with the same packet table: those packets are the genuine ones. A packet
the receiver accepted whose bytes (SIG0 .. STOP) are not among the genuine packets sent in the
last `horizon_s` is one the faults made and the checks missed: `accepted_corrupt`. The packets
carry counters (IMU seq and tick, MOTORS seq, HEARTBEAT time), so a corrupted packet equal to
another genuine one inside the horizon is not a practical concern.

The sender's bytes of a packet complete before the receiver can have them (the line's latency
is >= 0), so the packets sent are claimed lazily, at each delivery, and the horizon counts from
that claim. The bench also calls `drain()` at every peer slice, so that a receiver that accepts
nothing for a long time (an outage, a gondola in reset) does not leave the sender's bytes piling
up on the line: drain parses them and keeps them, unclaimed, for at most the horizon after they
completed, then keeps only their count. A delivery claims what is left with its own cycle, as
before; the figures change only for a packet accepted more than `horizon_s` after it was sent
during such a silence (none on the built-in scenarios: benchmarks/check_identical.py).
Memory: the packets of the last `horizon_s`, whatever the flight's length.
"""
from __future__ import annotations

from collections import deque

from firmware_emu.bench.kernel.line import LineReceiver

__all__ = ["PacketAudit"]


class PacketAudit:
    def __init__(self, name: str, source_wire, baud: float, parser, now_cycle, fcy_hz: int,
                 horizon_s: float = 10.0):
        self.name = name
        self._source = LineReceiver(source_wire, baud)
        self._parser = parser
        self._now_cycle = now_cycle
        self._horizon_cycles = int(horizon_s * fcy_hz)
        self._genuine: dict[bytes, deque] = {}        # raw packet -> send cycles not yet matched
        self._order: deque = deque()                  # (cycle, raw) of every packet sent
        self._unclaimed: deque = deque()              # (completed cycle, raw) not yet claimed
        self._forgotten = 0                           # unclaimed ones past the horizon
        self.sent = 0
        self.accepted = 0
        self.accepted_genuine = 0
        self.accepted_corrupt = 0
        self.corrupt_examples: list[str] = []          # the first few, as hex, for the summary

    def drain(self) -> None:
        """Parse what the sender completed by now, unclaimed (a slice's housekeeping; it
        changes no figure, see the module's doc)."""
        now = self._now_cycle()
        unclaimed = self._parse_source(now)
        horizon = now - self._horizon_cycles
        while unclaimed and unclaimed[0][0] < horizon:
            unclaimed.popleft()
            self._forgotten += 1

    def _parse_source(self, now: int) -> deque:
        """The sender's packets completed by `now`, added to the unclaimed ones."""
        data = self._source.take(now)
        unclaimed = self._unclaimed
        if data:
            for p in self._parser.feed(data):
                unclaimed.append((now, p.raw))
        return unclaimed

    def _take_source(self) -> None:
        now = self._now_cycle()
        unclaimed = self._parse_source(now)
        if unclaimed or self._forgotten:
            genuine, order = self._genuine, self._order
            for _, raw in unclaimed:
                q = genuine.get(raw)
                if q is None:
                    q = genuine[raw] = deque()
                q.append(now)
                order.append((now, raw))
            self.sent += len(unclaimed) + self._forgotten
            unclaimed.clear()
            self._forgotten = 0
        # forget what is too old to still be on its way (bounded memory on long runs)
        order, horizon = self._order, now - self._horizon_cycles
        while order and order[0][0] < horizon:
            cycle, raw = order.popleft()
            q = self._genuine.get(raw)
            if q and q[0] <= cycle:          # not matched yet: drop that copy
                q.popleft()
                if not q:
                    del self._genuine[raw]

    def delivered(self, packet) -> bool:
        """A packet the receiver accepted; True if it is one the sender sent."""
        self._take_source()
        self.accepted += 1
        raw = packet.raw
        q = self._genuine.get(raw)
        if q:
            q.popleft()                      # the oldest copy sent is the one that arrived
            if not q:
                del self._genuine[raw]
            self.accepted_genuine += 1
            return True
        self.accepted_corrupt += 1
        if len(self.corrupt_examples) < 5:
            self.corrupt_examples.append(raw.hex(" "))
        return False

    @property
    def stats(self) -> dict:
        return {"sent": self.sent, "accepted": self.accepted,
                "accepted_genuine": self.accepted_genuine,
                "accepted_corrupt": self.accepted_corrupt,
                "corrupt_examples": list(self.corrupt_examples)}
