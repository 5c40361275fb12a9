"""A port's packet counters (thesis 4.2.1: "counters of good and faulty packets are shown").

The port's state machine is protocol's `SignatureParser` (groundstation/core/port.py feeds it):
the signature selects the length, then the Fletcher-8 checksum and the stop byte decide; it
hands out only the packets that passed every check, so faults exist here only as numbers: the
parser's statistics, and the packets lost on the way that the packets' own counters reveal.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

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
    # passed the parser but rejected by the plausibility checks (groundstation/plausibility.py),
    # per check; counted in `good` too (the parser's count), never used
    implausible_checks: dict[str, int] = field(default_factory=dict)
    resyncs: int = 0         # packets accepted as a new reference after a rejected one

    @property
    def implausible(self) -> int:
        return sum(self.implausible_checks.values())

    @property
    def faulty(self) -> int:
        return (self.checksum_errors + self.length_errors + self.stop_errors + self.field_errors
                + self.truncated)


class SequenceCounter:
    """Packets lost on the way, from the packets' own counters.

    `fields` maps a packet name to (its counter field, the counter's modulus), e.g.
    {"IMU": ("seq", 256)}: a jump in the counter means packets were lost on the way even when
    every byte that arrived was good (a radio drop-out; a gondola reset's jump counts too).
    `counter(name)` is the function to call with each accepted packet of that name.
    """

    def __init__(self, fields: dict[str, tuple[str, int]] | None = None) -> None:
        self.fields = dict(fields or {})
        self.gaps = 0
        self.missed = 0

    def counter(self, name: str) -> Callable[[Mapping[str, Any]], None]:
        field_name, modulus = self.fields[name]
        last: list[int | None] = [None]

        def count(fields: Mapping[str, Any]) -> None:
            value = fields[field_name]
            previous, last[0] = last[0], value
            if previous is not None:
                gap = (value - previous - 1) % modulus
                if gap:
                    self.gaps += 1
                    self.missed += gap
        return count


def port_counters(port: str, parser: SignatureParser, sequence: SequenceCounter,
                  implausible: dict[str, int] | None = None, resyncs: int = 0) -> PortCounters:
    """A port's counters now: its parser's statistics, the sequence counter's tally and the
    plausibility checks' rejections."""
    s = parser.stats
    return PortCounters(
        port=port, good=s["frames"], checksum_errors=s["checksum_errors"],
        length_errors=s["length_errors"], stop_errors=s["stop_errors"],
        field_errors=s["field_errors"], truncated=s["truncated"], bytes_in=s["bytes_in"],
        bytes_skipped=s["bytes_skipped"], per_message=s["messages"],
        sequence_gaps=sequence.gaps, missed_packets=sequence.missed,
        implausible_checks=dict(implausible or {}), resyncs=resyncs)
