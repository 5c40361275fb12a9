"""The optimised UbxParser against the frozen pre-speed-up parser (tests/protocol/ubx_reference.py).

Both parsers get the same stream in the same chunks; after every ``feed()`` and ``finish()`` they
must return equal frames (type, every element, the fields' key order) and equal ``stats`` (every
counter, key order included, since stats reach JSON files) and ``last_error``. The streams are
built to hit every decision the scan makes: valid frames of every message and of unknown
class/id/length, garbage biased towards sync bytes and headers, bit flips, truncations, length
fields that lie (with a checksum that matches the lie or not), frames inside other frames'
payloads, lengths at and around the 1024-byte bound; chunks of any size, one byte included,
as bytes, bytearray or memoryview; ``finish()`` in mid-stream, then more bytes.
"""
from __future__ import annotations

import random

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from protocol import ubx
from protocol.fletcher import fletcher8
from protocol.ubx_messages import UBX_MESSAGES

from .strategies import fields_strategy
from .ubx_reference import MAX_PAYLOAD as REFERENCE_MAX_PAYLOAD
from .ubx_reference import ReferenceUbxParser

KNOWN_IDS = sorted({(m.msg_class, m.msg_id) for m in UBX_MESSAGES})

known_frames = st.sampled_from(UBX_MESSAGES).flatmap(
    lambda m: fields_strategy(m.layout).map(lambda f, m=m: ubx.encode(m.name, f)))
class_id = st.sampled_from(KNOWN_IDS) | st.tuples(st.integers(0, 255), st.integers(0, 255))
# high bytes make the Fletcher sums large (where a wrong fast checksum would show)
any_frames = st.builds(lambda ci, p: ubx.encode_frame(ci[0], ci[1], p), class_id,
                       st.binary(max_size=120) | st.lists(st.integers(0xC0, 0xFF), max_size=120).map(bytes))
# payloads at the bound: 1023 and 1024 bytes frame; 1025 is a length error (and its insides scanned)
bound_frames = st.builds(lambda n, fill: ubx.encode_frame(0x0B, 0x31, bytes([fill]) * n),
                         st.sampled_from([1023, 1024, 1025, 1100]), st.sampled_from([0x00, 0xB5, 0x62]))
frames = known_frames | any_frames

headerish = st.sampled_from([b"\xb5", b"\xb5\x62", b"\xb5\x62\x01\x02\x1c\x00", b"\xb5\x62\x01\x06",
                             b"\xb5\x62\x06\x01\x03\x00", b"\xb5\x62\x00\x00\x00\x04",
                             b"\xb5\x62\x01\x02\xff\xff", b"\x62", b"\xb5\xb5\x62"])
garbage = st.binary(max_size=40) | st.lists(headerish | st.binary(min_size=1, max_size=3),
                                            max_size=8).map(b"".join)


@st.composite
def bit_flipped(draw):
    whole = bytearray(draw(frames))
    for bit in draw(st.sets(st.integers(0, len(whole) * 8 - 1), min_size=1, max_size=4)):
        whole[bit // 8] ^= 1 << (bit % 8)
    return bytes(whole)


@st.composite
def truncated(draw):
    whole = draw(frames)
    return whole[:draw(st.integers(1, len(whole) - 1))]


@st.composite
def length_lie(draw):
    """A frame whose length field is not its payload's length; the checksum covers the lie
    (a sender's bug) or the truth (a corrupted length), or is random."""
    whole = draw(frames)
    n = len(whole) - 8
    lie = draw(st.integers(0, 0xFFFF) | st.integers(max(0, n - 4), n + 4) | st.sampled_from(
        [1023, 1024, 1025, 0]))
    body = bytearray(whole[2:-2])
    body[2:4] = lie.to_bytes(2, "little")
    check = draw(st.sampled_from(["lie", "truth", "random"]))
    ck = (bytes(fletcher8(bytes(body))) if check == "lie" else whole[-2:] if check == "truth"
          else draw(st.binary(min_size=2, max_size=2)))
    return ubx.SYNC + bytes(body) + ck


@st.composite
def nested(draw):
    """Sync bytes inside a payload: a whole or partial frame carried in another frame."""
    inner = draw(frames | truncated() | headerish)
    payload = draw(st.binary(max_size=6)) + inner + draw(st.binary(max_size=6))
    outer = ubx.encode_frame(*draw(class_id), payload)
    return draw(st.sampled_from([outer, outer[:-1] + bytes([outer[-1] ^ 0x01]), outer[:-3]]))


segments = st.lists(frames | garbage | bit_flipped() | truncated() | length_lie() | nested()
                    | bound_frames, max_size=16)
chunkings = st.lists(st.integers(1, 64) | st.just(1) | st.integers(65, 2000), min_size=1, max_size=8)
MAX_PAYLOADS = st.sampled_from([ubx.MAX_PAYLOAD, ubx.MAX_PAYLOAD, 0, 2, 28, 51, 52, 1023, 0xFFFF])


def assert_same(new_out, ref_out, new, ref) -> None:
    assert new_out == ref_out
    for a, b in zip(new_out, ref_out):
        assert type(a) is type(b) is ubx.UbxFrame
        assert type(a.payload) is type(a.raw) is bytes
        assert (None if a.fields is None else list(a.fields.items())) == \
               (None if b.fields is None else list(b.fields.items()))
    assert list(new.stats.items()) == list(ref.stats.items())
    assert new.last_error == ref.last_error


def run_both(stream: bytes, sizes: list[int], max_payload: int = ubx.MAX_PAYLOAD,
             kinds=(bytes,), finish_at: int | None = None) -> tuple[int, dict]:
    """Feed both parsers; compare after every call. Returns (frames, final stats)."""
    new, ref = ubx.UbxParser(max_payload), ReferenceUbxParser(max_payload)
    i = k = frames_out = 0
    while i < len(stream):
        chunk = stream[i:i + sizes[k % len(sizes)]]
        data = kinds[k % len(kinds)](chunk)
        got, want = new.feed(data), ref.feed(data)
        assert_same(got, want, new, ref)
        frames_out += len(got)
        i += len(chunk)
        k += 1
        if finish_at is not None and i >= finish_at:
            finish_at = None
            got, want = new.finish(), ref.finish()
            assert_same(got, want, new, ref)
            frames_out += len(got)
    got, want = new.finish(), ref.finish()
    assert_same(got, want, new, ref)
    return frames_out + len(got), new.stats


def test_the_reference_keeps_the_same_length_bound():
    assert ubx.MAX_PAYLOAD == REFERENCE_MAX_PAYLOAD == 1024
    assert ubx.UbxParser().max_payload == ReferenceUbxParser().max_payload == 1024


@settings(suppress_health_check=[HealthCheck.too_slow, HealthCheck.large_base_example,
                                 HealthCheck.data_too_large])
@given(segments, chunkings, MAX_PAYLOADS,
       st.lists(st.sampled_from([bytes, bytearray, memoryview]), min_size=1, max_size=3),
       st.none() | st.integers(0, 3000))
def test_same_frames_stats_and_errors_as_the_reference_for_any_stream_and_chunking(
        parts, sizes, max_payload, kinds, finish_at):
    run_both(b"".join(parts), sizes, max_payload, tuple(kinds), finish_at)


@settings(suppress_health_check=[HealthCheck.too_slow, HealthCheck.large_base_example,
                                 HealthCheck.data_too_large])
@given(segments)
def test_same_as_the_reference_byte_by_byte_as_the_uart_isr_feeds(parts):
    run_both(b"".join(parts), [1])


def _fuzzed_stream(seed: int, size: int) -> bytes:
    """A long seeded stream: NAV epochs damaged at random (flips, cuts, length lies, noise,
    inserted syncs), so that a long run meets states a short hypothesis example may not."""
    rng = random.Random(seed)
    good = [ubx.encode("NAV-POSLLH", iTOW=1, lon=2, lat=3, height=4, hMSL=5, hAcc=6, vAcc=7),
            ubx.encode("NAV-TIMEGPS", iTOW=1, fTOW=-2, week=3, leapS=15, valid=7, tAcc=50),
            ubx.encode("NAV-VELNED", iTOW=1, velN=-2, velE=3, velD=-4, speed=5, gSpeed=4, heading=7,
                       sAcc=8, cAcc=9),
            ubx.encode("ACK-ACK", clsID=6, msgID=1), ubx.encode_frame(0x01, 0x02, bytes(27)),
            ubx.encode_frame(0x0B, 0x31, bytes(range(256)) + bytes(44))]
    out = bytearray()
    while len(out) < size:
        f = bytearray(rng.choice(good))
        action = rng.random()
        if action < 0.15:
            for _ in range(rng.randint(1, 3)):
                f[rng.randrange(len(f))] ^= 1 << rng.randrange(8)
        elif action < 0.25:
            f = f[:rng.randrange(1, len(f))]
        elif action < 0.32:
            f[4:6] = rng.choice([rng.randrange(0x10000), len(f) - 7, 1024, 1025]).to_bytes(2, "little")
        elif action < 0.40:
            f[rng.randrange(len(f)):0] = rng.choice([b"\xb5", b"\xb5\x62", b"\xb5\x62\x01\x02"])
        out += f
        if rng.random() < 0.2:
            out += bytes(rng.choice([0xB5, 0x62, 0x00, rng.randrange(256)])
                         for _ in range(rng.randrange(12)))
    return bytes(out)


def test_same_as_the_reference_on_a_long_fuzzed_stream_in_random_chunks_and_byte_by_byte():
    stream = _fuzzed_stream(seed=10, size=120_000)
    rng = random.Random(5)
    n, stats = run_both(stream, [rng.choice([1, 1, 2, 3, 7, 64, 500, 4096]) for _ in range(997)])
    # the stream really exercises every path (tolerance: any nonzero count)
    assert n > 500 and stats["bytes_skipped"] > 10_000
    assert all(stats[k] > 0 for k in ("checksum_errors", "length_errors", "undecoded"))
    n1, stats1 = run_both(stream[:30_000], [1])
    assert n1 > 100 and stats1["checksum_errors"] > 0
