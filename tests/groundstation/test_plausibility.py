"""The plausibility checks on accepted packets (groundstation/plausibility.py).

Each check is shown to reject what no gondola could send after the reference packet and to let
through what one can (a wrap, a reset, packets lost on the way, a genuine step seen twice).
The damaged packets are made the way Fletcher-8 lets them through: bit 7 of two bytes an even
distance apart flipped, so the checksum still holds and protocol's parser accepts them.
"""
import pytest

from protocol import link
from protocol.link import LinkParser

from groundstation.config import ConfigError, GroundStationConfig
from groundstation.plausibility import GpsTrack, ImuTrack, PlausibilityLimits, TrackTrack

from tests.groundstation.corerig import Rig
from tests.groundstation.fakes import IMU_DEFAULTS, gps_packet, imu_packet, track_packet

LIMITS = PlausibilityLimits()


def _imu(n, **fields):
    return {**IMU_DEFAULTS, "seq": n & 0xFF, "tick": (n + 1) & 0xFFFF, **fields}


def _track(*packets):
    """ImuTrack fed (fields, t_us) in order; the verdicts."""
    t = ImuTrack(LIMITS)
    return [t.check(f, t_us) for f, t_us in packets]


def test_the_next_packet_and_packets_lost_on_the_way_are_plausible():
    assert _track((_imu(10), 220_000), (_imu(11), 240_000), (_imu(15), 320_000)) == [None] * 3


def test_the_tick_and_seq_wrap_at_their_widths():
    # tick 65535 -> 0 and seq 255 -> 0 in the same step
    n = 65535 + 256 * 3
    a = _imu(n, tick=65535, seq=n & 0xFF)
    b = _imu(n + 1, tick=0, seq=(n + 1) & 0xFF)
    assert _track((a, 1_000_000), (b, 1_020_000)) == [None, None]


@pytest.mark.parametrize("fields, check", [
    ({"tick": 5}, "tick backwards"),                     # the case: tick goes back
    ({"tick": 11 + 128}, "tick ahead"),                  # bit 7 of its low byte: +2.56 s
    ({"seq": 99}, "seq"),                                # seq jumps, tick does not
    ({"reset_cause": 4}, "reset_cause"),                 # a cause changes without a reset
    ({"gps_bad": 128}, "gps_bad"),                       # a counter's low byte's bit 7
    ({"gps_good": 40}, "gps_good"),
    ({"cmd_good": 0x8000}, "cmd_good"),                  # a high byte
    ({"uart_overruns": 128, "status": 0b10}, "uart_overrun"),   # count up, latch clear
    ({"anemo_period_ticks": 40000}, "anemo_period_ticks"),      # > 1 s of Timer3 ticks
    ({"motor1_permille": 300, "status": 0b110}, "motor_timeout"),  # stopped, yet thrust
    ({"gyro_raw": 512 + 128}, "gyro_raw"),
    ({"compass_tenths_deg": 900 + 128}, "compass"),      # 12.8 deg in one reading
    ({"status": 0b1010, "tick": 31}, "reset implausible"),  # claims a reset it cannot be
])
def test_what_cannot_follow_is_rejected_naming_the_check(fields, check):
    ref = _imu(10, compass_tenths_deg=900, gyro_raw=512)
    bad = {**_imu(11, compass_tenths_deg=900, gyro_raw=512), **fields}
    if check == "reset implausible":
        bad["seq"] = 158                                 # the rig's damaged packet: seq 158, tick 31
    assert _track((ref, 220_000), (bad, 240_000)) == [None, check]


def test_a_plausible_reset_restarts_the_counters_and_the_cause():
    t = ImuTrack(LIMITS)
    assert t.check(_imu(5000, cmd_good=900, gps_good=3000, reset_cause=1), 100_000_000) is None
    after = _imu(0, status=0b1010, cmd_good=0, gps_good=0, reset_cause=5)   # RESET_PIC
    assert t.check(after, 100_400_000) is None and t.resets == 1 and t.last_verdict == "reset"


def test_a_genuine_step_is_taken_on_its_second_packet():
    # the gyro really jumps (a bias step): the first packet after it is rejected, the second
    # agrees with the first and becomes the new reference (a resync)
    t = ImuTrack(LIMITS)
    assert t.check(_imu(1, gyro_raw=512), 40_000) is None
    assert t.check(_imu(2, gyro_raw=700), 60_000) == "gyro_raw"
    assert t.check(_imu(3, gyro_raw=701), 80_000) is None
    assert t.resyncs == 1 and t.last_verdict == "resync"


def test_a_damaged_packet_that_fletcher_passes_is_rejected_by_the_core():
    # two bit-7 flips an even distance apart keep both Fletcher sums: the tick's high byte and
    # cmd_good's high byte (offsets 3 and 23 of the payload)
    good = [imu_packet(n=k, compass_tenths_deg=900) for k in range(20)]
    bad = bytearray(good[10])
    bad[2 + 3] ^= 0x80
    bad[2 + 23] ^= 0x80
    parsed = LinkParser("down").feed(bytes(bad))
    assert len(parsed) == 1                              # protocol accepts it
    rig = Rig()
    for k, data in enumerate(good[:10] + [bytes(bad)] + good[11:]):
        rig.radio(data, 0.02 * (k + 1))
    c = rig.gs.snapshot().radio_counters
    assert c.checksum_errors == 0 and c.implausible == 1 and c.implausible_checks == {"tick backwards": 1}
    assert c.good == 20 and c.per_message == {"IMU": 20}   # the parser's count: all accepted
    assert c.sequence_gaps == 1 and c.missed_packets == 1  # the rejected one is missing


def test_the_gps_position_may_not_jump_beyond_the_ground_speed_limit():
    t = GpsTrack(LIMITS)
    base = dict(link.GPS.layout.decode(gps_packet(itow_ms=1000)[2:-3]))
    assert t.check(base, 1_000_000) is None
    # 0.25 s later: 20 m/s x 0.25 s + 3 x 4 m = 17 m allowed; 1e-7 deg of latitude = 1.1 cm
    near = {**base, "itow_ms": 1250, "lat_1e7deg": base["lat_1e7deg"] + 1000}    # 11 m
    assert t.check(near, 1_250_000) is None
    far = {**near, "itow_ms": 1500, "lat_1e7deg": near["lat_1e7deg"] + 3000}     # 33 m
    assert t.check(far, 1_500_000) == "position jump"
    assert t.check({**near, "itow_ms": 1500, "vel_n_cms": 2500}, 1_500_000) == "velocity"
    assert t.check({**near, "itow_ms": 1500, "hmsl_mm": -2147483648}, 1_500_000) == "hmsl_mm"


def test_the_gps_time_of_week_wraps_and_may_not_go_back():
    t = GpsTrack(LIMITS)
    base = dict(link.GPS.layout.decode(gps_packet(itow_ms=604_799_750, fix_type=0)[2:-3]))
    assert t.check(base, 0) is None
    assert t.check({**base, "itow_ms": 0}, 250_000) is None          # the week wraps
    assert t.check({**base, "itow_ms": 604_799_000}, 500_000) == "itow backwards"


def test_the_camera_frame_and_clock_move_forward():
    t = TrackTrack(LIMITS)
    f = lambda n, **kw: {"time_ms": 20 * n, "frame": n & 0xFFFF, "x_px": 500, "y_px": 500,  # noqa: E731
                          "vx_px_s": 0, "vy_px_s": 0, "valid": 1, **kw}
    assert t.check(f(65535), 0) is None
    assert t.check(f(65536), 20_000) is None                          # frame wraps at 2^16
    assert t.check(f(65537, frame=0), 40_000) == "frame"              # repeated
    assert t.check(f(65537, time_ms=20 * 65537 + 5000), 40_000) == "time_ms ahead"


def test_checks_can_be_switched_off_and_their_limits_are_checked():
    rig = Rig(plausibility={"enabled": False})
    rig.radio(imu_packet(n=10), 0.02)
    rig.radio(imu_packet(n=2), 0.04)                                  # tick back: not checked
    assert rig.gs.snapshot().radio_counters.implausible == 0
    with pytest.raises(ConfigError, match=r"groundstation.plausibility.max_ground_speed_mps: "
                                          r"expected a positive number"):
        GroundStationConfig.from_mapping({"plausibility": {"max_ground_speed_mps": 0}})
    with pytest.raises(ConfigError, match=r"plausibility.speed: unknown key"):
        GroundStationConfig.from_mapping({"plausibility": {"speed": 1}})
