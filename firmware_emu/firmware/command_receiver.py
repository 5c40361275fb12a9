"""The firmware's uplink command receiver: the byte-at-a-time state machine the U1RX ISR runs,
written as C would be and sharing no code with protocol/'s parsers (the uplink table,
protocol.link.UPLINK, is shared as data: signatures, payload sizes, field ranges).

    rx = CommandReceiver()
    cycles = rx.byte(b)          # one received byte; the cycles this state's C costs
    if rx.ready:                 # a checked command: rx.command (its PacketType), rx.buf
        rx.ready = False

The framing is this rig's (docs/protocol.md section 5), not the thesis's: thesis 4.1.2 says only
that each command starts with an 8-bit control character that selects its service. The C (b is
the byte just read from U1RXREG; `cmd` a static struct; SIG1 selects the payload length):

    switch (cmd.state) {
    case HUNT:    if (b == 0xA5) cmd.state = SIG1;                                    break;
    case SIG1:    switch (b) {
                  case 'M': cmd.len = 5; break;  case 'R': cmd.len = 2; break;
                  case 'C': cmd.len = 2; break;  case 'H': cmd.len = 5; break;
                  default:  cmd.signature_errors++;
                            if (b != 0xA5) cmd.state = HUNT;     /* A5 A5 'M': sync at the 2nd */
                            goto done;
                  }
                  cmd.sig = b; cmd.ck_a = 0xA5 + b; cmd.ck_b = 0xA5 + cmd.ck_a;
                  cmd.count = 0; cmd.state = PAYLOAD;                                 break;
    case PAYLOAD: cmd.buf[cmd.count++] = b; FLETCHER(b);
                  if (cmd.count == cmd.len) cmd.state = CK_A;                         break;
    case CK_A:    if (b == cmd.ck_a) cmd.state = CK_B;
                  else { cmd.checksum_errors++; cmd.state = HUNT; }                   break;
    case CK_B:    if (b == cmd.ck_b) cmd.state = STOP;
                  else { cmd.checksum_errors++; cmd.state = HUNT; }                   break;
    case STOP:    if (b != 0x0A) cmd.stop_errors++;
                  else if (!fields_in_range(&cmd)) cmd.field_errors++;  /* magic, |p| <= 1000 */
                  else cmd_execute(&cmd);
                  cmd.state = HUNT;                                                   break;
    }

Like the UBX receiver (ubx_receiver.py), it has no look-back: a rejected candidate's bytes are
not searched again. There is no length field, so no length can exceed the buffer: each known
signature's payload fits CMD_BUFFER_BYTES. Checks in the order the bytes arrive (signature,
CK_A, CK_B, stop byte, field ranges), where protocol's parser, holding the whole candidate,
tests the stop byte before the checksum: the same packets are accepted, the rejections may be
counted under another name.
"""
from __future__ import annotations

import struct
from typing import NamedTuple

from protocol.layout import WIRE_TYPES
from protocol.link import UPLINK

from . import costs as C
from .framing import SIG0, STOP

# enum cmd_state
HUNT, SIG1, PAYLOAD, CK_A, CK_B, STOP_BYTE = range(6)
STATE_NAMES = ("HUNT", "SIG1", "PAYLOAD", "CK_A", "CK_B", "STOP")


class Command(NamedTuple):
    """What the C's `switch (b)` in SIG1 knows of one command, and its field checks."""
    name: str
    signature: int
    length: int
    checks: tuple               # (unpack_from, lo, hi, special) per range-checked field
    stop_cycles: int            # the STOP state with this command's field checks


def _command(t) -> Command:
    checks, offset = [], 0
    for f in t.layout.fields:
        if f.lo is not None or f.hi is not None:
            lo, hi = f.valid_range()
            checks.append((struct.Struct("<" + WIRE_TYPES[f.type][0]).unpack_from, offset, lo, hi,
                           frozenset(f.special)))
        offset += f.size
    return Command(t.name, t.signature, t.layout.size, tuple(checks),
                   C.CMD_STOP + C.CMD_FIELD_CHECK * len(checks))


COMMANDS = tuple(_command(t) for t in UPLINK.types)
#: The payload buffer: the longest command's payload (no length on the wire can exceed it).
CMD_BUFFER_BYTES = max(c.length for c in COMMANDS)


class CommandReceiver:
    __slots__ = ("state", "command", "count", "ck_a", "ck_b", "buf", "ready", "_by_signature",
                 "frames", "signature_errors", "checksum_errors", "stop_errors", "field_errors")

    def __init__(self):
        self._by_signature = [None] * 256
        for c in COMMANDS:
            self._by_signature[c.signature] = c
        self.buf = bytearray(CMD_BUFFER_BYTES)
        self.reset()

    def reset(self):
        """crt0: the struct zeroed (state HUNT)."""
        self.state = HUNT
        self.command = None
        self.count = self.ck_a = self.ck_b = 0
        self.buf[:] = bytes(CMD_BUFFER_BYTES)
        self.ready = False
        self.frames = 0
        self.signature_errors = 0
        self.checksum_errors = 0
        self.stop_errors = 0
        self.field_errors = 0

    @property
    def bad(self) -> int:
        """Every rejected candidate (the IMU packet's cmd_bad)."""
        return self.signature_errors + self.checksum_errors + self.stop_errors + self.field_errors

    @property
    def hunting(self) -> bool:
        """True while an A5 would start a packet (HUNT, or SIG1 where A5 keeps the sync)."""
        return self.state <= SIG1

    def byte(self, b: int) -> int:
        """One byte (0..255) through the switch; returns the cycles of the state it ran
        (costs.py, "U1RX: the command receiver"). Sets `ready` on a packet that passed."""
        st = self.state
        if st == PAYLOAD:
            n = self.count
            self.buf[n] = b
            n += 1
            self.count = n
            a = (self.ck_a + b) & 0xFF
            self.ck_a = a
            self.ck_b = (self.ck_b + a) & 0xFF
            if n == self.command.length:
                self.state = CK_A
            return C.CMD_PAYLOAD
        if st == HUNT:
            if b == SIG0:
                self.state = SIG1
            return C.CMD_HUNT
        if st == SIG1:
            cmd = self._by_signature[b]
            if cmd is None:
                self.signature_errors += 1
                if b != SIG0:
                    self.state = HUNT
                return C.CMD_SIG1_UNKNOWN
            self.command = cmd
            a = (SIG0 + b) & 0xFF
            self.ck_a = a
            self.ck_b = (SIG0 + a) & 0xFF
            self.count = 0
            self.state = PAYLOAD
            return C.CMD_SIG1
        if st == CK_A:
            if b == self.ck_a:
                self.state = CK_B
            else:
                self.checksum_errors += 1
                self.state = HUNT
            return C.CMD_CK
        if st == CK_B:
            if b == self.ck_b:
                self.state = STOP_BYTE
            else:
                self.checksum_errors += 1
                self.state = HUNT
            return C.CMD_CK
        # STOP
        self.state = HUNT
        cmd = self.command
        if b != STOP:
            self.stop_errors += 1
            return C.CMD_STOP
        buf = self.buf
        for unpack_from, offset, lo, hi, special in cmd.checks:
            v = unpack_from(buf, offset)[0]
            if not lo <= v <= hi and v not in special:
                self.field_errors += 1
                return cmd.stop_cycles
        self.frames += 1
        self.ready = True
        return cmd.stop_cycles

    def packet_bytes(self) -> bytes:
        """The packet just accepted, SIG0 to STOP (for the bench's audit; the C has no copy)."""
        cmd = self.command
        return (bytes((SIG0, cmd.signature)) + bytes(self.buf[:cmd.length])
                + bytes((self.ck_a, self.ck_b, STOP)))
