"""Matrix files (firmware_emu/campaign/matrix.py): the built-in matrix loads and names only the
board's targets; a bad file is refused with one line naming the file, the row and the field,
before any flight, through the command line too (exit 2, --out untouched)."""
import pytest

from firmware_emu.bench.ends.board_assembly import GondolaBoard
from firmware_emu.campaign.matrix import (MatrixError, builtin_matrix_paths, load_matrix,
                                          select_targets)
from firmware_emu.campaign.runner import run_campaign
from firmware_emu.cli import main

GOOD = """\
[[row]]
name = "r1"
target = "radio-down"
at_s = 5.0
until_s = 8.0
settings = { outage = true }
detected_by = ["gs:radio"]
"""


def write(tmp_path, text, name="m.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_the_builtin_matrix_loads_with_unique_names_and_board_targets():
    paths = builtin_matrix_paths()
    assert "matrix_links.toml" in [p.name for p in paths]
    rows = load_matrix(paths)
    assert len({r.name for r in rows}) == len(rows) >= 8
    assert {r.target for r in rows} <= set(GondolaBoard.fault_targets)
    assert {"radio-down", "radio-up"} <= {r.target for r in rows}


def test_a_good_row_and_its_fault_event(tmp_path):
    (row,) = load_matrix([write(tmp_path, GOOD)])
    assert row.fault_event() == {"at_s": 5.0, "until_s": 8.0, "target": "radio-down", "outage": True}
    assert row.must_hold == ("survived", "motors_safe", "no_corrupt_acted_on", "detected", "recovered")


BAD = [
    (GOOD.replace('name = "r1"', 'name = "r1"\ncolour = 3'), "row[0].colour: unknown key"),
    (GOOD.replace("until_s = 8.0\n", ""), "row[0] (r1).until_s: missing"),
    (GOOD.replace('name = "r1"\n', ""), "row[0].name: missing"),
    (GOOD.replace('"r1"', '"r 1"'), "row[0].name: expected a non-empty name"),
    (GOOD.replace("until_s = 8.0", "until_s = 4.0"), "row[0] (r1).until_s: must be after at_s (5)"),
    (GOOD.replace("at_s = 5.0", "at_s = -1.0"), "row[0] (r1).at_s: expected a time >= 0 s"),
    (GOOD.replace("at_s = 5.0", 'at_s = "5"'), "row[0] (r1).at_s: expected a time >= 0 s"),
    (GOOD.replace("{ outage = true }", "7"), "row[0] (r1).settings: expected a table"),
    (GOOD.replace("{ outage = true }", "{ at_s = 1.0 }"), "row[0] (r1).settings.at_s: is the row's own key"),
    (GOOD.replace('["gs:radio"]', '["gs:nothing"]'), "row[0] (r1).detected_by[0]: unknown station fault 'nothing'"),
    (GOOD.replace('["gs:radio"]', '["status:gps"]'), "row[0] (r1).detected_by[0]: unknown status bit 'gps'"),
    (GOOD.replace('["gs:radio"]', '["count:radio.nothing"]'), "row[0] (r1).detected_by[0]: expected count:<port>.<counter>"),
    (GOOD.replace('["gs:radio"]', '"gs:radio"'), "row[0] (r1).detected_by: expected a list of strings"),
    (GOOD.replace('["gs:radio"]', "[]"), "row[0] (r1).must_hold: requires \"detected\" but detected_by names no signal"),
    (GOOD + 'must_hold = ["survived", "flies"]\n', "row[0] (r1).must_hold[1]: unknown verdict 'flies'"),
    (GOOD + GOOD, "row[1] (r1).name: 'r1' is also the name of"),
    ("[row]\nname = 1\n", "row: expected an array of tables"),
    ("speed = 3\n", "speed: unknown key"),
    ("[[row]\n", "not valid TOML"),
]


@pytest.mark.parametrize("text, message", BAD, ids=[m for _, m in BAD])
def test_a_bad_matrix_is_one_line_naming_the_field(tmp_path, text, message):
    p = write(tmp_path, text)
    with pytest.raises(MatrixError) as e:
        load_matrix([p])
    assert message in str(e.value) and "\n" not in str(e.value)
    assert str(p) in str(e.value)


# refused by the board (its own check of [[faults.events]] settings) or by the flight's length:
# caught while the base is checked, before any flight
BOARD_BAD = [
    (GOOD.replace('"radio-down"', '"flux-capacitor"'), "row[0] (r1).target: unknown target 'flux-capacitor'"),
    (GOOD.replace("{ outage = true }", "{ bit_error_rate = 2.0 }"), "row[0] (r1).settings.bit_error_rate: must be a probability"),
    (GOOD.replace("{ outage = true }", "{ outages = true }"), "row[0] (r1).settings.outages"),
    (GOOD.replace("until_s = 8.0", "until_s = 80.0"), "row[0] (r1).until_s: 80 s is not inside the flight of 10 s"),
]


@pytest.mark.parametrize("text, message", BOARD_BAD, ids=[m for _, m in BOARD_BAD])
def test_rows_the_board_refuses_fail_before_any_flight(tmp_path, text, message):
    rows = load_matrix([write(tmp_path, text)])
    with pytest.raises(MatrixError) as e:
        run_campaign("thesis-wind-3-30", rows, out_dir=str(tmp_path / "out"), duration_s=10.0)
    assert message in str(e.value) and "\n" not in str(e.value)
    assert not (tmp_path / "out").exists()


def test_only_filters_by_target_and_refuses_an_unknown_one():
    rows = load_matrix(builtin_matrix_paths())
    up = select_targets(rows, "radio-up", GondolaBoard.fault_targets)
    assert up and all(r.target == "radio-up" for r in up)
    with pytest.raises(MatrixError, match="--only: unknown target 'radio-sideways'"):
        select_targets(rows, "radio-up,radio-sideways", GondolaBoard.fault_targets)


@pytest.mark.parametrize("argv, message", [
    (["--jobs", "0"], "error: --jobs: must be >= 1, got 0"),
    (["--duration", "-3"], "error: --duration: must be > 0 and <= 86400 s (one day), got -3"),
    (["--duration", "inf"], "error: --duration: must be > 0 and <= 86400 s (one day), got inf"),
    (["--only", "gps-sideways"], "error: --only: unknown target 'gps-sideways'"),
    (["--matrix", "MISSING.toml"], "error: --matrix MISSING.toml: No such file or directory"),
    (["--scenario", "checkout"], "error: --scenario checkout: a campaign's base needs the ground station"),
    (["--scenario", "no-such-scenario"], "no-such-scenario"),
])
def test_bad_options_are_one_line_and_exit_2_leaving_out_as_it_was(tmp_path, capsys, argv, message):
    out = tmp_path / "out"
    out.mkdir()
    (out / "faults.csv").write_text("an earlier campaign's\n")
    assert main(["faults", "--out", str(out), "--duration", "10", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert (out / "faults.csv").read_text() == "an earlier campaign's\n"
    assert sorted(p.name for p in out.iterdir()) == ["faults.csv"]


@pytest.mark.parametrize("name, problem", [
    ("status:motor_timeout", None), ("status:gps_fix", None), ("gs:radio", None),
    ("gs:camera_link", None), ("count:radio.checksum_errors", None), ("count:camera.implausible", None),
    ("gondola:cmd_bad", None),
    ("gondola:cmd_worse", "unknown gondola counter 'cmd_worse'"),
    ("radio", "expected \"status:<bit>\""),
    ("wire:radio", "unknown signal kind 'wire'"),
    ("count:uplink.good", "expected count:<port>.<counter>"),
])
def test_the_signals_a_row_may_name(name, problem):
    from firmware_emu.bench.ends.peers.station_watch import signal_problem
    got = signal_problem(name)
    assert got is None if problem is None else problem in got
