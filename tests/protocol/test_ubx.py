"""UBX: framing, typed encode/decode of every message over its fields' whole ranges, errors."""
import pytest
from hypothesis import given
from hypothesis import strategies as st

from protocol import ubx
from protocol.ubx_messages import BY_KEY, UBX_MESSAGES

from .strategies import fields_strategy


def test_cfg_msg_frame_matches_the_published_checksum():
    frame = ubx.encode_frame(0x06, 0x01, bytes.fromhex("F0 01 00"))
    assert frame == bytes.fromhex("B5 62 06 01 03 00 F0 01 00 FB 11")
    assert ubx.encode("CFG-MSG-RATE", msgClass=0xF0, msgID=0x01, rate=0) == frame


@pytest.mark.parametrize("name, cls, mid, size", [
    ("NAV-POSLLH", 0x01, 0x02, 28), ("NAV-VELNED", 0x01, 0x12, 36), ("NAV-SOL", 0x01, 0x06, 52),
    ("NAV-TIMEGPS", 0x01, 0x20, 16), ("CFG-PRT", 0x06, 0x00, 20), ("CFG-PRT-POLL", 0x06, 0x00, 1),
    ("CFG-RATE", 0x06, 0x08, 6), ("CFG-RATE-POLL", 0x06, 0x08, 0), ("CFG-MSG", 0x06, 0x01, 8),
    ("CFG-MSG-RATE", 0x06, 0x01, 3), ("CFG-MSG-POLL", 0x06, 0x01, 2), ("ACK-ACK", 0x05, 0x01, 2),
    ("ACK-NAK", 0x05, 0x00, 2),
])
def test_class_id_and_payload_length_match_the_u_blox_spec(name, cls, mid, size):
    # u-blox 5 protocol spec (ANTARIS 4 shares these): class, id and payload length per message.
    m = ubx.message(name)
    assert (m.msg_class, m.msg_id, m.layout.size) == (cls, mid, size)


@st.composite
def message_and_fields(draw):
    m = draw(st.sampled_from(UBX_MESSAGES))
    return m, draw(fields_strategy(m.layout))


@given(message_and_fields())
def test_every_message_round_trips_over_its_whole_range(mf):
    m, fields = mf
    frame = ubx.encode(m.name, fields)
    out = ubx.decode(frame)
    assert (out.name, out.msg_class, out.msg_id, out.fields) == (m.name, m.msg_class, m.msg_id, fields)
    assert out.raw == frame and len(frame) == 8 + m.layout.size


@given(st.integers(0, 255), st.integers(0, 255), st.binary(max_size=300))
def test_any_payload_frames_and_decodes_with_or_without_a_layout(cls, mid, payload):
    out = ubx.decode(ubx.encode_frame(cls, mid, payload))
    assert out.payload == payload
    assert (out.fields is None) == ((cls, mid, len(payload)) not in BY_KEY)


def test_decode_names_what_is_wrong():
    good = ubx.encode("ACK-ACK", clsID=6, msgID=1)
    with pytest.raises(ValueError, match="checksum"):
        ubx.decode(good[:-1] + bytes([good[-1] ^ 1]))
    with pytest.raises(ValueError, match="length field says 2"):
        ubx.decode(good[:-1])
    with pytest.raises(ValueError, match="expected b5 62"):
        ubx.decode(b"\xb5\x63" + good[2:])


def test_encode_errors_name_the_message_and_field():
    with pytest.raises(ValueError, match=r"NAV-POSLLH\.lat = 2147483648 is outside"):
        ubx.encode("NAV-POSLLH", iTOW=0, lon=0, lat=2**31, height=0, hMSL=0, hAcc=0, vAcc=0)
    with pytest.raises(ValueError, match="unknown UBX message 'NAV-PVT'"):
        ubx.encode("NAV-PVT")
    with pytest.raises(ValueError, match="msg_class = 256"):
        ubx.encode_frame(256, 0)


def test_parser_bound_on_length_is_1024_and_configurable():
    assert ubx.UbxParser().max_payload == ubx.MAX_PAYLOAD == 1024
    big = ubx.encode_frame(0x0B, 0x31, bytes(1025))
    p = ubx.UbxParser()
    assert p.feed(big) == [] and p.stats["length_errors"] == 1
    assert len(ubx.UbxParser(max_payload=2048).feed(big)) == 1


def test_ftow_outside_its_nominal_range_is_delivered_not_dropped():
    # protocol.md section 4: fTOW's -500000..500000 ns is nominal; a receiver's frame that
    # passes its checksum is passed on whole (the gondola does not use fTOW).
    for name, extra in (("NAV-TIMEGPS", dict(week=1530, leapS=15, valid=7, tAcc=50)),
                        ("NAV-SOL", dict(week=1530, gpsFix=3, flags=13, ecefX=1, ecefY=2, ecefZ=3,
                                         pAcc=4, ecefVX=0, ecefVY=0, ecefVZ=0, sAcc=5, pDOP=180,
                                         numSV=8))):
        frame = ubx.encode(name, iTOW=1000, fTOW=600_000, **extra)
        p = ubx.UbxParser()
        (out,) = p.feed(frame)
        assert (out.name, out.fields["fTOW"]) == (name, 600_000)
        assert p.stats["frames"] == 1
