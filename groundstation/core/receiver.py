"""A port's packet counters (thesis 4.2.1: "counters of good and faulty packets are shown").

The port's state machine is protocol's `SignatureParser` (groundstation/core/port.py feeds it):
the signature selects the length, then the Fletcher-8 checksum and the stop byte decide; it
hands out only the packets that passed every check, so faults exist here only as numbers: the
parser's statistics, and the packets lost on the way that the packets' own counters reveal.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from protocol.sigframe import SignatureParser

FAULT_KINDS = ("checksum_errors", "length_errors", "stop_errors", "field_errors", "truncated")


@dataclass(frozen=True)
class PortCounters:
    """A port's counters, for the UI: good packets and each kind of fault."""

    port: str
    good: int = 0
    checksum_errors: int = 0
    length_errors: int = 0   # unknown signature: no length known
    stop_errors: int = 0
    field_errors: int = 0    # a real packet with a field outside its range: dropped whole
    truncated: int = 0       # cut off at the end of the stream
    bytes_in: int = 0
    bytes_skipped: int = 0   # bytes in no delivered packet
    per_message: dict[str, int] = field(default_factory=dict)
    sequence_gaps: int = 0   # times a packet counter did not follow on (loss, or a gondola reset)
    missed_packets: int = 0  # packets the counters say were lost (a reset's jump counts too)

    @property
    def faulty(self) -> int:
        return (self.checksum_errors + self.length_errors + self.stop_errors + self.field_errors
                + self.truncated)


class SequenceCounter:
    """Packets lost on the way, from the packets' own counters.

    `fields` maps a packet name to (its counter field, the counter's modulus), e.g.
    {"IMU": ("seq", 256)}: a jump in the counter means packets were lost on the way even when
    every byte that arrived was good (a radio drop-out; a gondola reset's jump counts too).
    """

    def __init__(self, fields: dict[str, tuple[str, int]] | None = None) -> None:
        self.fields = dict(fields or {})
        self._last: dict[str, int] = {}
        self.gaps = 0
        self.missed = 0

    def count(self, name: str, fields: dict) -> None:
        """One packet that the port accepted (call only for names in `fields`)."""
        field_name, modulus = self.fields[name]
        value = fields[field_name]
        last = self._last.get(name)
        if last is not None:
            gap = (value - last - 1) % modulus
            if gap:
                self.gaps += 1
                self.missed += gap
        self._last[name] = value


def port_counters(port: str, parser: SignatureParser, sequence: SequenceCounter) -> PortCounters:
    """A port's counters now: its parser's statistics and the sequence counter's tally."""
    s = parser.stats
    return PortCounters(
        port=port, good=s["frames"], checksum_errors=s["checksum_errors"],
        length_errors=s["length_errors"], stop_errors=s["stop_errors"],
        field_errors=s["field_errors"], truncated=s["truncated"], bytes_in=s["bytes_in"],
        bytes_skipped=s["bytes_skipped"], per_message=s["messages"],
        sequence_gaps=sequence.gaps, missed_packets=sequence.missed)
