"""The downlink's framing as the firmware's C does it (docs/protocol.md section 5): SIG0, SIG1,
the payload, the Fletcher-8 over SIG0 .. payload, the stop byte. The firmware's own code, so
that a framing mistake in protocol/ cannot cancel out between the gondola and the ground station.

    for (i = 0; i < n; i++) { ck_a += p[i]; ck_b += ck_a; }      /* uint8_t: mod 256 */
"""

SIG0 = 0xA5                 # the C's #defines
STOP = 0x0A


def fletcher8(data) -> tuple[int, int]:
    """(CK_A, CK_B) over `data`, one byte at a time as the C's loop (costs.FLETCHER_PER_BYTE)."""
    a = b = 0
    for x in data:
        a = (a + x) & 0xFF
        b = (b + a) & 0xFF
    return a, b


def frame_packet(signature: int, payload: bytes) -> bytes:
    """A whole signature-framed packet (no field checks: the C sends what its struct holds)."""
    head = bytes((SIG0, signature)) + payload
    return head + bytes(fletcher8(head)) + bytes((STOP,))
