"""A 4-point x 2-seed sweep of 5 s closed-loop flights: the same table, column for column
(wall_s and realtime_factor aside), on a local pool of 1 or 2 workers and on a Dask
LocalCluster of 2 worker processes on 127.0.0.1; the same as flying each point in this process;
an interrupted sweep keeps its rows and --resume flies only the rest; a lost worker costs only
the flight that killed it; a point whose flight fails is a row with its error."""
import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from firmware_emu.sweep.engine import DaskEngine, LocalEngine
from firmware_emu.sweep.flight import fly
from firmware_emu.sweep.points import flights_of
from firmware_emu.sweep.results import WALL_COLUMNS, columns, read_csv
from firmware_emu.sweep.runner import run_sweep
from firmware_emu.sweep.spec import load_spec

SPEC = """\
scenario = "thesis-wind-3-30"
duration_s = 5
seeds = [1, 2]

[axes]
"wind.speed_mps" = [1.0, 3.0]
"motors.max_forward_thrust_n" = [1.0, 2.1]

[links]
"groundstation.mixer.max_forward_thrust_n" = "motors.max_forward_thrust_n"

[criteria]
position_error_max_m = 0.2
"""


def deterministic(path):
    """results.csv without the two wall-clock columns."""
    header, rows = read_csv(path)
    keep = [i for i, c in enumerate(header) if c not in WALL_COLUMNS]
    return [header[i] for i in keep], [[r[i] for i in keep] for r in rows]


@pytest.fixture(scope="module")
def spec_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("spec") / "sweep.toml"
    p.write_text(SPEC)
    return p


@pytest.fixture(scope="module")
def reference(spec_file, tmp_path_factory):
    """The sweep on a local pool of 2 workers."""
    out = tmp_path_factory.mktemp("local2")
    engine = LocalEngine(2)
    try:
        result = run_sweep(load_spec(spec_file), out, engine, plots=False)
    finally:
        engine.close()
    assert result.complete and result.flown == 8 and result.errors == 0
    return out


def test_the_table_has_a_row_per_point_and_seed_in_order(spec_file, reference):
    header, rows = read_csv(reference / "results.csv")
    assert header == columns(load_spec(spec_file))
    assert header[:7] == ["point", "wind.speed_mps", "motors.max_forward_thrust_n",
                          "groundstation.mixer.max_forward_thrust_n", "seed", "status", "error"]
    assert header[-3:] == ["held", "wall_s", "realtime_factor"]
    assert [(r[0], r[1], r[2], r[3], r[4]) for r in rows] == [
        (str(p), w, t, t, s) for p, (w, t) in enumerate([("1.0", "1.0"), ("1.0", "2.1"),
                                                          ("3.0", "1.0"), ("3.0", "2.1")])
        for s in ("1", "2")]
    assert all(r[5] == "ok" and r[6] == "" for r in rows)
    col = {c: i for i, c in enumerate(header)}
    # the overrides reach the flight: 3 m/s pushes the airship ~8x further than 1 m/s in 5 s
    # (0.39 against 0.046 m), so 'held' (<= 0.2 m) splits on the wind
    err = [float(r[col["position_error_max_m"]]) for r in rows]
    assert min(err[4:]) > 4 * max(err[:4])
    assert [r[col["held"]] for r in rows] == ["true"] * 4 + ["false"] * 4
    # and the seed reaches it: the compass noise differs between seed 1 and 2
    assert rows[0][col["heading_error_rms_deg"]] != rows[1][col["heading_error_rms_deg"]]


def test_a_row_is_what_the_same_flight_gives_in_this_process(spec_file, reference):
    spec = load_spec(spec_file)
    flight = flights_of(spec)[5]                    # point 2 (3 m/s, 1 N), seed 2
    outcome = fly(spec.scenario_text, spec.scenario_name, flight.point.values, spec.duration_s, flight.seed)
    header, rows = read_csv(reference / "results.csv")
    row = dict(zip(header, rows[5]))
    for name, value in outcome["metrics"].items():
        assert row[name] == repr(value) if isinstance(value, float) else str(value), name


def test_a_dask_local_cluster_gives_the_same_table(spec_file, reference, tmp_path):
    engine = DaskEngine.local(2)
    try:
        assert engine.address.startswith("tcp://127.0.0.1:")
        result = run_sweep(load_spec(spec_file), tmp_path, engine, plots=False)
    finally:
        engine.close()
    assert result.complete and result.flown == 8
    assert deterministic(tmp_path / "results.csv") == deterministic(reference / "results.csv")


def test_one_local_worker_gives_the_same_table_and_parquet(spec_file, reference, tmp_path):
    import pyarrow.parquet as pq
    engine = LocalEngine(1)
    try:
        run_sweep(load_spec(spec_file), tmp_path, engine, plots=False)
    finally:
        engine.close()
    assert deterministic(tmp_path / "results.csv") == deterministic(reference / "results.csv")
    a = pq.read_table(tmp_path / "results.parquet").drop_columns(list(WALL_COLUMNS))
    b = pq.read_table(reference / "results.parquet").drop_columns(list(WALL_COLUMNS))
    assert repr(a.to_pydict()) == repr(b.to_pydict())       # (repr: NaN is NaN there)
    assert a.schema.field("held").type == "bool" and a.schema.field("packets_lost").type == "int64"
    header, rows = read_csv(reference / "results.csv")
    assert a.column("position_error_max_m").to_pylist() == [float(r[header.index("position_error_max_m")]) for r in rows]


class Interrupt:
    """on_row hook: Ctrl-C, as the runner sees it, after `n` rows were kept."""

    def __init__(self, n):
        self.n, self.rows = n, 0

    def __call__(self, row):
        self.rows += 1
        if self.rows == self.n:
            raise KeyboardInterrupt


def test_an_interrupted_sweep_keeps_its_rows_and_resume_flies_only_the_rest(spec_file, reference, tmp_path):
    spec = load_spec(spec_file)
    engine = LocalEngine(2)
    try:
        first = run_sweep(spec, tmp_path, engine, on_row=Interrupt(3), plots=False)
    finally:
        engine.close(cancel=True)
    assert first.interrupted and first.flown == 3 and first.missing == 5
    assert len(read_csv(tmp_path / "results.csv")[1]) == 3          # the kept rows, written
    assert len((tmp_path / "rows.jsonl").read_text().splitlines()) == 3
    flown = []
    engine = LocalEngine(2)
    try:
        again = run_sweep(load_spec(tmp_path / "spec.toml"), tmp_path, engine, resume=True,
                          on_row=flown.append, plots=False)
    finally:
        engine.close()
    assert again.complete and again.already == 3 and again.flown == 5
    kept = {json.loads(line)["key"] for line in (tmp_path / "rows.jsonl").read_text().splitlines()[:3]}
    assert not kept & {row["key"] for row in flown}                 # none of the 3 flown again
    assert deterministic(tmp_path / "results.csv") == deterministic(reference / "results.csv")


def test_without_resume_a_sweep_already_in_the_directory_is_refused(spec_file, reference, capsys):
    from firmware_emu.cli import main
    before = (reference / "rows.jsonl").read_bytes()
    assert main(["sweep", str(spec_file), "--out", str(reference), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"--out {reference}: holds a sweep already" in err
    assert (reference / "rows.jsonl").read_bytes() == before


def fly_or_die(scenario_toml, scenario_name, overrides, duration_s, seed):
    """The real flight, except that point (3 m/s, 2.1 N) with seed 2 kills its worker process."""
    if overrides["wind.speed_mps"] == 3.0 and overrides["motors.max_forward_thrust_n"] == 2.1 and seed == 2:
        os._exit(3)
    return fly(scenario_toml, scenario_name, overrides, duration_s, seed)


def test_a_lost_worker_costs_only_the_flight_that_killed_it(spec_file, reference, tmp_path):
    engine = LocalEngine(2)
    try:
        result = run_sweep(load_spec(spec_file), tmp_path, engine, fly=fly_or_die, plots=False)
    finally:
        engine.close()
    assert result.complete and result.errors == 1
    header, rows = deterministic(tmp_path / "results.csv")
    _, expected = deterministic(reference / "results.csv")
    status, error = header.index("status"), header.index("error")
    assert rows[:7] == expected[:7]                         # every other flight, as if nothing happened
    assert rows[7][status] == "error"
    assert rows[7][error] == "worker process died while flying this point alone (killed, or out of memory)"
    assert rows[7][header.index("held")] == "" and rows[7][header.index("position_error_max_m")] == ""


def test_a_point_whose_flight_fails_is_a_row_with_its_error(tmp_path):
    # each value passes the checks alone and at the first point; together, at point 3, the
    # ESC's loader refuses them when the flight is built
    (tmp_path / "spec.toml").write_text(textwrap.dedent("""\
        scenario = "thesis-wind-3-30"
        duration_s = 1
        seeds = [1]
        [axes]
        "motors.stop_pulse_s" = [0.001, 0.00095]
        "motors.min_valid_pulse_s" = [0.0009, 0.00098]
        """))
    engine = LocalEngine(1)
    try:
        result = run_sweep(load_spec(tmp_path / "spec.toml"), tmp_path / "out", engine, plots=False)
    finally:
        engine.close()
    assert result.complete and result.errors == 1
    header, rows = read_csv(tmp_path / "out" / "results.csv")
    col = {c: i for i, c in enumerate(header)}
    assert [r[col["status"]] for r in rows] == ["ok", "ok", "ok", "error"]
    assert rows[3][col["error"]] == "motors.min_valid_pulse_s: must be in (0, stop_pulse_s], got 0.00098"
    assert rows[3][col["simulated_s"]] == "" and rows[0][col["simulated_s"]] == "1.0"


def test_ctrl_c_at_the_command_line_keeps_the_rows_and_resume_finishes(spec_file, reference, tmp_path):
    """SIGINT to the whole process group, as a terminal's Ctrl-C: the workers ignore it, the
    command writes what finished and exits 130. When the signal lands is up to the machine, so
    what is asserted holds whenever it lands: every kept row is in the table, and --resume flies
    exactly the others."""
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "firmware_emu", "sweep", str(spec_file), "--out", str(out),
           "--workers", "2"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
    journal = out / "rows.jsonl"
    deadline = time.monotonic() + 300
    while proc.poll() is None and time.monotonic() < deadline:
        if journal.exists() and journal.read_text().count("\n") >= 1:
            os.killpg(proc.pid, signal.SIGINT)
            break
        time.sleep(0.05)
    _, err = proc.communicate(timeout=300)
    err = err.decode()
    kept = journal.read_text().count("\n")
    assert proc.returncode in (0, 130), err
    assert "Traceback" not in err, err
    assert len(read_csv(out / "results.csv")[1]) == kept
    if proc.returncode == 130:
        assert f"interrupted: {8 - kept} not flown, --resume flies them" in err
    done = subprocess.run(cmd + ["--resume"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert f"({kept} in {out} already)" in done.stderr or kept == 0
    assert journal.read_text().count("\n") == 8
    assert deterministic(out / "results.csv") == deterministic(reference / "results.csv")
    assert sorted(p.name for p in (out / "plots").iterdir()) == [
        "envelope_wind.speed_mps__motors.max_forward_thrust_n.png",
        "metrics_vs_motors.max_forward_thrust_n.png", "metrics_vs_wind.speed_mps.png"]
