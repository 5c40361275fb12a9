"""The campaign flown on short windows (16 s flights of thesis-wind-3-30, faults from 6 s to
9 s): each row's verdicts and figures against what the firmware and the station are specified
to do, the three files, the same rows from the sweep's process pool (--jobs 2) as in this
process, and exit 1 naming the row and the verdict when a row does not hold what it must."""
import csv
import json

import pytest

from firmware_emu.campaign.matrix import load_matrix
from firmware_emu.campaign.report import CSV_COLUMNS
from firmware_emu.campaign.runner import run_campaign
from firmware_emu.cli import main

DURATION_S = 16.0
MATRIX = """\
[[row]]
name = "down-out"
target = "radio-down"
at_s = 6.0
until_s = 9.0
settings = { outage = true }
detected_by = ["gs:radio"]
must_hold = ["survived", "motors_safe", "no_corrupt_acted_on", "detected"]

[[row]]
name = "up-out"
target = "radio-up"
at_s = 6.0
until_s = 9.0
settings = { outage = true }
detected_by = ["status:motor_timeout", "gs:motors"]
must_hold = ["survived", "motors_safe", "no_corrupt_acted_on", "detected"]

[[row]]
name = "down-ber"
target = "radio-down"
at_s = 6.0
until_s = 9.0
settings = { bit_error_rate = 1e-3 }
detected_by = ["count:radio.checksum_errors"]
must_hold = ["survived", "motors_safe", "no_corrupt_acted_on", "detected"]
"""


@pytest.fixture(scope="module")
def matrix_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("matrix") / "m.toml"
    p.write_text(MATRIX)
    return p


@pytest.fixture(scope="module")
def campaign(matrix_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("faults")
    result = run_campaign("thesis-wind-3-30", load_matrix([matrix_file]), out_dir=str(out),
                          jobs=1, duration_s=DURATION_S)
    return result, out


def rows_by_name(result):
    return {r["name"]: r for r in result.rows}


def test_every_row_survives_with_safe_motors_and_no_corrupt_packet_acted_on(campaign):
    result, _ = campaign
    assert result.failed == []
    for r in result.rows:
        assert r["survived"] and r["error"] == "" and r["simulated_s"] == pytest.approx(DURATION_S)
        assert r["motors_safe"] and r["motors"]["thrust_excess_max_n"] <= 1e-3
        assert r["corrupt_acted_on"] == 0


def test_a_downlink_outage_is_seen_when_the_link_times_out(campaign):
    r = rows_by_name(campaign[0])["down-out"]
    # the station's link_timeout_s is 1 s from the last packet before 6 s (IMU at 50 Hz)
    assert r["detected"] and 0.9 <= r["detection_latency_s"] <= 1.02
    # the station sends MOTORS 0 0 itself: the uplink never goes silent, no command loss
    assert r["motors"]["command_losses"] == 0


def test_an_uplink_outage_stops_the_motors_within_the_firmware_timeout(campaign):
    r = rows_by_name(campaign[0])["up-out"]
    m = r["motors"]
    assert m["command_losses"] == 1
    # the watchdog counts 25 PWM frames (500 ms) from the frame the last MOTORS fell in: the
    # stop comes 480..500 ms after it (issue 11: "480-500 ms measured"), seen at the next 10 ms
    # slice
    assert 0.48 <= m["stop_delay_max_s"] <= 0.51
    # the status bit rides the next IMU packet: 0.4..0.6 s after 6 s (MOTORS go at 10 Hz)
    per = r["detection_per_signal_s"]
    assert 0.4 <= per["status:motor_timeout"] <= 0.6
    assert per["gs:motors"] == pytest.approx(per["status:motor_timeout"], abs=0.011)


def test_bit_errors_are_seen_in_the_checksum_counter_at_once(campaign):
    r = rows_by_name(campaign[0])["down-ber"]
    assert r["detected"] and r["detection_latency_s"] < 0.5


def test_the_three_files(campaign):
    result, out = campaign
    with open(out / "faults.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert tuple(table[0]) == CSV_COLUMNS
    assert [t["name"] for t in table] == ["down-out", "up-out", "down-ber"]
    assert all(t["survived"] == "True" and t["failed"] == "" for t in table)
    md = (out / "faults.md").read_text()
    assert md.count("\n| down-") == 2 and "| up-out | radio-up | 6..9 | outage=true |" in md
    summary = json.loads((out / "summary.json").read_text())
    assert summary["base"]["scenario"] == "thesis-wind-3-30" and summary["failed"] == []
    assert [r["name"] for r in summary["rows"]] == ["down-out", "up-out", "down-ber"]
    assert summary["reference"]["survived"] and summary["reference"]["corrupt_acted_on"] == 0
    assert not list(out.glob(".*.partial"))


def test_the_process_pool_gives_the_same_rows(campaign, matrix_file, tmp_path):
    _, out = campaign
    rows = [r for r in load_matrix([matrix_file]) if r.target == "radio-up"]     # (--only radio-up)
    run_campaign("thesis-wind-3-30", rows, out_dir=str(tmp_path), jobs=2, duration_s=DURATION_S)
    pool = (tmp_path / "faults.csv").read_text().splitlines()
    here = (out / "faults.csv").read_text().splitlines()
    assert pool == [here[0], here[2]]           # the header and up-out's line, byte for byte


def test_a_row_that_does_not_hold_exits_1_naming_it(tmp_path, capsys):
    m = tmp_path / "m.toml"
    m.write_text(MATRIX.split("\n\n")[0].replace('"down-out"', '"down-out-reset"')
                 .replace('["gs:radio"]', '["gs:gondola_reset"]'))     # no reset: never rises
    assert main(["faults", "--matrix", str(m), "--duration", "12", "--jobs", "1", "--quiet",
                 "--out", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err
    assert err == "faults: row down-out-reset: detected did not hold\n"
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["failed"] == [{"row": "down-out-reset", "verdicts": ["detected"]}]
