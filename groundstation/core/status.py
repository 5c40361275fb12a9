"""The gondola's IMU status bits as the station shows them: a table, one line per bit.

Each protocol status bit (protocol.link.STATUS, docs/protocol.md "status bits") has one
`StatusBit` here saying when it is a fault, which fault (the key in the snapshot's `faults`),
the text the operator sees, and whether its changes are events (the bits latched per packet,
the overruns, would be a stream of events; they are counted instead). A new bit in protocol is
one more line here; tests/groundstation/test_status_bits.py refuses a protocol bit without one.
"""
from __future__ import annotations

from typing import NamedTuple

from protocol.link import STATUS


class StatusBit(NamedTuple):
    name: str            # protocol.link.STATUS's name of the bit
    fault_when: int      # 1: the bit set is the fault; 0: the bit clear is
    fault: str           # its key in Snapshot.faults
    text: str            # what the operator sees
    event: bool          # a change is an event (shown, logged)


STATUS_BITS: tuple[StatusBit, ...] = (
    StatusBit("gps_fix", 0, "gps", "no fix (the gondola's GPS status)", True),
    StatusBit("compass_ok", 0, "compass", "flagged by the gondola (compass_ok = 0)", True),
    StatusBit("motor_timeout", 1, "motors",
              "stopped by the gondola: no valid MOTORS for its timeout", True),
    StatusBit("just_reset", 1, "gondola_reset", "the gondola has just reset", True),
    StatusBit("uart_overrun", 1, "uart_overrun",
              "a UART receive overrun on the gondola since its previous packet", False),
    StatusBit("tick_overrun", 1, "tick_overrun",
              "a 20 ms tick on the gondola overran (or dropped a packet)", False),
    StatusBit("anemo_stall", 1, "anemometer",
              "no anemometer pulse for more than 1 s (wind read as 0 m/s)", True),
)

_BY_NAME = {b.name: b for b in STATUS_BITS}
_MASKS = tuple((1 << STATUS.index(b.name), b) for b in STATUS_BITS)


def _faults_of(status: int) -> tuple[StatusBit, ...]:
    return tuple(b for mask, b in _MASKS if bool(status & mask) == bool(b.fault_when))


# the faults each status byte raises, and the bits whose changes are events (a table: per packet)
FAULTS_OF_STATUS: tuple[tuple[StatusBit, ...], ...] = tuple(_faults_of(v) for v in range(256))
EVENT_MASK = sum(mask for mask, b in _MASKS if b.event)
LATCHED = tuple((mask, b.name) for mask, b in _MASKS if not b.event)


def status_bit(name: str) -> StatusBit:
    return _BY_NAME[name]


def status_changes(old: int, new: int) -> list[tuple[StatusBit, bool]]:
    """The event bits that changed from `old` to `new`: (bit, True if the fault is now raised)."""
    changed = (old ^ new) & EVENT_MASK
    out = []
    for mask, b in _MASKS:
        if changed & mask:
            out.append((b, bool(new & mask) == bool(b.fault_when)))
    return out
