"""`airship-emu run` of a closed-loop scenario: the ground station's core flies it by default,
`--out` gets the flight log, its CSV files and plots, truth.csv and summary.json with what
DESIGN.md asks for, and the same scenario and seed give byte-identical logs and taps."""
import csv
import json

import pytest

from firmware_emu.bench.outputs.summary import without_wall
from firmware_emu.cli import main
from groundstation.flightlog.plots import PLOT_NAMES
from protocol.log import read_log

TAPS = ("radio-down", "radio-up", "camera", "gps")


def _run(out, *extra, scenario="thesis-heading-step-50", duration="12"):
    taps = [f"--tap={s}={out / (s + '.bin')}" for s in TAPS]
    rc = main(["run", "--scenario", scenario, "--duration", duration, "--out", str(out), "--quiet",
               *taps, *extra])
    assert rc == 0
    return json.loads((out / "summary.json").read_text())


def test_the_out_directory_holds_the_log_the_csv_files_the_plots_and_the_summary(tmp_path, capsys):
    out = tmp_path / "out"
    rc = main(["run", "--scenario", "thesis-heading-step-50", "--duration", "8", "--out", str(out)])
    assert rc == 0
    printed = capsys.readouterr().out
    assert "peer groundstation" in printed and "heading error" in printed
    assert "corrupt packets accepted: radio-down 0 of" in printed
    s = json.loads((out / "summary.json").read_text())
    assert s["peer"]["kind"] == "groundstation"
    for name in ("flight.log", "imu.csv", "gps.csv", "camera.csv", "control.csv", "truth.csv"):
        assert (out / name).stat().st_size > 0, name
        assert name in s["outputs"]["files"]
    for name in PLOT_NAMES + ("truth_vs_reference",):
        assert (out / "plots" / f"{name}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    # the log holds every packet received and sent and the control records, undamaged
    records, report = read_log(out / "flight.log")
    streams = {r.stream for r in records}
    assert {"radio-down", "radio-up", "camera", "control", "note"} <= streams, streams
    assert report["checksum_errors"] == report["truncated"] == report["tail_bytes"] == 0
    # the operator's actions of the scenario ran at 2 s and were not refused
    assert [(a["command"], a["t_s"]) for a in s["peer"]["operator"]] == \
        [("ref heading 0", 2.0), ("heading on", 2.0)]
    assert not any("refused" in a for a in s["peer"]["operator"])
    # truth.csv: 10 Hz, the reference from 2 s on
    rows = list(csv.DictReader((out / "truth.csv").open()))
    assert len(rows) == 81 and rows[0]["heading_ref [deg]"] == "" and rows[-1]["heading_ref [deg]"] == "0.0"


def test_the_summary_has_design_md_s_figures_for_a_closed_loop(tmp_path):
    s = _run(tmp_path, "--no-plots", duration="30")
    assert s["simulated_s"] == 30.0 and s["wall_s"] > 0 and s["real_time_factor"] > 0
    h = s["errors"]["heading_deg"]
    for key in ("mean", "rms", "max_abs", "final", "time_to_settle_s", "after_settling", "band"):
        assert key in h
    assert h["epoch_s"] == 2.0, "the settling clock starts when the operator switched it on"
    assert h["max_abs"] == pytest.approx(50.0, abs=0.5), "-50 deg at switch-on"
    assert s["errors"]["position_m"] is None, "the position controller is off: no reference held"
    # per link: the ground station's counters and the firmware's
    assert s["links"]["radio-down"]["peer"]["good"] > 1500 and s["links"]["radio-down"]["peer"]["bad"] == 0
    assert s["links"]["camera"]["peer"]["good"] == 1500
    assert s["links"]["radio-up"]["firmware"]["good"] > 250
    for src in ("T1", "T2", "T3", "ADC", "U1RX", "U2RX", "PWM", "MI2C", "U1TX"):
        row = s["interrupts"][src]
        assert row["count"] > 0 and row["latency_max_cycles"] >= row["latency_p99_cycles"] > 0
        assert {"max_nesting", "cpu_load", "missed"} <= set(row)
    # indoors in still air the anemometer never turns: no IC1 interrupt, T3 reports 0 m/s each 1 s
    assert s["interrupts"]["IC1"]["count"] == 0 and s["interrupts"]["T3"]["count"] == 29
    assert s["overruns"]["uart1_oerr"] == s["overruns"]["uart2_oerr"] == 0
    assert s["trust"]["radio-down"]["accepted_corrupt"] == 0 == s["trust"]["radio-up"]["accepted_corrupt"]


def test_same_scenario_and_seed_give_byte_identical_logs_taps_and_summaries(tmp_path):
    a, b, c = tmp_path / "a", tmp_path / "b", tmp_path / "c"
    sa = _run(a, "--no-plots")
    sb = _run(b, "--no-plots")
    files = ("flight.log", "truth.csv", "imu.csv", "control.csv", "camera.csv", "gps.csv") + \
        tuple(f"{t}.bin" for t in TAPS)
    for name in files:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    strip = lambda s: json.dumps(dict(without_wall(s), scenario=None), sort_keys=True)  # noqa: E731
    assert strip(sa) == strip(sb)
    sc = _run(c, "--no-plots", "--seed", "99")
    assert (c / "flight.log").read_bytes() != (a / "flight.log").read_bytes(), "other noise"


def test_a_second_run_into_the_same_directory_replaces_the_first_s_outputs(tmp_path):
    _run(tmp_path / "fresh", "--no-plots", duration="3")
    _run(tmp_path / "again", "--no-plots", duration="5")
    _run(tmp_path / "again", "--no-plots", duration="3")
    for name in ("flight.log", "control.csv", "truth.csv", "summary.json"):
        fresh, again = (tmp_path / d / name for d in ("fresh", "again"))
        if name == "summary.json":
            strip = lambda p: json.dumps(dict(without_wall(json.loads(p.read_text())), scenario=None,  # noqa: E731
                                              taps=None), sort_keys=True)
            assert strip(fresh) == strip(again)
        else:
            assert fresh.read_bytes() == again.read_bytes(), name


def test_a_run_that_writes_fewer_files_leaves_none_of_the_previous_run_s(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("the user's")      # not an output: stays

    def listing():
        return sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    taps = [f"{s}.bin" for s in TAPS]
    s = _run(out, duration="2")                         # the ground station, with plots
    assert s["outputs"]["plots"] and (out / "plots").is_dir()
    s = _run(out, "--no-plots", duration="2")           # no plots: plots/ goes
    assert not (out / "plots").exists()
    assert listing() == sorted(s["outputs"]["files"] + taps + ["notes.txt"])
    s = _run(out, scenario="checkout", duration="2")    # the scripted peer, no flight log: it and
    #                                                     its CSV files go
    assert s["outputs"]["files"] == ["summary.json", "truth.csv"]
    assert listing() == sorted(["summary.json", "truth.csv", "notes.txt"] + taps)


def test_the_peer_and_the_action_lists_must_agree(tmp_path, capsys):
    f = tmp_path / "both.toml"
    f.write_text('[groundstation]\n[[operator]]\nat_s = 1\ncommand = "heading on"\n')
    assert main(["run", "--scenario", str(f), "--peer", "scripted", "--out", str(tmp_path / "o")]) == 2
    assert "[[operator]] actions are the ground station's" in capsys.readouterr().err
    f.write_text('[groundstation]\nheading_ts_s = 0.7\n')
    assert main(["run", "--scenario", str(f), "--out", str(tmp_path / "o")]) == 2
    assert "groundstation.heading_ts_s: expected 0.5 or 1, got 0.7" in capsys.readouterr().err
    f.write_text('[groundstation]\n[[operator]]\nat_s = 1\ncommand = "log start x.log"\n')
    assert main(["run", "--scenario", str(f), "--out", str(tmp_path / "o")]) == 2
    assert "operator[0].command: 'log start' is a command of airship-gs's driver" in capsys.readouterr().err


def test_a_refused_operator_command_is_reported_and_the_run_goes_on(tmp_path, capsys):
    # "align" needs a fresh compass reading; at 0.05 s there is none yet (the first comes at ~40 ms
    # after the first 'A' command at 20 ms plus 20 ms, so 0.01 s is surely too early)
    f = tmp_path / "early.toml"
    f.write_text('duration_s = 1.0\n[groundstation]\n[[operator]]\nat_s = 0.0\ncommand = "align"\n')
    assert main(["run", "--scenario", str(f), "--out", str(tmp_path / "o"), "--no-plots"]) == 0
    out = capsys.readouterr().out
    assert "'align' refused: align with camera x-axis: no fresh compass reading" in out
