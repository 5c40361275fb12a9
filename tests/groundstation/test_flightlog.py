"""The flight log read back: a log cut mid-record, the CSV export matching the packets exactly,
and the plots."""
import csv
import math
import os

import pytest

from protocol.link import GPS, IMU
from protocol.camera import TRACK
from protocol.log import read_log

from groundstation.calibration import Calibration
from groundstation.cli.main import main
from groundstation.core.readings import camera_reading, gps_reading, imu_reading
from groundstation.flightlog.csv_export import export_csv
from groundstation.flightlog.plots import PLOT_NAMES, plot_log
from groundstation.flightlog.replay import NotAFlightLog, replay_log

from tests.groundstation.corerig import Rig
from tests.groundstation.fakes import gps_packet, imu_packet, track_packet

CAL = Calibration()


def _flight(tmp_path, seconds=4.0, tether_m=10.0):
    """A short flight with both controllers on, logged to a file; returns (path, packets sent)."""
    rig = Rig(log=False, heading_on=True, position_on=True, heading_reference_deg=0.0,
              tether_length_m=tether_m)
    from protocol.log import LogWriter
    path = tmp_path / "flight.ashlog"
    writer = LogWriter(str(path))
    rig.gs.start_logging(writer)
    sent = {"IMU": [], "GPS": [], "TRACK": []}
    for k in range(int(seconds / 0.02)):
        t = k * 0.02
        imu = dict(seq=k & 0xFF, tick=k + 1, compass_tenths_deg=(3550 + k) % 3600,
                   gyro_raw=500 + k % 30,
                   accel_x_raw=500 + k % 30, vane_raw=k % 1024, anemo_period_ticks=12000 + k,
                   motor1_permille=(k * 7) % 2001 - 1000)
        rig.radio(imu_packet(**imu), t)
        sent["IMU"].append((t, imu))
        track = dict(frame=k, time_ms=20 * k, x_px=480 + k % 50, y_px=510, vx_px_s=k % 20 - 10,
                     valid=int(k % 25 != 0))
        rig.camera(track_packet(**track), t + 0.005)
        sent["TRACK"].append((t + 0.005, track))
        if k % 25 == 12:
            gps = dict(itow_ms=20 * k, lat_1e7deg=-339328000 + k, hmsl_mm=100000 + 10 * k,
                       vel_e_cms=k)
            rig.radio(gps_packet(**gps), t + 0.01)
            sent["GPS"].append((t + 0.01, gps))
        rig.tick(t + 0.01)
    rig.gs.stop_logging()
    writer.close()
    return path, sent


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.reader(f))


def test_csv_export_matches_the_packets_exactly(tmp_path):
    path, sent = _flight(tmp_path)
    out = tmp_path / "csv"
    report = export_csv(path, out)
    assert report.damage == []
    for name, layout, key, calibrate in (
            ("imu.csv", IMU.layout, "IMU", lambda f, t: imu_reading(f, t, CAL)),
            ("gps.csv", GPS.layout, "GPS", lambda f, t: gps_reading(f, t, CAL)),
            ("camera.csv", TRACK.layout, "TRACK", lambda f, t: camera_reading(f, t, CAL, 10.0))):
        rows = _rows(out / name)
        header, data = rows[0], rows[1:]
        assert len(data) == len(sent[key])
        raw_names = [f.name for f in layout.fields]
        for row, (t, fields) in zip(data, sent[key]):
            assert float(row[0]) == round(t * 1e6) / 1e6               # arrival time, us grid
            full = dict(layout.decode(layout.encode({**_defaults(key), **fields})))
            assert [int(v) for v in row[1:1 + len(raw_names)]] == [full[n] for n in raw_names]
            reading = calibrate(full, float(row[0]))
            calibrated = row[1 + len(raw_names):]
            numeric = [v for v in calibrated if _is_float(v)]
            expected = [v for v in _reading_values(reading, key) if isinstance(v, float)]
            # repr round-trips floats bit for bit; an empty cell is "not available"
            assert [float(v) for v in numeric] == [v for v in expected if not math.isnan(v)]
    control = _rows(out / "control.csv")
    kinds = [r[1] for r in control[1:]]
    assert kinds.count("CONTROL") == 8        # heading samples at 0, 0.5 .. 3.5 s
    assert kinds.count("MOTORS") >= 40 and kinds.count("HEARTBEAT") == 4


@pytest.mark.parametrize("name", ["imu.csv", "gps.csv", "camera.csv", "control.csv"])
def test_every_header_cell_of_every_csv_file_names_its_unit(tmp_path, name):
    # the documented rule (docs/groundstation.md, csv_export): every header cell is `name [unit]`
    path, _ = _flight(tmp_path, seconds=0.5)
    export_csv(path, tmp_path / "csv")
    header = _rows(tmp_path / "csv" / name)[0]
    bad = [h for h in header
           if not (h.endswith("]") and " [" in h and h.index(" [") > 0 and len(h.split(" [")) == 2
                   and h.split(" [")[1] != "]")]
    assert not bad, f"{name}: header cells without a [unit]: {bad}"


def _defaults(key):
    from tests.groundstation.fakes import GPS_DEFAULTS, IMU_DEFAULTS, TRACK_DEFAULTS
    return {"IMU": IMU_DEFAULTS, "GPS": GPS_DEFAULTS, "TRACK": TRACK_DEFAULTS}[key]


def _reading_values(reading, key):
    from groundstation.flightlog.csv_export import CAMERA_CALIBRATED, GPS_CALIBRATED, IMU_CALIBRATED
    table = {"IMU": IMU_CALIBRATED, "GPS": GPS_CALIBRATED, "TRACK": CAMERA_CALIBRATED}[key]
    return [getattr(reading, attr) for _, _, attr in table]


def _is_float(text):
    try:
        float(text)
    except ValueError:
        return False
    return True


def test_a_log_cut_mid_record_is_read_to_its_last_whole_record(tmp_path):
    path, sent = _flight(tmp_path, seconds=2.0)
    whole = path.read_bytes()
    records, _ = read_log(whole)
    full = replay_log(str(path))
    for cut in (len(whole) - 1, len(whole) - 20, len(whole) // 2 + 7, 200):
        cut_path = tmp_path / f"cut{cut}.ashlog"
        cut_path.write_bytes(whole[:cut])
        data = replay_log(str(cut_path))
        # exactly the records that end before the cut are recovered; the rest is the tail
        complete = [r for r in records if r.offset + r.size <= cut]
        assert [r.offset for r in read_log(whole[:cut])[0]] == [r.offset for r in complete]
        assert data.report["tail_bytes"] == cut - (complete[-1].offset + complete[-1].size)
        assert any("cut off mid-record" in line for line in data.damage())
        assert [r.seq for _, r in data.imu] == [r.seq for _, r in full.imu][:len(data.imu)]


def test_export_of_a_damaged_log_reports_the_tail_and_succeeds(tmp_path, capsys):
    path, _ = _flight(tmp_path, seconds=1.0)
    data = path.read_bytes()
    path.write_bytes(data[:-5])
    code = main(["export", str(path), "--csv", str(tmp_path / "csv")])
    captured = capsys.readouterr()
    assert code == 0
    assert "cut off mid-record" in captured.err
    assert os.path.exists(tmp_path / "csv" / "control.csv")


def test_the_log_replays_to_the_packets_the_core_received(tmp_path):
    path, sent = _flight(tmp_path, seconds=1.0)
    data = replay_log(str(path))
    assert [r.compass_deg for _, r in data.imu] == \
        [CAL.compass_heading_deg(f["compass_tenths_deg"]) for _, f in sent["IMU"]]
    assert data.config.tether_length_m == 10.0 and data.config.position_on


def test_plots_are_written_for_every_graph(tmp_path):
    path, _ = _flight(tmp_path, seconds=1.0)
    paths = plot_log(str(path), tmp_path / "png")
    assert [os.path.basename(p) for p in paths] == [f"{n}.png" for n in PLOT_NAMES]
    for p in paths:
        with open(p, "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n"
        assert os.path.getsize(p) > 5000      # a drawn figure, not an empty canvas


def test_plots_of_an_empty_log_still_write_every_file(tmp_path):
    from protocol.log import LogWriter
    path = tmp_path / "empty.ashlog"
    LogWriter(str(path)).close()
    assert len(plot_log(str(path), tmp_path / "png")) == len(PLOT_NAMES)


NOT_LOGS = {
    "random bytes": bytes((7 * i * i + 13 * i + 5) % 256 for i in range(3000)),
    "an empty file": b"",
    "a file cut inside the log header": b"ASHL",
    "text": b"heading on\nmotors 30 -30\nquit\n",
}


@pytest.mark.parametrize("what", sorted(NOT_LOGS))
@pytest.mark.parametrize("command", ["export", "plot"])
def test_export_and_plot_refuse_a_file_that_is_not_a_flight_log(tmp_path, capsys, what, command):
    # --log refuses such a file; export and plot must too, instead of writing empty files and
    # exiting 0 with a warning
    path = tmp_path / "not.ashlog"
    path.write_bytes(NOT_LOGS[what])
    out = tmp_path / "out"
    code = main([command, str(path), "--csv" if command == "export" else "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and f"{path}: not a flight log" in lines[0], err
    assert not out.exists()                 # nothing written


def test_a_log_whose_header_is_damaged_but_whose_records_read_is_still_exported(tmp_path, capsys):
    # the refusal is for files with nothing in them to recover, not for a damaged log
    path, _ = _flight(tmp_path, seconds=1.0)
    data = bytearray(path.read_bytes())
    data[0] ^= 0xFF
    path.write_bytes(bytes(data))
    code = main(["export", str(path), "--csv", str(tmp_path / "csv")])
    err = capsys.readouterr().err
    assert code == 0 and "log header: bad" in err
    assert len(_rows(tmp_path / "csv" / "imu.csv")) == 1 + 50    # every IMU packet of 1 s


def test_the_api_refuses_a_non_log_before_writing_anything(tmp_path):
    path = tmp_path / "empty"
    path.write_bytes(b"")
    with pytest.raises(NotAFlightLog, match="not a flight log"):
        export_csv(path, tmp_path / "csv")
    with pytest.raises(NotAFlightLog, match="not a flight log"):
        plot_log(path, tmp_path / "png")
    assert not (tmp_path / "csv").exists() and not (tmp_path / "png").exists()


@pytest.mark.parametrize("command", ["export", "plot"])
def test_a_folder_that_cannot_be_written_is_named_as_such_not_as_the_log(tmp_path, capsys,
                                                                         command):
    path, _ = _flight(tmp_path, seconds=0.5)
    blocker = tmp_path / "a-file"
    blocker.write_text("in the way")
    out = blocker / "csv"                        # a folder inside a file: cannot be created
    code = main([command, str(path), "--csv" if command == "export" else "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    assert f"cannot write {out}" in err and "cannot read" not in err, err


@pytest.mark.parametrize("command", ["export", "plot"])
def test_a_log_that_cannot_be_read_is_named(tmp_path, capsys, command):
    missing = tmp_path / "no-such.ashlog"
    code = main([command, str(missing), "--csv" if command == "export" else "--out",
                 str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2
    assert f"cannot read {missing}: No such file or directory" in err, err
    assert not (tmp_path / "out").exists()
