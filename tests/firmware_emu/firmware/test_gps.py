"""U2RX: UBX parsed byte by byte; one GPS packet per complete receiver epoch, whatever the order
of its three NAV messages; corrupt frames counted; the fix drives the status bit and the LED."""
import pytest

from firmware_emu import board
from protocol import ubx
from protocol.link import STATUS_GPS_FIX

from .rig import FCY, Rig, ms, ubx_epoch


def gps_packets(rig):
    pk, stats = rig.downlink()
    assert stats["checksum_errors"] == stats["stop_errors"] == stats["length_errors"] == 0
    return [p.fields for _, p in pk if p.name == "GPS"]


def test_each_epoch_becomes_one_gps_packet_with_its_fields():
    rig = Rig().power_on()
    rig.feed_gps_epochs(0.05, 0.25, 8, make=lambda k: ubx_epoch(1000 + 250 * k, lat=-339328000 + k,
                                                               vel=(40000, -40000, 7)))
    rig.run_for(2.2)
    got = gps_packets(rig)
    assert [g["itow_ms"] for g in got] == [1000 + 250 * k for k in range(8)]
    g = got[3]
    assert (g["lat_1e7deg"], g["lon_1e7deg"], g["hmsl_mm"], g["hacc_mm"]) == (-339328000 + 3, 188644000, 100_000, 4000)
    assert (g["vel_n_cms"], g["vel_e_cms"], g["vel_d_cms"]) == (32767, -32768, 7)   # saturated to I2
    assert (g["fix_type"], g["num_sv"]) == (3, 7)
    assert rig.fw.gps.good == 24 and rig.fw.gps.bad == 0


@pytest.mark.parametrize("order", [("NAV-SOL", "NAV-VELNED", "NAV-POSLLH"),
                                   ("NAV-VELNED", "NAV-POSLLH", "NAV-SOL")])
def test_any_message_order_completes_the_epoch_once(order):
    rig = Rig().power_on()
    rig.feed_gps_epochs(0.05, 0.25, 4, make=lambda k: ubx_epoch(5000 + 250 * k, order=order))
    rig.run_for(1.2)
    assert [g["itow_ms"] for g in gps_packets(rig)] == [5000, 5250, 5500, 5750]


def test_a_gps_packet_leaves_soon_after_the_epoch_s_last_byte():
    rig = Rig().power_on()
    rig.run_for(0.03)
    t = rig.mcu.now + ms(5)
    end = rig.send_gps_bytes(ubx_epoch(777), t)
    rig.run_until(end + ms(10))
    pk, _ = rig.downlink()
    starts = [c for c, p in pk if p.name == "GPS"]
    # the U2RX ISR builds and queues it at once; the radio may still be busy with an IMU packet
    # (3.2 ms): stated bound 4 ms
    assert len(starts) == 1 and 0 < starts[0] - end <= ms(4)


def test_corrupt_ubx_frames_are_counted_and_their_epoch_not_sent():
    rig = Rig().power_on()
    rig.run_for(0.03)                             # UART2 is enabled (frames announced earlier are lost)
    bad = bytearray(ubx_epoch(2000))
    bad[20] ^= 0x10                               # inside NAV-POSLLH's payload
    t = rig.mcu.now + ms(5)
    end = rig.send_gps_bytes(bytes(bad), t)
    end = rig.send_gps_bytes(ubx_epoch(2250), end + ms(100))
    rig.run_until(end + ms(25))                   # an IMU packet built after the last frame
    assert [g["itow_ms"] for g in gps_packets(rig)] == [2250]
    assert rig.fw.gps.bad == 1 and rig.fw.gps.good == 5
    f = rig.imu()[-1][1]
    assert (f["gps_good"], f["gps_bad"]) == (5, 1)


def test_fix_sets_the_status_bit_and_the_led():
    rig = Rig().power_on()
    leds = []
    rig.mcu.gpio.watch(board.LED_GPS_FIX, lambda level, cycle: leds.append((cycle, level)))
    rig.feed_gps_epochs(0.05, 0.25, 3, make=lambda k: ubx_epoch(100 * k, fix=0, fix_ok=False))
    rig.feed_gps_epochs(0.8, 0.25, 3, make=lambda k: ubx_epoch(9000 + 100 * k, fix=3))
    rig.run_for(0.75)
    assert not rig.fw.gps.fix_ok and rig.mcu.gpio.level(board.LED_GPS_FIX) == 0
    assert all(not f["status"] & STATUS_GPS_FIX for _, f in rig.imu())
    rig.run_for(0.7)
    assert rig.fw.gps.fix_ok and rig.mcu.gpio.level(board.LED_GPS_FIX) == 1
    assert rig.imu()[-1][1]["status"] & STATUS_GPS_FIX
    assert leds and leds[0][1] == 1 and leds[0][0] > round(0.8 * FCY)
    no_fix = [g for g in gps_packets(rig) if g["itow_ms"] < 9000]
    assert no_fix and all(g["fix_type"] == 0 for g in no_fix)


def test_unknown_but_valid_ubx_frames_are_good_and_ignored():
    rig = Rig().power_on()
    rig.run_for(0.03)
    t = rig.mcu.now + ms(5)
    end = rig.send_gps_bytes(ubx.encode_frame(0x0A, 0x04, bytes(40)) + ubx_epoch(3000), t)
    rig.run_until(end + ms(10))
    assert [g["itow_ms"] for g in gps_packets(rig)] == [3000]
    assert rig.fw.gps.good == 4 and rig.fw.gps.bad == 0


@pytest.mark.parametrize("fix,is_fix", [(1, False), (2, True), (3, True), (4, True), (5, False)])
def test_gps_fix_means_gpsfixok_and_a_fix_with_a_position(fix, is_fix):
    # docs/protocol.md: gpsFix 2, 3 or 4 with gpsfixOK; 5 (time only) has no position
    rig = Rig().power_on()
    rig.feed_gps_epochs(0.05, 0.25, 2, make=lambda k: ubx_epoch(1000 + 250 * k, fix=fix))
    rig.run_for(0.6)
    assert rig.fw.gps.fix_ok == is_fix
    assert bool(rig.imu()[-1][1]["status"] & STATUS_GPS_FIX) == is_fix
