"""The firmware's UBX receiver: the byte-at-a-time state machine the U2RX ISR runs (thesis 4.1.8),
written as the thesis's C would be and sharing no code with protocol/'s parsers.

    rx = UbxReceiver()
    cycles = rx.byte(b)          # one received byte; the cycles this state's C costs
    if rx.ready:                 # a checked frame is in rx.buf[:rx.length]
        rx.ready = False
        ... rx.msg_class, rx.msg_id, rx.length, rx.buf ...

The C it stands for (b is the byte just read from U2RXREG; `ubx` a static struct):

    switch (ubx.state) {
    case SYNC1:   if (b == 0xB5) ubx.state = SYNC2;                                   break;
    case SYNC2:   if (b == 0x62) ubx.state = CLASS;
                  else if (b != 0xB5) ubx.state = SYNC1;       /* B5 B5 62: sync at the 2nd */
                  break;
    case CLASS:   ubx.cls = b; ubx.ck_a = b; ubx.ck_b = b; ubx.state = ID;            break;
    case ID:      ubx.id = b; FLETCHER(b); ubx.state = LEN1;                         break;
    case LEN1:    ubx.len = b; FLETCHER(b); ubx.state = LEN2;                        break;
    case LEN2:    ubx.len |= b << 8; FLETCHER(b);
                  if (ubx.len > UBX_BUFFER_BYTES) { ubx.length_errors++; ubx.state = SYNC1; }
                  else { ubx.count = 0; ubx.state = ubx.len ? PAYLOAD : CK_A; }
                  break;
    case PAYLOAD: ubx.buf[ubx.count++] = b; FLETCHER(b);
                  if (ubx.count == ubx.len) ubx.state = CK_A;                         break;
    case CK_A:    if (b == ubx.ck_a) ubx.state = CK_B;
                  else { ubx.checksum_errors++; ubx.state = SYNC1; }                  break;
    case CK_B:    if (b == ubx.ck_b) { ubx.frames++; ubx_frame(); }
                  else ubx.checksum_errors++;
                  ubx.state = SYNC1;                                                  break;
    }
    /* FLETCHER(b): ubx.ck_a += b; ubx.ck_b += ubx.ck_a;   (uint8_t: mod 256) */

What this C does that protocol.ubx.UbxParser does not (tests/firmware_emu/firmware/
test_receivers_differential.py states each):
- **No look-back.** A rejected candidate's bytes are gone: the hunt for the next B5 62 goes on
  from the byte after the one that failed, never from the byte after the rejected B5 (the C keeps
  no history to rescan). A false sync whose length field points past a real frame swallows it;
  protocol's parser, which rescans, finds it. pyubx2's reader has no look-back either.
- **A fixed buffer.** `ubx.buf` holds UBX_BUFFER_BYTES; a length field above that is rejected
  at the second length byte (a `length_errors`, as protocol counts a length above its 1024), so a
  real frame longer than the buffer is never accepted: the C has nowhere to put it. The rig's
  receiver sends at most 52 (NAV-SOL); protocol accepts up to 1024.
"""
from __future__ import annotations

from . import costs as C

#: The receive buffer: NAV-SOL's 52 bytes are the longest payload the firmware keeps, rounded up.
UBX_BUFFER_BYTES = 64
SYNC_1, SYNC_2 = 0xB5, 0x62

# enum ubx_state
SYNC1, SYNC2, CLASS, ID, LEN1, LEN2, PAYLOAD, CK_A, CK_B = range(9)
STATE_NAMES = ("SYNC1", "SYNC2", "CLASS", "ID", "LEN1", "LEN2", "PAYLOAD", "CK_A", "CK_B")


class UbxReceiver:
    __slots__ = ("state", "msg_class", "msg_id", "length", "count", "ck_a", "ck_b", "buf", "ready",
                 "frames", "checksum_errors", "length_errors")

    def __init__(self):
        self.buf = bytearray(UBX_BUFFER_BYTES)
        self.reset()

    def reset(self):
        """crt0: the struct zeroed (state SYNC1)."""
        self.state = SYNC1
        self.msg_class = self.msg_id = self.length = self.count = 0
        self.ck_a = self.ck_b = 0
        self.buf[:] = bytes(UBX_BUFFER_BYTES)
        self.ready = False
        self.frames = 0
        self.checksum_errors = 0
        self.length_errors = 0

    @property
    def hunting(self) -> bool:
        """True while a B5 would start a frame (SYNC1, or SYNC2 where B5 keeps the sync)."""
        return self.state <= SYNC2

    def byte(self, b: int) -> int:
        """One byte (0..255) through the switch; returns the cycles of the state it ran
        (costs.py, "U2RX: the UBX receiver"). Sets `ready` when CK_B checks a frame."""
        st = self.state
        if st == PAYLOAD:                       # the most frequent state first
            n = self.count
            self.buf[n] = b
            n += 1
            self.count = n
            a = (self.ck_a + b) & 0xFF
            self.ck_a = a
            self.ck_b = (self.ck_b + a) & 0xFF
            if n == self.length:
                self.state = CK_A
            return C.UBX_PAYLOAD
        if st == SYNC1:
            if b == SYNC_1:
                self.state = SYNC2
            return C.UBX_SYNC1
        if st == SYNC2:
            if b == SYNC_2:
                self.state = CLASS
            elif b != SYNC_1:
                self.state = SYNC1
            return C.UBX_SYNC2
        if st == CLASS:
            self.msg_class = b
            self.ck_a = self.ck_b = b
            self.state = ID
            return C.UBX_CLASS
        if st == ID:
            self.msg_id = b
            a = (self.ck_a + b) & 0xFF
            self.ck_a = a
            self.ck_b = (self.ck_b + a) & 0xFF
            self.state = LEN1
            return C.UBX_ID
        if st == LEN1:
            self.length = b
            a = (self.ck_a + b) & 0xFF
            self.ck_a = a
            self.ck_b = (self.ck_b + a) & 0xFF
            self.state = LEN2
            return C.UBX_LEN1
        if st == LEN2:
            n = self.length | b << 8
            self.length = n
            a = (self.ck_a + b) & 0xFF
            self.ck_a = a
            self.ck_b = (self.ck_b + a) & 0xFF
            if n > UBX_BUFFER_BYTES:
                self.length_errors += 1
                self.state = SYNC1
            else:
                self.count = 0
                self.state = PAYLOAD if n else CK_A
            return C.UBX_LEN2
        if st == CK_A:
            if b == self.ck_a:
                self.state = CK_B
            else:
                self.checksum_errors += 1
                self.state = SYNC1
            return C.UBX_CK_A
        # CK_B
        if b == self.ck_b:
            self.frames += 1
            self.ready = True
        else:
            self.checksum_errors += 1
        self.state = SYNC1
        return C.UBX_CK_B

    def frame_bytes(self) -> bytes:
        """The frame just checked, sync to CK_B (for tests and instruments; the C has no copy)."""
        n = self.length
        return (bytes((SYNC_1, SYNC_2, self.msg_class, self.msg_id, n & 0xFF, n >> 8))
                + bytes(self.buf[:n]) + bytes((self.ck_a, self.ck_b)))
