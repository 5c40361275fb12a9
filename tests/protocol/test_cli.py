"""``python -m protocol decode``: JSON lines per frame and a final stats object; clear errors."""
import io
import json
import subprocess
import sys

from protocol import camera, cli, link, log, plantlink, ubx

IMU = dict(seq=1, status=0b1011, tick=50, accel_x_raw=512, accel_y_raw=513, gyro_raw=511,
           gyro_temp_raw=520, vane_raw=100, compass_tenths_deg=900, anemo_period_ticks=19584,
           motor1_permille=300, motor2_permille=-300, cmd_good=10, cmd_bad=1, gps_good=5,
           gps_bad=0, reset_cause=1, uart_overruns=0)


def run_cli(*args, stdin=b""):
    return subprocess.run([sys.executable, "-m", "protocol", *args], input=stdin,
                          capture_output=True, timeout=60)


def lines(stdout: bytes):
    return [json.loads(x) for x in stdout.decode().splitlines()]


def test_missing_file_is_a_one_line_error_with_exit_code_2(tmp_path):
    r = run_cli("decode", "ubx", str(tmp_path / "nope.ubx"))
    assert r.returncode == 2 and r.stdout == b""
    err = r.stderr.decode()
    assert err.count("\n") == 1 and "nope.ubx" in err and "No such file" in err


def test_unknown_kind_is_a_usage_error_with_exit_code_2():
    r = run_cli("decode", "nmea", "-")
    assert r.returncode == 2 and b"invalid choice" in r.stderr


def test_link_capture_from_stdin_prints_frames_then_stats():
    capture = b"\x00junk" + link.encode("IMU", IMU) + link.encode("MOTORS", motor1_permille=1,
                                                                  motor2_permille=2, seq=3)
    r = run_cli("decode", "link", "-", stdin=capture)
    assert r.returncode == 0, r.stderr
    out = lines(r.stdout)
    assert [o.get("name") for o in out[:-1]] == ["IMU", "MOTORS"]
    assert out[0]["offset"] == 5 and out[0]["fields"] == IMU
    assert out[0]["bits"] == {"status": ["gps_fix", "compass_ok", "just_reset"]}
    assert out[-1]["stats"]["frames"] == 2 and out[-1]["stats"]["bytes_skipped"] == 5


def test_ubx_file_decodes_known_and_unknown_messages(tmp_path):
    path = tmp_path / "gps.ubx"
    path.write_bytes(ubx.encode("ACK-NAK", clsID=6, msgID=0) + ubx.encode_frame(0x0A, 0x04, b"v1"))
    out = lines(run_cli("decode", "ubx", str(path)).stdout)
    assert out[0]["name"] == "ACK-NAK" and out[0]["fields"] == {"clsID": 6, "msgID": 0}
    assert out[1]["name"] == "UBX-0A-04" and out[1]["fields"] is None and out[1]["payload"] == "7631"
    assert out[2]["stats"]["undecoded"] == 1


def test_log_decode_shows_raw_streams_control_fields_and_notes():
    buf = io.BytesIO()
    w = log.LogWriter(buf)
    w.write("camera", 10, b"\xa5\x54")
    w.note(20, "hello")
    w.control(30, t_s=1.0, heading_ref_deg=0.0, heading_deg=float("nan"), heading_error_deg=0.0,
              u1_nm=0.0, pos_ref_x_m=0.0, pos_ref_y_m=0.0, pos_x_m=0.0, pos_y_m=0.0,
              pos_error_m=0.0, u2_n=0.0, motor1_percent=0.0, motor2_percent=0.0, flags=1)
    out = list(cli.decode_stream("log", io.BytesIO(buf.getvalue())))
    assert out[0] == {"offset": 8, "stream": "camera", "stream_id": 3, "t_us": 10, "length": 2,
                      "data": "a554"}
    assert out[1]["text"] == "hello"
    assert out[2]["fields"]["t_s"] == 1.0
    assert json.loads(json.dumps(cli._clean(out[2])))["fields"]["heading_deg"] is None  # NaN -> null
    assert out[3]["stats"]["header"] == "ok"


def test_camera_and_plant_kinds():
    track = camera.encode(time_ms=1, frame=2, x_px=3, y_px=4, vx_px_s=5, vy_px_s=6, valid=1)
    (t, stats) = cli.decode_stream("camera", io.BytesIO(track))
    assert t["name"] == "TRACK" and stats["stats"]["frames"] == 1
    (h, stats) = cli.decode_stream("plant", io.BytesIO(plantlink.encode_hello(1, 7)))
    assert h["fields"] == {"version": 1, "scenario_crc32": 7}


def test_log_decode_stats_name_the_gaps_where_mid_file_damage_was(tmp_path):
    buf = io.BytesIO()
    w = log.LogWriter(buf)
    for t in (10, 20, 30):
        w.note(t, f"note {t}")
    good = bytearray(buf.getvalue())
    _, second, _ = log.read_log(bytes(good))[0]
    good[second.offset + 14] ^= 0xFF              # a byte inside the second record's data
    path = tmp_path / "flight.log"
    path.write_bytes(bytes(good) + b"\xe7\x4c\x05")   # and a record cut off at the end
    r = run_cli("decode", "log", str(path))
    assert r.returncode == 0, r.stderr
    out = lines(r.stdout)
    assert [o["text"] for o in out[:-1]] == ["note 10", "note 30"]
    stats = out[-1]["stats"]
    assert stats["gaps"] == [[second.offset, second.size], [len(good), 3]]
    assert stats["tail_bytes"] == 3


def test_direction_is_refused_for_every_kind_but_link():
    for kind in ("ubx", "camera", "log", "plant"):
        r = run_cli("decode", kind, "-", "--direction", "up")
        assert r.returncode == 2 and r.stdout == b"", kind
        assert b"--direction" in r.stderr and b"link" in r.stderr, (kind, r.stderr)
    try:
        list(cli.decode_stream("camera", io.BytesIO(b""), direction="down"))
    except ValueError as exc:
        assert "direction" in str(exc) and "camera" in str(exc)
    else:
        raise AssertionError("decode_stream accepted a direction for camera")


def test_direction_selects_the_link_packets_accepted():
    capture = link.encode("IMU", IMU) + link.encode("MOTORS", motor1_permille=1, motor2_permille=2,
                                                    seq=3)
    names = {}
    for direction in ("down", "up", "both"):
        r = run_cli("decode", "link", "-", "--direction", direction, stdin=capture)
        assert r.returncode == 0, r.stderr
        names[direction] = [o.get("name") for o in lines(r.stdout)[:-1]]
    assert names == {"down": ["IMU"], "up": ["MOTORS"], "both": ["IMU", "MOTORS"]}
