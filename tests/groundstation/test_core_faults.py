"""Bit errors on the radio never reach a controller: counters rise, controller inputs unchanged.

Two properties over hypothesis-made corruption of a 3 s, 50 Hz IMU stream with the heading
controller running (Ts 0.5 s):
- corrupted copies and garbage *added* to the stream leave every control record bit-identical
  to the clean run's, and the faulty-packet counters count them;
- packets *destroyed* by a bit flip are never used: each sample holds the compass of the latest
  intact packet before it (zero-order hold), exactly.
A single flipped bit is always caught: it changes Fletcher-8's first sum by +-2^b (mod 256, never
0), or hits the stop byte, or the signature (0x49 and 0x47 differ in three bits).
"""
import math

from hypothesis import given, settings
from hypothesis import strategies as st

from tests.groundstation.corerig import Rig
from tests.groundstation.fakes import imu_packet

N_PACKETS = 150        # 3 s at 50 Hz
PACKET_LEN = 37


def _compass(k: int) -> int:
    return (3000 + 11 * k) % 3600    # a heading that keeps moving, so every packet matters


def _packets():
    return [imu_packet(n=k, compass_tenths_deg=_compass(k)) for k in range(N_PACKETS)]


def _run(chunks_by_packet):
    """Feed chunk k at k * 20 ms + 5 ms, tick every 20 ms; return the rig."""
    rig = Rig(heading_on=True, heading_reference_deg=0.0)
    for k, chunk in enumerate(chunks_by_packet):
        t = k * 0.02 + 0.005
        rig.radio(chunk, t)
        rig.tick(t)
    rig.tick(3.0)
    return rig


CLEAN = None


def _clean_records():
    global CLEAN
    if CLEAN is None:
        rig = _run(_packets())
        CLEAN = rig.control_records(), rig.gs.snapshot().radio_counters
    return CLEAN


junk = st.one_of(
    st.tuples(st.just("flip"), st.integers(0, PACKET_LEN * 8 - 1)),
    st.tuples(st.just("truncate"), st.integers(1, PACKET_LEN - 1)),
    st.tuples(st.just("garbage"), st.binary(min_size=1, max_size=60)),
)


@settings(max_examples=60)
@given(st.dictionaries(st.integers(0, N_PACKETS - 1), junk, max_size=30))
def test_added_corruption_leaves_every_controller_input_unchanged(insertions):
    packets = _packets()
    chunks = []
    expected_faults = 0
    for k, p in enumerate(packets):
        kind = insertions.get(k)
        if kind is None:
            chunks.append(p)
            continue
        what, arg = kind
        if what == "flip":
            bad = bytearray(p)
            bad[arg // 8] ^= 1 << (arg % 8)
            bad = bytes(bad)
            expected_faults += arg // 8 != 0     # a flipped SIG0 is no candidate, just skipped
        elif what == "truncate":
            bad = p[:arg]
            expected_faults += arg >= 1          # SIG0 starts a candidate that cannot complete
        else:
            bad = arg
        chunks.append(bad + p)                   # the corruption arrives just before the packet
    rig = _run(chunks)
    clean_records, clean_counters = _clean_records()
    records = rig.control_records()
    # bit-identical controller history: NaN-aware equality of every field of every record
    assert len(records) == len(clean_records)
    for r, c in zip(records, clean_records):
        assert r.keys() == c.keys()
        for key in r:
            assert r[key] == c[key] or (math.isnan(r[key]) and math.isnan(c[key])), key
    counters = rig.gs.snapshot().radio_counters
    assert counters.good == clean_counters.good == N_PACKETS
    assert counters.faulty >= expected_faults
    assert counters.missed_packets == 0


@settings(max_examples=60)
@given(st.dictionaries(st.integers(0, N_PACKETS - 1), st.integers(0, PACKET_LEN * 8 - 1),
                       max_size=40))
def test_destroyed_packets_are_never_used_by_the_controller(flips):
    packets = _packets()
    chunks = []
    for k, p in enumerate(packets):
        if k in flips:
            bad = bytearray(p)
            bad[flips[k] // 8] ^= 1 << (flips[k] % 8)
            p = bytes(bad)
        chunks.append(p)
    rig = _run(chunks)
    counters = rig.gs.snapshot().radio_counters
    assert counters.good == N_PACKETS - len(flips)
    # faulty counts each rejected candidate: at least one per destroyed packet whose SIG0 survived
    assert counters.faulty >= sum(1 for bit in flips.values() if bit >= 8)
    intact_arrivals = [(k * 0.02 + 0.005, _compass(k) / 10.0) for k in range(N_PACKETS)
                       if k not in flips]
    for r in rig.control_records():
        before = [c for t, c in intact_arrivals if t < r["t_s"]]
        if before:      # at most 40 of 150 destroyed: never a second without an intact one
            assert r["heading_deg"] == before[-1], r["t_s"]
        else:
            assert math.isnan(r["heading_deg"])
