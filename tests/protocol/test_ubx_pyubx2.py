"""Interoperability with pyubx2 (the reference UBX library), both ways, field by field.

Every UBX message of ours is covered: the navigation output, the CFG/ACK exchange and every poll
(pyubx2_map.MAP), except CFG-MSG-RATE, where pyubx2 1.4 and the u-blox specification disagree;
the last tests pin that disagreement so that a change in pyubx2 is noticed.
"""
from hypothesis import given
from hypothesis import strategies as st
from pyubx2 import GET, SET, UBXMessage, UBXReader

from protocol import ubx
from protocol.ubx_messages import UBX_MESSAGES

from .pyubx2_map import BITFIELDS, MAP, NOT_MAPPED, assert_same_fields, pyubx2_fields
from .strategies import fields_strategy


def test_every_message_of_ours_is_mapped_to_pyubx2_or_left_out_with_a_reason():
    assert not set(MAP) & set(NOT_MAPPED)
    assert set(MAP) | set(NOT_MAPPED) == {m.name for m in UBX_MESSAGES}


@st.composite
def mapped_message(draw):
    name = draw(st.sampled_from(sorted(MAP)))
    return name, draw(fields_strategy(ubx.message(name).layout))


@given(mapped_message())
def test_frames_we_encode_parse_in_pyubx2_with_checksum_validation(nf):
    name, fields = nf
    frame = ubx.encode(name, fields)
    parsed = UBXReader.parse(frame, msgmode=MAP[name].mode, validate=1, parsebitfield=0)
    assert parsed.identity == MAP[name].identity
    assert_same_fields(name, fields, parsed)


def _pyubx2_serialised(name: str, fields: dict) -> bytes:
    identity, mode, rename = MAP[name]
    layout = ubx.message(name).layout
    kwargs = {}
    for f in layout.fields:
        attr = rename.get(f.name, f.name)
        if f.name in BITFIELDS:
            kwargs[attr] = fields[f.name].to_bytes(f.size, "little")
        elif f.scale != 1:
            kwargs[attr] = fields[f.name] * f.scale
        else:
            kwargs[attr] = fields[f.name]
    return UBXMessage(name.split("-")[0], identity, mode, parsebitfield=0, **kwargs).serialize()


@given(mapped_message())
def test_frames_pyubx2_serialises_parse_here_to_the_same_values(nf):
    name, fields = nf
    raw = _pyubx2_serialised(name, fields)
    layout = ubx.message(name).layout
    frames = ubx.UbxParser().feed(raw)
    assert len(frames) == 1 and frames[0].name == name
    out = frames[0].fields
    for f in layout.fields:
        if f.scale == 1:
            assert out[f.name] == fields[f.name], f.name
        else:
            # pyubx2 turns the scaled float back into an integer by rounding; allow 1 LSB.
            assert abs(out[f.name] - fields[f.name]) <= 1, (f.name, out[f.name], fields[f.name])


UNSCALED = sorted(n for n in MAP if all(f.scale == 1 for f in ubx.message(n).layout.fields))


@given(st.sampled_from(UNSCALED).flatmap(
    lambda n: st.tuples(st.just(n), fields_strategy(ubx.message(n).layout))))
def test_messages_without_scaled_fields_and_every_poll_encode_byte_identically_to_pyubx2(nf):
    # No float conversion on either side, so the two encoders must agree on every byte.
    name, fields = nf
    assert ubx.encode(name, fields) == _pyubx2_serialised(name, fields)


def test_a_pyubx2_stream_parses_identically_in_one_chunk_and_byte_by_byte():
    msgs = [
        UBXMessage("NAV", "NAV-POSLLH", GET, iTOW=1000, lon=18.8644, lat=-33.9328, height=120000,
                   hMSL=100000, hAcc=4000, vAcc=6000),
        UBXMessage("CFG", "CFG-RATE", SET, measRate=250, navRate=1, timeRef=1),
        UBXMessage("ACK", "ACK-ACK", GET, clsID=6, msgID=8),
    ]
    stream = b"".join(m.serialize() for m in msgs)
    whole = ubx.UbxParser().feed(stream)
    p = ubx.UbxParser()
    single = [f for b in stream for f in p.feed(bytes([b]))]
    assert whole == single
    assert [f.name for f in whole] == ["NAV-POSLLH", "CFG-RATE", "ACK-ACK"]
    assert whole[0].fields["lat"] == -339328000 and whole[1].fields["measRate"] == 250


# -- CFG-MSG-RATE: the 3-byte CFG-MSG ----------------------------------------------------------
# The u-blox specification (ANTARIS 4 / u-blox 5, CFG-MSG "Set Message Rate"): the 3-byte form
# sets the message's rate on the port the CFG-MSG arrives on and leaves the other ports alone.
# pyubx2 1.4 has only the 8-byte layout and reads the 3 bytes into its first 3 fields, so the
# rate lands on rateDDC and the other ports read 0: wrong for a receiver on UART1 or UART2.
@given(st.integers(0, 255), st.integers(0, 255), st.integers(0, 255))
def test_pyubx2_reads_our_3_byte_cfg_msg_rate_as_cfg_msg_with_the_rate_on_ddc(cls, mid, rate):
    frame = ubx.encode("CFG-MSG-RATE", msgClass=cls, msgID=mid, rate=rate)
    ours = ubx.decode(frame)
    assert (ours.name, ours.fields) == ("CFG-MSG-RATE", {"msgClass": cls, "msgID": mid, "rate": rate})
    parsed = UBXReader.parse(frame, msgmode=SET, validate=1, parsebitfield=0)
    assert parsed.identity == "CFG-MSG"
    assert pyubx2_fields(parsed) == {"msgClass": cls, "msgID": mid, "rateDDC": rate, "rateUART1": 0,
                                     "rateUART2": 0, "rateUSB": 0, "rateSPI": 0, "reserved": 0}
