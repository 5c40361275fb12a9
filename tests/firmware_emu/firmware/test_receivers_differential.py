"""The firmware's own receivers (ubx_receiver.py, command_receiver.py) against protocol/'s
parsers and pyubx2's reader, frame for frame, on random, fuzzed and adversarial streams.

Three implementations that share no parsing code: a framing or checksum mistake in one shows
as a disagreement. What each may do differently is stated, and tested as stated:

1. **The firmware's buffer.** A UBX length field above UBX_BUFFER_BYTES (64) is rejected at the
   second length byte: a real frame longer than the buffer is never accepted by the firmware
   (protocol/ takes up to 1024, pyubx2 any length).
2. **No look-back** (the firmware and pyubx2): a rejected candidate's bytes are not searched
   again, so a false sync whose length points past a real frame swallows it; protocol/ rescans
   from the byte after the rejected sync and finds it. Conversely a frame hidden inside another
   frame's payload can be found by a reader that lost sync at the outer frame's start.
3. **pyubx2's headers**: it takes `B5 x` (x not 62) as a two-byte header, so `B5 B5 62` loses
   the frame there (the firmware and protocol/ sync on the second B5); it also reads NMEA (`$`)
   and RTCM3 (`D3`) headers, so those bytes are kept out of the damaged parts of the streams
   below (inside whole frames, where every reader is in sync, anything goes).

The tests:
- `UbxStreams`, `UplinkStreams` (stateful): a stream grows by valid frames (with sync bytes and
  whole frames inside their payloads), overlong frames, and damaged ones: bit flips, truncation,
  length lies, garbage biased to sync bytes, each damaged item followed by a gap long enough
  for every false sync inside it to be rejected by every reader. On such streams, after every
  step, the three agree exactly, except for difference 1 (stated: the expected firmware list is
  protocol/'s without the overlong frames). protocol/ is fed in random chunks (frames split at
  arbitrary boundaries); the firmware byte by byte, as the ISR does.
- `test_any_stream_*`: streams of fragments with no gaps, where difference 2 is free to act;
  what must still hold: every accepted frame is valid; every frame protocol/ accepts (within
  the buffer) is accepted by the firmware wherever the firmware was hunting for a sync at its
  first byte; every frame the firmware accepts is accepted by protocol/ at the same offset or
  lies inside a frame protocol/ accepted.
- concrete cases of each difference.
"""
from __future__ import annotations

from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, invariant, rule

from firmware_emu.firmware.command_receiver import CMD_BUFFER_BYTES, CommandReceiver
from firmware_emu.firmware.ubx_receiver import UBX_BUFFER_BYTES, UbxReceiver
from protocol import link, ubx
from protocol.fletcher import fletcher8
from protocol.link import UPLINK, LinkParser
from protocol.sigframe import frame as sig_frame

from ...protocol.strategies import fields_strategy, out_of_range_strategy
from .receivers import (checksum_ok_ubx, firmware_ubx, firmware_uplink, protocol_ubx,
                        protocol_uplink, pyubx2_ubx)

PYUBX2_HEADERS = (0x24, 0xD3)          # NMEA '$' and RTCM3: pyubx2 reads a header at them


# -- UBX frames ----------------------------------------------------------------------------------
@st.composite
def ubx_known(draw):
    """A frame of a message in protocol's table, every field over its whole range."""
    name = draw(st.sampled_from(["NAV-POSLLH", "NAV-VELNED", "NAV-SOL", "NAV-TIMEGPS", "ACK-ACK",
                                 "CFG-RATE", "NAV-SOL-POLL", "CFG-MSG"]))
    return ubx.encode(name, draw(fields_strategy(ubx.message(name).layout)))


SYNCISH = st.sampled_from([0xB5, 0x62, 0x01, 0x06, 0x00])


@st.composite
def ubx_payload_with_syncs(draw, max_size=UBX_BUFFER_BYTES):
    """A payload full of sync bytes, maybe with a whole valid frame inside it."""
    parts = draw(st.lists(st.one_of(st.binary(max_size=6), st.just(b"\xb5\x62"),
                                    st.lists(SYNCISH, max_size=6).map(bytes)), max_size=8))
    payload = b"".join(parts)
    if draw(st.booleans()):
        inner = ubx.encode_frame(draw(st.integers(0, 255)), draw(st.integers(0, 255)),
                                 draw(st.binary(max_size=8)))
        at = draw(st.integers(0, len(payload)))
        payload = payload[:at] + inner + payload[at:]
    return payload[:max_size]


@st.composite
def ubx_valid(draw):
    if draw(st.booleans()):
        return draw(ubx_known())
    return ubx.encode_frame(draw(st.integers(0, 255)), draw(st.integers(0, 255)),
                            draw(ubx_payload_with_syncs()))


def overlong_ubx(draw):
    """A valid frame longer than the firmware's buffer (its payload free of B5: the firmware
    hunts through it after rejecting the length, difference 1)."""
    n = draw(st.integers(UBX_BUFFER_BYTES + 1, 300))
    payload = bytes(b if b != 0xB5 else 0xB4 for b in draw(st.binary(min_size=n, max_size=n)))
    return ubx.encode_frame(draw(st.integers(0, 255)), draw(st.integers(0, 255)), payload)


def _bit_flips(draw, frame: bytes) -> bytes:
    out = bytearray(frame)
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(0, len(out) - 1))
        out[i] ^= 1 << draw(st.integers(0, 7))
    return bytes(out)


def _length_lie(draw, frame: bytes) -> bytes:
    out = bytearray(frame)
    lie = draw(st.integers(0, 1100).filter(lambda n: n != len(frame) - 8))
    out[4:6] = lie.to_bytes(2, "little")
    if draw(st.booleans()):                       # the checksum made right for the lie's header
        out[-2:] = bytes(fletcher8(bytes(out[2:-2])))
    return bytes(out)


@st.composite
def ubx_damaged(draw):
    frame = draw(ubx_valid())
    kind = draw(st.sampled_from(["flip", "truncate", "lie", "garbage"]))
    if kind == "flip":
        data = _bit_flips(draw, frame)
    elif kind == "truncate":
        data = frame[:draw(st.integers(1, len(frame) - 1))]
    elif kind == "lie":
        data = _length_lie(draw, frame)
    else:
        data = bytes(draw(st.lists(st.one_of(SYNCISH, st.integers(0, 255)), min_size=1, max_size=40)))
    return kind, bytes(b ^ 1 if b in PYUBX2_HEADERS else b for b in data)


def ubx_claims_end(data: bytes) -> int:
    """How far past `data` (followed by zeros) any false sync inside it may read: the end of
    the frame each B5 62 in it claims, by its length field."""
    padded = data + bytes(8)
    end = len(data)
    for q in range(len(data)):
        if padded[q] == 0xB5 and padded[q + 1] == 0x62:
            end = max(end, q + 8 + (padded[q + 4] | padded[q + 5] << 8))
    return end


def ubx_valid_frame_at(stream: bytes, q: int) -> bool:
    if stream[q:q + 2] != b"\xb5\x62" or len(stream) - q < 8:
        return False
    end = q + 8 + (stream[q + 4] | stream[q + 5] << 8)
    return end <= len(stream) and checksum_ok_ubx(stream[q:end])


class UbxStreams(RuleBasedStateMachine):
    """Difference 1 only: on separated streams the three readers agree frame for frame."""

    def __init__(self):
        super().__init__()
        self.stream = bytearray()
        self.fw = UbxReceiver()
        self.fw_frames = []
        self.proto = ubx.UbxParser()
        self.proto_frames = []
        self.overlong = 0
        self.pyubx2_lost = []       # difference 3: frames behind a stray B5

    def _append(self, data: bytes, cuts):
        base = len(self.stream)
        self.stream += data
        got, _ = firmware_ubx(data, self.fw, base)
        self.fw_frames += got
        self.proto_frames += protocol_ubx(data, cuts, finish=False, parser=self.proto)

    @rule(frame=ubx_valid(), cuts=st.lists(st.integers(0, 80), max_size=4))
    def valid_frame(self, frame, cuts):
        self._append(frame, cuts)

    @rule(data=st.data())
    def overlong_frame(self, data):
        self.overlong += 1
        self._append(overlong_ubx(data.draw), ())

    @rule(damaged=ubx_damaged(), cuts=st.lists(st.integers(0, 80), max_size=4))
    def damaged_then_gap(self, damaged, cuts):
        kind, data = damaged
        gap = bytes(ubx_claims_end(data) - len(data) + 8)
        region = data + gap
        # a damaged part that happens to hold a whole valid frame has no single right answer
        assume(not any(ubx_valid_frame_at(region, q) for q in range(len(data))))
        self._append(region, cuts)

    @rule(frame=ubx_valid())
    def stray_sync_then_frame(self, frame):
        # B5 B5 62 ...: the firmware and protocol/ sync on the second B5; pyubx2 takes "B5 B5" as
        # a header and hunts on inside the frame, hence the gap after it (difference 3)
        after = frame[2:]
        assume(not any(b in PYUBX2_HEADERS for b in after))   # pyubx2 hunts through these bytes
        gap = bytes(ubx_claims_end(after) - len(after) + 8)
        assume(not any(ubx_valid_frame_at(after + gap, q) for q in range(len(after))))
        self.pyubx2_lost.append((len(self.stream) + 1, frame))
        self._append(b"\xb5" + frame + gap, ())

    @invariant()
    def the_three_agree(self):
        stream = bytes(self.stream)
        within = [(o, r) for o, r in self.proto_frames if len(r) - 8 <= UBX_BUFFER_BYTES]
        assert self.fw_frames == within
        assert len(self.proto_frames) - len(within) == self.overlong
        assert pyubx2_ubx(stream) == [f for f in self.proto_frames if f not in self.pyubx2_lost]
        # nothing is left undecided at a step's end but the single byte a feed keeps unscanned
        assert self.proto.stats["pending"] <= 1


TestUbxStreams = UbxStreams.TestCase
TestUbxStreams.settings = settings(max_examples=50, stateful_step_count=12, deadline=None)


# -- uplink ----------------------------------------------------------------------------------------
def uplink_types():
    return st.sampled_from(UPLINK.types)


@st.composite
def uplink_valid(draw):
    t = draw(uplink_types())
    return link.encode(t.name, draw(fields_strategy(t.layout)))


@st.composite
def uplink_field_error(draw):
    """A packet with valid framing and a field out of its range: both reject it whole."""
    t = draw(st.sampled_from([t for t in UPLINK.types if t.layout.constrained_fields]))
    fields = draw(fields_strategy(t.layout))
    f = draw(st.sampled_from(t.layout.constrained_fields))
    fields[f.name] = draw(out_of_range_strategy(f))
    return sig_frame(t.signature, t.layout.pack_unchecked(fields))


UPSYNCISH = st.sampled_from([0xA5, 0x0A] + [t.signature for t in UPLINK.types])


@st.composite
def uplink_damaged(draw):
    packet = draw(uplink_valid())
    kind = draw(st.sampled_from(["flip", "truncate", "garbage"]))
    if kind == "flip":
        return _bit_flips(draw, packet)
    if kind == "truncate":
        return packet[:draw(st.integers(1, len(packet) - 1))]
    return bytes(draw(st.lists(st.one_of(UPSYNCISH, st.integers(0, 255)), min_size=1, max_size=30)))


LONGEST_UPLINK = max(t.frame_size for t in UPLINK.types)


def uplink_valid_packet_at(stream: bytes, q: int) -> bool:
    try:
        t = UPLINK.by_signature[stream[q + 1]] if stream[q] == 0xA5 and q + 1 < len(stream) else None
    except KeyError:
        return False
    if t is None or q + t.frame_size > len(stream):
        return False
    try:
        UPLINK.decode(stream[q:q + t.frame_size])
        return True
    except ValueError:
        return False


class UplinkStreams(RuleBasedStateMachine):
    """On separated streams the firmware and protocol/ accept exactly the same packets."""

    def __init__(self):
        super().__init__()
        self.fw = CommandReceiver()
        self.fw_frames = []
        self.proto = LinkParser("up")
        self.proto_frames = []
        self.length = 0
        self.field_errors = 0

    def _append(self, data, cuts):
        got, _ = firmware_uplink(data, self.fw, self.length)
        self.fw_frames += got
        self.proto_frames += protocol_uplink(data, cuts, finish=False, parser=self.proto)
        self.length += len(data)

    @rule(packet=uplink_valid(), cuts=st.lists(st.integers(0, 12), max_size=3))
    def valid_packet(self, packet, cuts):
        self._append(packet, cuts)

    @rule(packet=uplink_valid(), strays=st.integers(1, 3))
    def stray_syncs_then_packet(self, packet, strays):
        # A5 A5 'M' ...: each stray A5 is a rejected candidate (its SIG1 is A5), the packet is found
        self._append(b"\xa5" * strays + packet, ())

    @rule(packet=uplink_field_error())
    def packet_with_a_field_out_of_range(self, packet):
        self.field_errors += 1
        self._append(packet, ())

    @rule(data=uplink_damaged(), cuts=st.lists(st.integers(0, 40), max_size=3))
    def damaged_then_gap(self, data, cuts):
        region = data + bytes(LONGEST_UPLINK)
        assume(not any(uplink_valid_packet_at(region, q) for q in range(len(data))))
        self._append(region, cuts)

    @invariant()
    def the_two_agree(self):
        assert self.fw_frames == self.proto_frames
        assert self.fw.field_errors == self.proto.stats["field_errors"] == self.field_errors
        assert self.fw.frames == len(self.fw_frames)


TestUplinkStreams = UplinkStreams.TestCase
TestUplinkStreams.settings = settings(max_examples=50, stateful_step_count=12, deadline=None)


# -- any stream: difference 2 acts freely -------------------------------------------------------------
def fragments(valid, syncish):
    """Streams of whole frames, their pieces and sync-heavy bytes, back to back (no gaps)."""
    piece = st.one_of(
        valid,
        valid.flatmap(lambda f: st.integers(1, len(f)).map(lambda k: f[:k])),
        valid.flatmap(lambda f: st.integers(0, len(f) - 1).map(lambda k: f[k:])),
        st.tuples(st.lists(syncish, min_size=1, max_size=3), valid).map(lambda t: bytes(t[0]) + t[1]),
        st.lists(syncish, min_size=1, max_size=4).map(bytes),
        st.binary(min_size=1, max_size=12))
    return st.lists(piece, max_size=14).map(b"".join)


def inside_any(q, frames):
    return any(o < q < o + len(r) for o, r in frames)


def assert_lookback_relation(stream, fw_frames, hunting, proto_frames, within_buffer):
    fw_set, proto_set = set(fw_frames), set(proto_frames)
    for o, r in proto_frames:
        if within_buffer(r) and hunting[o]:
            assert (o, r) in fw_set, f"protocol/ accepted a frame at {o} where the firmware was hunting"
    for o, r in fw_frames:
        assert (o, r) in proto_set or inside_any(o, proto_frames), \
            f"the firmware accepted a frame at {o} that protocol/ neither accepted nor held inside a frame"


@settings(max_examples=150, deadline=None)
@given(fragments(ubx_valid(), SYNCISH), st.lists(st.integers(0, 400), max_size=6))
def test_any_stream_the_ubx_receivers_accept_only_valid_frames_and_differ_only_by_look_back(stream, cuts):
    fw, hunting = firmware_ubx(stream)
    proto = protocol_ubx(stream, cuts)
    theirs = pyubx2_ubx(stream)
    for o, r in fw + proto + theirs:
        assert stream[o:o + len(r)] == r and checksum_ok_ubx(r)
    assert all(len(r) - 8 <= UBX_BUFFER_BYTES for _, r in fw)
    assert_lookback_relation(stream, fw, hunting, proto, lambda r: len(r) - 8 <= UBX_BUFFER_BYTES)


@settings(max_examples=150, deadline=None)
@given(fragments(st.one_of(uplink_valid(), uplink_field_error()), UPSYNCISH),
       st.lists(st.integers(0, 150), max_size=6))
def test_any_stream_the_uplink_receivers_accept_only_valid_packets_and_differ_only_by_look_back(stream, cuts):
    fw, hunting = firmware_uplink(stream)
    proto = protocol_uplink(stream, cuts)
    for o, r in fw:
        assert stream[o:o + len(r)] == r
        assert UPLINK.decode(r).name == UPLINK.by_signature[r[1]].name   # framing, checksum, fields
    assert_lookback_relation(stream, fw, hunting, proto, lambda r: True)


# -- each difference, concretely --------------------------------------------------------------------------
POSLLH = ubx.encode("NAV-POSLLH", iTOW=1000, lon=188644000, lat=-339328000, height=120000,
                    hMSL=100000, hAcc=4000, vAcc=6000)
ACK = ubx.encode("ACK-ACK", clsID=0x06, msgID=0x08)


def test_a_frame_longer_than_the_firmware_s_buffer_is_a_length_error_there_and_accepted_elsewhere():
    big = ubx.encode_frame(0x01, 0x30, bytes(UBX_BUFFER_BYTES + 1))     # 65 bytes: NAV-SVINFO-like
    stream = big + ACK
    rx = UbxReceiver()
    fw, _ = firmware_ubx(stream, rx)
    assert fw == [(len(big), ACK)] and rx.length_errors == 1 and rx.checksum_errors == 0
    assert protocol_ubx(stream) == pyubx2_ubx(stream) == [(0, big), (len(big), ACK)]
    fits = ubx.encode_frame(0x01, 0x30, bytes(UBX_BUFFER_BYTES))
    assert firmware_ubx(fits)[0] == [(0, fits)]


def test_a_false_sync_claiming_past_a_real_frame_swallows_it_without_look_back():
    false_sync = b"\xb5\x62\x01\x02\x10\x00"              # claims 16 payload bytes
    stream = false_sync + ACK + bytes(16) + POSLLH
    fw, _ = firmware_ubx(stream)
    skip = len(false_sync) + len(ACK) + 16
    assert fw == pyubx2_ubx(stream) == [(skip, POSLLH)]    # ACK lost inside the false claim
    assert protocol_ubx(stream) == [(len(false_sync), ACK), (skip, POSLLH)]   # rescanned


def test_b5_b5_62_syncs_on_the_second_b5_in_the_firmware_and_protocol_but_not_in_pyubx2():
    stream = b"\x00\xb5" + ACK
    assert firmware_ubx(stream)[0] == protocol_ubx(stream) == [(2, ACK)]
    assert pyubx2_ubx(stream) == []


def test_a_length_lie_of_60000_is_rejected_at_once_by_the_firmware_and_swallows_pyubx2():
    lie = b"\xb5\x62\x01\x02\x60\xea"                     # 60000 payload bytes
    stream = lie + POSLLH + ACK
    assert firmware_ubx(stream)[0] == protocol_ubx(stream) == [(6, POSLLH), (6 + len(POSLLH), ACK)]
    assert pyubx2_ubx(stream) == []


def test_a_nested_frame_is_found_by_a_receiver_that_lost_sync_at_the_outer_frame():
    inner = ACK
    outer = ubx.encode_frame(0x0A, 0x04, b"\x00" * 3 + inner + b"\x00" * 3)
    stream = b"\xb5\x62\x01\x02\x04\x00" + outer          # a false sync claiming 4 + 2 bytes
    fw, _ = firmware_ubx(stream)
    # the false claim ends inside the outer frame's header: the outer frame is lost, the inner found
    assert fw == pyubx2_ubx(stream) == [(6 + 6 + 3, inner)]
    assert protocol_ubx(stream) == [(6, outer)]


def test_the_uplink_receiver_syncs_on_the_second_a5_and_counts_the_first_as_a_signature_error():
    motors = link.encode("MOTORS", motor1_permille=250, motor2_permille=-250, seq=7)
    rx = CommandReceiver()
    fw, _ = firmware_uplink(b"\xa5" + motors, rx)
    assert fw == protocol_uplink(b"\xa5" + motors) == [(1, motors)]
    assert rx.signature_errors == 1 and rx.bad == 1


def test_no_uplink_payload_exceeds_the_command_buffer():
    # the signature selects the length: no byte on the wire can make the C write past its buffer
    assert CMD_BUFFER_BYTES == max(t.layout.size for t in UPLINK.types)


def test_an_uplink_false_sync_swallows_the_packet_behind_it_in_the_firmware_not_in_protocol():
    # "A5 4D" claims a 10-byte MOTORS frame: the firmware takes the HEARTBEAT's first bytes as its
    # payload and rejects the claim at CK_A, inside the HEARTBEAT (no look-back); protocol/'s
    # parser rejects it at the stop byte and rescans from the byte after the A5
    hb = link.encode("HEARTBEAT", gs_time_ms=5000, seq=3)
    stream = b"\xa5\x4d" + hb
    rx = CommandReceiver()
    assert firmware_uplink(stream, rx)[0] == [] and rx.checksum_errors == 1
    assert protocol_uplink(stream) == [(2, hb)]
    assert firmware_uplink(stream + hb)[0] == [(2 + len(hb), hb)]     # the next one is found
