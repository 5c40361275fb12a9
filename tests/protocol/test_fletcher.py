"""Fletcher-8 as UBX computes it: the published vector, the textbook loop, and incremental use."""
import pytest
from hypothesis import given
from hypothesis import strategies as st

from protocol.fletcher import Fletcher8, fletcher8, fletcher8_u2


def textbook(data: bytes) -> tuple[int, int]:
    # u-blox protocol spec, "UBX Checksum": the byte loop the receiver runs.
    a = b = 0
    for x in data:
        a = (a + x) & 0xFF
        b = (b + a) & 0xFF
    return a, b


def test_ubx_cfg_msg_vector_gives_fb_11():
    # REFERENCE.md sec 4: CFG-MSG class, id, length, payload -> CK_A CK_B.
    assert fletcher8(bytes.fromhex("06 01 03 00 F0 01 00")) == (0xFB, 0x11)


def test_empty_input_gives_zero_sums():
    assert fletcher8(b"") == (0, 0)


@given(st.binary(max_size=2000))
def test_matches_the_textbook_byte_loop(data):
    assert fletcher8(data) == textbook(data)


@pytest.mark.parametrize("fill", [0xFF, 0xFE, 0xF0, 0x0F, 0x80, 0x01])
def test_matches_the_textbook_loop_at_every_length_when_the_sums_are_largest(fill):
    # fletcher.py takes Adler-32's sums (mod 65521) as exact up to 22 bytes and corrects them up
    # to 90 (then 90-byte pieces): 0xFF bytes make the sums as large as they get, so a bound
    # one byte too long fails here. Random bytes (the test below) average half that.
    for n in range(400):
        data = bytes([fill]) * n
        assert fletcher8(data) == textbook(data), n
        assert fletcher8_u2(data) == textbook(data)[0] | textbook(data)[1] << 8, n


@given(st.lists(st.integers(0xC0, 0xFF), max_size=400).map(bytes))
def test_matches_the_textbook_loop_on_high_bytes(data):
    assert fletcher8(data) == textbook(data)


@given(st.binary(max_size=300), st.binary(max_size=300), st.binary(max_size=300))
def test_incremental_equals_one_shot(a, b, c):
    assert fletcher8(b + c, fletcher8(a)) == fletcher8(a + b + c)
    assert Fletcher8(a).update(b).update(c).digest() == bytes(fletcher8(a + b + c))


@given(st.binary(max_size=64))
def test_accepts_bytearray_and_memoryview(data):
    assert fletcher8(bytearray(data)) == fletcher8(memoryview(data)) == fletcher8(data)
