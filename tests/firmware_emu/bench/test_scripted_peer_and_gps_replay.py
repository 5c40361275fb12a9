"""The scripted peer's timing and packets; the UBX replay's epochs."""
import pytest

from firmware_emu.bench.ends.hil_gps import UbxReplay, ubx_epochs
from firmware_emu.bench.ends.peers.scripted import ScriptedPeer, script_from_scenario
from firmware_emu.bench.kernel.scenario import scenario_from_dict
from firmware_emu.mcu import Wire
from firmware_emu.mcu.scheduler import Scheduler
from protocol import link, ubx

FCY = 7_372_800


def _peer(*entries):
    return ScriptedPeer(script_from_scenario(scenario_from_dict({"script": list(entries)})))


def _run(peer, until_s, slice_s=0.01):
    """Tick the peer every slice; return [(t_s, packet)] of what it sent."""
    parser = link.LinkParser("up")
    out = []
    for k in range(round(until_s / slice_s) + 1):
        t = k * slice_s
        for p in parser.feed(peer.tick(t)):
            out.append((round(t, 9), p))
    return out, parser


def test_motors_repeat_at_10_hz_with_counting_seq_until_replaced():
    peer = _peer({"at_s": 0.5, "command": "MOTORS", "fields": {"motor1_permille": 300, "motor2_permille": -200}},
                 {"at_s": 1.0, "command": "MOTORS", "fields": {"motor1_permille": 0, "motor2_permille": 0}})
    sent, parser = _run(peer, 1.5)
    first = [(t, p.fields["motor1_permille"]) for t, p in sent if t < 1.0]
    assert [t for t, _ in first] == pytest.approx([0.5, 0.6, 0.7, 0.8, 0.9], abs=1e-9)
    assert all(v == 300 for _, v in first)
    assert [p.fields["seq"] for _, p in sent] == list(range(len(sent)))
    assert sent[5][0] == 1.0 and sent[5][1].fields["motor1_permille"] == 0
    assert parser.stats["checksum_errors"] == 0


def test_until_and_silence_stop_repetition():
    peer = _peer({"at_s": 0.0, "command": "HEARTBEAT", "repeat_hz": 2, "until_s": 1.6},
                 {"at_s": 0.0, "command": "MOTORS", "fields": {"motor1_permille": 1, "motor2_permille": 1}},
                 {"at_s": 0.35, "command": "SILENCE"})
    sent, _ = _run(peer, 3.0)
    hb = [t for t, p in sent if p.name == "HEARTBEAT"]
    mo = [t for t, p in sent if p.name == "MOTORS"]
    assert mo == pytest.approx([0.0, 0.1, 0.2, 0.3], abs=1e-9)
    assert hb == pytest.approx([0.0], abs=1e-9), "SILENCE stops every repetition"
    peer = _peer({"at_s": 0.0, "command": "HEARTBEAT", "repeat_hz": 2, "until_s": 1.6})
    sent, _ = _run(peer, 3.0)
    assert [t for t, _ in sent] == pytest.approx([0.0, 0.5, 1.0, 1.5], abs=1e-9)


def test_one_shot_commands_get_their_magic_and_heartbeat_its_clock():
    peer = _peer({"at_s": 0.2, "command": "RESET_PIC"}, {"at_s": 0.3, "command": "RESET_COMPASS"},
                 {"at_s": 0.4, "command": "HEARTBEAT", "repeat_hz": 0})
    sent, _ = _run(peer, 1.0)
    assert [(t, p.name) for t, p in sent] == [(0.2, "RESET_PIC"), (0.3, "RESET_COMPASS"), (0.4, "HEARTBEAT")]
    assert sent[0][1].fields["magic"] == link.RESET_PIC_MAGIC
    assert sent[1][1].fields["magic"] == link.RESET_COMPASS_MAGIC
    assert sent[2][1].fields["gs_time_ms"] == 400


def test_raw_bytes_are_sent_as_given():
    good = link.encode("MOTORS", motor1_permille=5, motor2_permille=5, seq=0)
    bad = good[:-2] + bytes([good[-2] ^ 0xFF]) + good[-1:]
    peer = _peer({"at_s": 0.1, "command": "RAW", "fields": {"hex": bad.hex(" ")}})
    sent, parser = _run(peer, 0.2)
    assert sent == [] and parser.stats["checksum_errors"] == 1


def test_the_peer_counts_what_comes_down():
    peer = _peer()
    imu = link.encode("IMU", seq=1, status=0, tick=2, accel_x_raw=1, accel_y_raw=2, gyro_raw=3,
                      gyro_temp_raw=4, vane_raw=5, compass_tenths_deg=6, anemo_period_ticks=7,
                      motor1_permille=0, motor2_permille=0, cmd_good=8, cmd_bad=9, gps_good=10,
                      gps_bad=11, reset_cause=1, uart_overruns=0)
    peer.feed_radio(imu[:10], 0.01)
    peer.feed_radio(imu[10:] + b"\xa5\x49garbage", 0.02)
    assert peer.imu_packets == 1 and peer.last_imu["cmd_bad"] == 9
    assert peer.link_stats()["radio"]["frames"] == 1


def _nav(itow):
    return ubx.encode("NAV-POSLLH", iTOW=itow, lon=0, lat=0, height=0, hMSL=0, hAcc=0, vAcc=0)


def test_a_ubx_log_is_cut_into_epochs_by_itow_with_other_frames_riding_along():
    ack = ubx.encode_frame(0x05, 0x01, b"\x06\x01")
    data = b"\x00\x01" + _nav(1000) + _nav(1000) + ack + _nav(1250) + b"tail"
    epochs = ubx_epochs(data)
    assert [e[0] for e in epochs] == [1000, 1250]
    assert epochs[0][1] == b"\x00\x01" + _nav(1000) + _nav(1000) + ack
    assert epochs[1][1] == _nav(1250) + b"tail"
    assert b"".join(e[1] for e in epochs) == data, "every byte of the log is replayed"


def test_replay_sends_each_epoch_at_its_itow_offset_at_57600(tmp_path):
    f = tmp_path / "log.ubx"
    f.write_bytes(_nav(5000) + _nav(5250) + _nav(5500))
    sched = Scheduler(FCY)
    w = Wire("gps", FCY)
    starts = []
    w.connect(lambda fr: starts.append((fr.start_cycle, fr.baud)))
    r = UbxReplay(str(f), sched, w, FCY, start_s=0.1)
    r.start()
    sched.run_until(FCY)
    n = len(_nav(0))
    assert len(starts) == 3 * n
    assert {b for _, b in starts} == {57600}
    assert [starts[i * n][0] for i in range(3)] == [round(t * FCY) for t in (0.1, 0.35, 0.6)]
    assert starts[1][0] - starts[0][0] == 1280, "back to back within an epoch"
    assert r.stats()["epochs_sent"] == 3


def test_a_serial_receiver_is_bound_to_the_gps_lines_through_pyserial():
    """--gps PORT with pyserial's loop:// port: what the 'receiver' sends enters the gps line at
    the service's cycle at 57600; what UART2 TX sends reaches the port."""
    from firmware_emu.bench.ends.hil_gps import SerialGps
    rx, tx = Wire("gps", FCY), Wire("gps-tx", FCY)
    starts = []
    rx.connect(lambda f: starts.append((f.start_cycle, f.byte, f.baud)))
    g = SerialGps("loop://", rx, tx, FCY)
    try:
        nav = _nav(1000)
        g.port.write(nav)                      # loop:// hands it straight back: the receiver's output
        g.service(5000)
        assert bytes(b for _, b, _ in starts) == nav
        assert starts[0][0] == 5000 and starts[1][0] == 5000 + 1280 and starts[0][2] == 57600
        tx.send_bytes(10_000, b"\xb5\x62\x06\x01", 57600)  # the firmware's CFG bytes on UART2 TX
        g.service(10_000 + 4 * 1280)
        assert g.port.read(4) == b"\xb5\x62\x06\x01"
        assert g.stats() == {"kind": "serial", "port": "loop://", "bytes_in": len(nav), "bytes_out": 4}
    finally:
        g.close()


def test_an_unopenable_gps_port_is_a_clear_error():
    from firmware_emu.bench.ends.hil_gps import SerialGps
    with pytest.raises(ValueError, match="--gps /dev/ttyNOPE: cannot open the port"):
        SerialGps("/dev/ttyNOPE", Wire("gps", FCY), Wire("gps-tx", FCY), FCY)
