"""Bad input loses nothing (issue 11): a table of bad inputs to every command of the rig.

Each case runs a command in this process (airship-emu run, serve, sweep, faults; python -m plant
simulate, serve; airship-gs, export, plot; python -m protocol decode) in a folder holding the
outputs of earlier runs: an airship-emu `--out` (summary.json, the flight log, truth and the
ground station's CSV files, plots, a tap and a VCD beside them), a sweep's and a fault
campaign's results, a plant CSV, an export's CSV folder. Each must print exactly one line on stderr naming the option or
field and the problem, exit with the status in the table, and leave every earlier file byte
for byte as it was, with nothing added or taken away (no directory made, no `.partial` file
left behind). Everything here is refused before a run begins, so the table is fast: the slowest
cases are those only the building of a bench finds (a section's field, a peer's action list).

The airship-gs table of its own (tests/groundstation/test_cli_bad_inputs.py) has the ground
station's files in detail; a few of its cases are here too, so that every command is in one table.
"""
import os
import re

import pytest

# (path under the case's folder -> bytes): an earlier session's outputs
RUN_OUT = "out"
EARLIER = {
    f"{RUN_OUT}/summary.json": b'{"scenario": "earlier"}\n',
    f"{RUN_OUT}/flight.log": b"RIGLOG earlier run's flight log\x00\x01\x02",
    f"{RUN_OUT}/truth.csv": b"t_s,x_m\n0.0,0.0\n",
    f"{RUN_OUT}/imu.csv": b"t [s]\n0.0\n",
    f"{RUN_OUT}/gps.csv": b"t [s]\n0.0\n",
    f"{RUN_OUT}/camera.csv": b"t [s]\n0.0\n",
    f"{RUN_OUT}/control.csv": b"t [s]\n0.0\n",
    f"{RUN_OUT}/plots/heading.png": b"\x89PNG earlier",
    f"{RUN_OUT}/down.bin": b"\xb5\x62 earlier tap",
    "mcu.vcd": b"$date earlier $end\n",
    "sweep/results.csv": b"key,held\nabc,true\n",
    "sweep/rows.jsonl": b'{"key": "abc"}\n',
    "faults/results.csv": b"target,held\nradio-down,true\n",
    "sim.csv": b"t_s,x_m\n0.0,0.0\n",
    "csv/imu.csv": b"t [s]\n0.0\n",
}

SPEC = 'scenario = "thesis-wind-3-30"\nduration_s = 5\n[axes]\n"wind.speed_mps" = [1.0]\n'
# (name -> bytes): inputs a case reads, in the folder "in" (not checked: not outputs)
INPUTS = {
    "bad.toml": b"duration_s = \n",
    "latin1.toml": "description = \"caf\xe9\"\n".encode("latin-1"),
    "binary.toml": bytes(range(256)),
    "empty.ubx": b"",
    "noubx.bin": bytes(i % 0xB5 for i in range(3000)),
    "file.txt": b"a file, not a folder\n",
    "latin1.txt": "heading on\n# caf\xe9\n".encode("latin-1"),
    "day.toml": SPEC.replace("duration_s = 5", "duration_s = 1e15").encode(),
    "wind.toml": SPEC.replace("[1.0]", "[1e300]").encode(),
    "latency.toml": SPEC.replace('"wind.speed_mps" = [1.0]', '"radio.latency_s" = [1e9]').encode(),
    "notoml.toml": b"scenario = \n",
}

S = "thesis-heading-step-50"        # a ground-station scenario: [groundstation], [[operator]]
C = "checkout"                      # a scripted one: [[script]]
RUN = ["run", "--scenario", S, "--out", "{d}/out", "--duration", "1", "--quiet"]
RUNC = ["run", "--scenario", C, "--out", "{d}/out", "--duration", "1", "--quiet"]
SERVE = ["serve", "--scenario", S, "--out", "{d}/out", "--duration", "0.2"]
SIM = ["simulate", "--scenario", "thesis-sim1", "--csv", "{d}/sim.csv", "--duration", "1"]
SWEEP = ["sweep", "--out", "{d}/sweep", "--quiet", "--workers", "1"]
FAULTS = ["faults", "--out", "{d}/faults", "--quiet", "--duration", "1", "--only", "radio-down", "--jobs", "1"]
GS = ["--radio", "loop://", "--headless", "--log", "{d}/out/flight.log"]

SPEED = r"--speed: must be a finite number >= 0.001 and <= 1000 \(virtual seconds per wall second\), got "
DAY = r"must be > 0 and <= 86400 s \(one day\), got "
LATENCY = r"latency_s: must be >= 0 and <= 60 s, got "
WIND = r"wind.speed_mps: must be <= 113 m/s \(no surface wind measured is faster\), got "

# (id, command, argv ({d}: the case's folder, {i}: its inputs), exit status, stderr's one line)
CASES = [
    # -- airship-emu run: a section-level error (item 1) --------------------------------------
    ("run groundstation.heading_on", "emu", RUN + ["--set", "groundstation.heading_on=yes"],
     2, r"^error: groundstation.heading_on: expected true or false, got 'yes'$"),
    ("run groundstation.position_hold_s", "emu", RUN + ["--set", "groundstation.position_hold_s=-1"],
     2, r"^error: groundstation.position_hold_s: expected a time >= 0 s"),
    ("run groundstation unknown key", "emu", RUN + ["--set", "groundstation.bogus=1"],
     2, r"^error: groundstation.bogus: unknown"),
    ("run compass.i2c_address7", "emu", RUN + ["--set", "compass.i2c_address7=200"],
     2, r"^error: compass.i2c_address7: must be a 7-bit address, got 200$"),
    ("run compass.i2c_address7 float", "emu", RUN + ["--set", "compass.i2c_address7=1.5"],
     2, r"^error: compass.i2c_address7: expected an integer"),
    ("run faults no target", "emu", RUN + ["--set", "faults.events=[{at_s=1}]"],
     2, r"^error: faults.events\[0\].target: expected the name of a fault target, got None$"),
    ("run faults bad rate", "emu",
     RUN + ["--set", 'faults.events=[{at_s=1, target="radio-down", bit_error_rate=2}]'],
     2, r"^error: faults.events\[0\].bit_error_rate: "),
    ("run faults until before at", "emu",
     RUN + ["--set", 'faults.events=[{at_s=5, until_s=1, target="radio-down", outage=true}]'],
     2, r"^error: faults.events\[0\].until_s: "),
    ("run faults unknown target", "emu",
     RUN + ["--set", 'faults.events=[{at_s=1, target="warp-drive", outage=true}]'],
     2, r"^error: faults.events\[0\].target: .*warp-drive"),
    ("run bench.truth", "emu", RUN + ["--set", 'bench.truth="cubic"'],
     2, r'^error: bench.truth: expected one of interpolated, held, got "cubic"$'),
    ("run bench.plant_step_s 0", "emu", RUN + ["--set", "bench.plant_step_s=0"],
     2, r"^error: bench.plant_step_s: must be >= 0.0001 and <= 1 s, got 0$"),
    ("run bench.plant_step_s 1e9", "emu", RUN + ["--set", "bench.plant_step_s=1e9"],
     2, r"^error: bench.plant_step_s: must be >= 0.0001 and <= 1 s, got 1e\+09$"),
    ("run bench.plant_step_s not whole cycles", "emu", RUN + ["--set", "bench.plant_step_s=0.0123"],
     2, r"^error: bench.plant_step_s: 0.0123 s is .* cycles .*whole number of cycles$"),
    ("run bench.peer_slice_s", "emu", RUN + ["--set", "bench.peer_slice_s=1e-9"],
     2, r"^error: bench.peer_slice_s: must be >= 0.0001 and <= 0.1 s, got 1e-09$"),
    ("run bench unknown key", "emu", RUN + ["--set", "bench.bogus=1"],
     2, r"^error: bench.bogus: unknown key"),
    ("run operator unknown command", "emu", RUN + ["--set", 'operator=[{at_s=1, command="fly"}]'],
     2, r"^error: operator\[0\].command: unknown command 'fly'"),
    ("run operator for the scripted peer", "emu", RUN + ["--peer", "scripted"],
     2, r"^error: operator: \[\[operator\]\] actions are the ground station's"),
    ("run script for the ground station", "emu", RUNC + ["--peer", "groundstation"],
     2, r"^error: script: \[\[script\]\] is the scripted peer's"),
    ("run script entry", "emu", RUNC + ["--set", "script=[{at_s=1}]"],
     2, r"^error: script\[0\].command: missing$"),
    ("run summary unknown key", "emu", RUN + ["--set", "summary.bogus=1"],
     2, r"^error: summary.bogus: unknown"),
    ("run gondola unknown key", "emu", RUN + ["--set", "gondola.bogus=1"],
     2, r"^error: gondola.bogus: unknown"),
    ("run gps unknown key", "emu", RUN + ["--set", "gps.bogus=1"],
     2, r"^error: gps.bogus: unknown"),
    ("run thrust is plant-only", "emu", RUN + ["--set", "thrust.motor1_n=1"],
     2, r"^error: thrust: is for `python -m plant simulate` only"),
    ("run radio fault rate", "emu", RUN + ["--set", "radio.faults.bit_error_rate=2"],
     2, r"^error: radio.faults.bit_error_rate: "),
    # -- the options ---------------------------------------------------------------------------
    ("run --gps missing", "emu", RUN + ["--gps", "{d}/nope.ubx"],
     2, r"^error: --gps .*nope.ubx: no such file or serial port$"),
    ("run --gps empty", "emu", RUN + ["--gps", "{i}/empty.ubx"],
     2, r"^error: --gps .*empty.ubx: the file is empty$"),
    ("run --gps not UBX", "emu", RUN + ["--gps", "{i}/noubx.bin"],
     2, r"^error: --gps .*noubx.bin: no UBX frame in its 3000 bytes"),
    ("run --vcd no folder", "emu", RUN + ["--vcd", "{d}/nope/x.vcd"],
     2, r"^error: --vcd .*x.vcd: no directory .*nope$"),
    ("run --vcd a folder", "emu", RUN + ["--vcd", "{d}/out"],
     2, r"^error: --vcd .*out: is a directory, not a file$"),
    ("run --vcd is the summary", "emu", RUN + ["--vcd", "{d}/out/summary.json"],
     2, r"^error: --vcd .*summary.json: is also the run's summary.json in --out$"),
    ("run --tap unknown stream", "emu", RUN + ["--tap", "bogus={d}/x.bin"],
     2, r"^error: --tap 'bogus=.*': unknown stream 'bogus' \(streams: radio-down, "),
    ("run --tap no file", "emu", RUN + ["--tap", "radio-down"],
     2, r"^error: --tap 'radio-down': "),
    ("run --tap no folder", "emu", RUN + ["--tap", "radio-down={d}/nope/x.bin"],
     2, r"^error: --tap radio-down=.*x.bin: no directory .*nope$"),
    ("run --tap is the summary", "emu", RUN + ["--tap", "radio-down={d}/out/summary.json"],
     2, r"^error: --tap radio-down=.*summary.json: is also the run's summary.json in --out$"),
    ("run --tap is the log", "emu", RUN + ["--tap", "radio-up={d}/out/flight.log"],
     2, r"^error: --tap radio-up=.*flight.log: is also the run's flight.log in --out$"),
    ("run --tap twice the same file", "emu",
     RUN + ["--tap", "radio-down={d}/a.bin", "--tap", "radio-up={d}/a.bin"],
     2, r"^error: --tap 'radio-up=.*a.bin': .*a.bin is already the file of --tap radio-down$"),
    ("run --tap in plots", "emu", RUN + ["--tap", "gps={d}/out/plots/gps.png"],
     2, r"^error: --tap gps=.*gps.png: is in --out's plots/, whose .png files are the run's$"),
    ("run --tap a folder", "emu", RUN + ["--tap", "camera={d}/out/plots"],
     2, r"^error: --tap camera=.*plots: is a directory, not a file$"),
    ("run --timeline a folder", "emu", RUN + ["--timeline", "{d}/out"],
     2, r"^error: --timeline .*out: is a directory, not a file$"),
    ("run --timeline is the VCD", "emu", RUN + ["--vcd", "{d}/x.json", "--timeline", "{d}/x.json"],
     2, r"^error: --timeline .*x.json: is also --vcd .*x.json's file$"),
    ("run --peer unknown", "emu", RUN + ["--peer", "bogus"],
     2, r"^error: --peer 'bogus': unknown peer \(known: auto, groundstation, scripted\)$"),
    ("run --plant unknown", "emu", RUN + ["--plant", "bogus"],
     2, r"^airship-emu run: argument --plant: invalid choice: 'bogus'"),
    ("run --out a file", "emu", ["run", "--scenario", S, "--out", "{i}/file.txt"],
     2, r"^error: --out .*file.txt: not a directory$"),
    ("run --out under a file", "emu", ["run", "--scenario", S, "--out", "{i}/file.txt/o"],
     2, r"^error: --out .*file.txt/o: cannot be made: .*file.txt is not a directory$"),
    ("run --out new, refused later", "emu",
     ["run", "--scenario", S, "--out", "{d}/new/deeper", "--set", "compass.i2c_address7=200"],
     2, r"^error: compass.i2c_address7: must be a 7-bit address, got 200$"),
    ("run --out new, a tap refused", "emu",
     ["run", "--scenario", S, "--out", "{d}/new", "--tap", "radio-down={d}/new/a.bin",
      "--set", "bench.truth=1"],
     2, r"^error: bench.truth: "),
    # -- --speed (item 2) ----------------------------------------------------------------------
    ("run --speed inf", "emu", RUN + ["--realtime", "--speed", "inf"], 2, "^error: " + SPEED + "inf$"),
    ("run --speed nan", "emu", RUN + ["--realtime", "--speed", "nan"], 2, "^error: " + SPEED + "nan$"),
    ("run --speed 0", "emu", RUN + ["--realtime", "--speed", "0"], 2, "^error: " + SPEED + "0$"),
    ("run --speed -1", "emu", RUN + ["--speed=-1"], 2, "^error: " + SPEED + "-1$"),
    ("run --speed 1e-9", "emu", RUN + ["--realtime", "--speed", "1e-9"], 2, "^error: " + SPEED + "1e-09$"),
    ("run --speed 1e9", "emu", RUN + ["--realtime", "--speed", "1e9"], 2, "^error: " + SPEED + "1e\\+09$"),
    ("run --speed fast", "emu", RUN + ["--speed", "fast"],
     2, r"^airship-emu run: argument --speed: invalid float value: 'fast' \(see --help\)$"),
    # -- durations and other bounds (item 8) ---------------------------------------------------
    ("run --duration 1e300", "emu", RUN + ["--duration", "1e300"], 2, "^error: --duration: " + DAY + r"1e\+300$"),
    ("run --duration 86401", "emu", RUN + ["--duration", "86401"], 2, "^error: --duration: " + DAY + "86401$"),
    ("run --duration 0", "emu", RUN + ["--duration", "0"], 2, "^error: --duration: " + DAY + "0$"),
    ("run --duration -5", "emu", RUN + ["--duration=-5"], 2, "^error: --duration: " + DAY + "-5$"),
    ("run --duration nan", "emu", RUN + ["--duration", "nan"], 2, "^error: --duration: " + DAY + "nan$"),
    ("run --duration inf", "emu", RUN + ["--duration", "inf"], 2, "^error: --duration: " + DAY + "inf$"),
    ("run --duration abc", "emu", RUN + ["--duration", "abc"],
     2, r"^airship-emu run: argument --duration: invalid float value: 'abc'"),
    ("run duration_s 1e15", "emu", ["run", "--scenario", S, "--out", "{d}/out", "--set", "duration_s=1e15"],
     2, "^error: duration_s: " + DAY + r"1e\+15$"),
    ("run duration_s 1e15 with --duration", "emu", RUN + ["--set", "duration_s=1e15"],
     2, "^error: duration_s: " + DAY + r"1e\+15$"),
    ("run duration_s 0", "emu", ["run", "--scenario", S, "--out", "{d}/out", "--set", "duration_s=0"],
     2, "^error: duration_s: " + DAY + "0$"),
    ("run duration_s a string", "emu", ["run", "--scenario", S, "--out", "{d}/out", "--set", 'duration_s="long"'],
     2, r'^error: duration_s: expected a number, got "long"$'),
    ("run radio.latency_s 1e9", "emu", RUN + ["--set", "radio.latency_s=1e9"], 2, "^error: radio." + LATENCY),
    ("run radio.latency_s -1", "emu", RUN + ["--set", "radio.latency_s=-1"], 2, "^error: radio." + LATENCY),
    ("run camera.latency_s 61", "emu", RUN + ["--set", "camera.latency_s=61"], 2, "^error: camera." + LATENCY),
    # -- the plant's sections (item 3: a wind of 1e300 is refused, no FloatingPointError) -------
    ("run wind 1e300", "emu", RUN + ["--set", "wind.speed_mps=1e300"], 2, "^error: " + WIND + r"1e\+300$"),
    ("run wind 1e6", "emu", RUN + ["--set", "wind.speed_mps=1e6"], 2, "^error: " + WIND),
    ("run wind negative", "emu", RUN + ["--set", "wind.speed_mps=-1"], 2, r"^error: wind.speed_mps: must be >= 0"),
    ("run wind nan", "emu", RUN + ["--set", "wind.speed_mps=nan"], 2, r"^error: wind.speed_mps: must be finite, got nan$"),
    ("run wind gust", "emu", RUN + ["--set", 'wind={model="gust", amplitude_mps=-500}'],
     2, r"^error: wind.amplitude_mps: must be within \+-113 m/s"),
    ("run wind model", "emu", RUN + ["--set", 'wind.model="hurricane"'],
     2, r'^error: wind.model: expected one of constant, .*got "hurricane"$'),
    ("run tether.length_m", "emu", RUN + ["--set", "tether.length_m=-1"], 2, r"^error: tether.length_m: must be > 0, got -1$"),
    ("run airship unknown key", "emu", RUN + ["--set", "airship.mass_kg=0"], 2, r"^error: airship.mass_kg: unknown key"),
    ("run airship.ballast_kg", "emu", RUN + ["--set", "airship.ballast_kg=-1"], 2, r"^error: airship.ballast_kg: "),
    ("run seed negative", "emu", RUN + ["--set", "seed=-3"], 2, r"^error: seed: expected an integer"),
    ("run --seed abc", "emu", RUN + ["--seed", "abc"], 2, r"^airship-emu run: argument --seed: invalid int value"),
    # -- the scenario and --set themselves ------------------------------------------------------
    ("run scenario unknown", "emu", ["run", "--scenario", "no-such", "--out", "{d}/out"],
     2, r"^error: scenario: no file or built-in scenario 'no-such' \(built-in: checkout, "),
    ("run scenario not TOML", "emu", ["run", "--scenario", "{i}/bad.toml", "--out", "{d}/out"],
     2, r"^error: scenario .*bad.toml: not valid TOML: Invalid value \(at line 1, column 14\)$"),
    ("run scenario not UTF-8", "emu", ["run", "--scenario", "{i}/latin1.toml", "--out", "{d}/out"],
     2, r"^error: scenario .*latin1.toml: not valid TOML: not UTF-8 text \(byte 18\)$"),
    ("run scenario binary", "emu", ["run", "--scenario", "{i}/binary.toml", "--out", "{d}/out"],
     2, r"^error: scenario .*binary.toml: not valid TOML: not UTF-8 text \(byte 128\)$"),
    ("run --set no =", "emu", RUN + ["--set", "bogus"], 2, r"^error: override 'bogus': expected section.key=value$"),
    ("run --set unknown section", "emu", RUN + ["--set", "nosuch.key=1"], 2, r"^error: nosuch: unknown section \(known: airship, "),
    ("run --set not a number", "emu", RUN + ["--set", "wind.speed_mps=[1"],
     2, r'^error: wind.speed_mps: expected a number, got "\[1"$'),
    ("run unknown option", "emu", RUN + ["--bogus"], 2, r"^airship-emu: unrecognized arguments: --bogus"),
    ("run no scenario", "emu", ["run", "--out", "{d}/out"],
     2, r"^airship-emu run: the following arguments are required: --scenario \(see --help\)$"),
    ("unknown command", "emu", ["fly"], 2, r"^airship-emu: argument command: invalid choice: 'fly'"),
    # -- airship-emu serve (a pty server; every refusal before a pty is opened) -----------------
    ("serve --speed inf", "emu", SERVE + ["--speed", "inf"], 2, "^error: " + SPEED + "inf$"),
    ("serve --speed 0", "emu", SERVE + ["--speed", "0"], 2, "^error: " + SPEED + "0$"),
    ("serve --speed 1e-9", "emu", SERVE + ["--speed", "1e-9"], 2, "^error: " + SPEED + "1e-09$"),
    ("serve --duration 1e300", "emu", SERVE + ["--duration", "1e300"], 2, "^error: --duration: " + DAY + r"1e\+300$"),
    ("serve compass.i2c_address7", "emu", SERVE + ["--set", "compass.i2c_address7=200"],
     2, r"^error: compass.i2c_address7: must be a 7-bit address, got 200$"),
    ("serve radio.latency_s", "emu", SERVE + ["--set", "radio.latency_s=1e9"], 2, "^error: radio." + LATENCY),
    ("serve bench.truth", "emu", SERVE + ["--set", 'bench.truth="x"'], 2, r"^error: bench.truth: "),
    ("serve --tap unknown stream", "emu", SERVE + ["--tap", "bogus=x"], 2, r"^error: --tap 'bogus=x': unknown stream"),
    ("serve --tap is the summary", "emu", SERVE + ["--tap", "radio-down={d}/out/summary.json"],
     2, r"^error: --tap radio-down=.*summary.json: is also the run's summary.json in --out$"),
    ("serve --vcd a folder", "emu", SERVE + ["--vcd", "{d}/out"], 2, r"^error: --vcd .*out: is a directory"),
    ("serve scenario unknown", "emu", ["serve", "--scenario", "no-such", "--out", "{d}/out"],
     2, r"^error: scenario: no file or built-in scenario 'no-such'"),
    ("serve --out a file", "emu", ["serve", "--scenario", S, "--out", "{i}/file.txt"],
     2, r"^error: --out .*file.txt: not a directory$"),
    ("serve --disconnect without --links", "emu", SERVE + ["--disconnect", "radio:20:30"],
     2, r"^error: --disconnect: needs --links DIR"),
    ("serve --disconnect unknown port", "emu", SERVE + ["--links", "{d}/links", "--disconnect", "gps:1"],
     2, r"^error: --disconnect gps:1: unknown port 'gps'"),
    ("serve --disconnect until before at", "emu", SERVE + ["--links", "{d}/links", "--disconnect", "radio:5:1"],
     2, r"^error: --disconnect radio:5:1: UNTIL_S must be after AT_S \(5 s\), got 1$"),
    ("serve --links a file", "emu", SERVE + ["--links", "{i}/file.txt"],
     2, r"^error: --links .*file.txt: not a directory$"),
    ("serve --links new, refused later", "emu", SERVE + ["--links", "{d}/links", "--set", "radio.latency_s=1e9"],
     2, "^error: radio." + LATENCY),
    # -- airship-emu sweep ---------------------------------------------------------------------
    ("sweep no spec", "emu", SWEEP, 2, r"^error: sweep: give a SPEC.toml or --builtin NAME"),
    ("sweep builtin unknown", "emu", SWEEP + ["--builtin", "no-such"], 2, r"^error: --builtin: no built-in spec 'no-such'"),
    ("sweep --workers 0", "emu", SWEEP[:-2] + ["--builtin", "actuator-envelope", "--workers", "0"],
     2, r"^error: --workers: must be >= 1, got 0$"),
    ("sweep spec missing", "emu", SWEEP + ["{d}/nope.toml"], 2, r"^error: spec .*nope.toml: cannot be read: No such file"),
    ("sweep spec not TOML", "emu", SWEEP + ["{i}/notoml.toml"], 2, r"^error: spec .*notoml.toml: not valid TOML"),
    ("sweep duration_s 1e15", "emu", SWEEP + ["{i}/day.toml"], 2, "^error: duration_s: " + DAY + r"1e\+15$"),
    ("sweep wind axis 1e300", "emu", SWEEP + ["{i}/wind.toml"],
     2, r'^error: axes."wind.speed_mps" = 1e\+300: ' + WIND + r"1e\+300$"),
    ("sweep latency axis 1e9", "emu", SWEEP + ["{i}/latency.toml"],
     2, r'^error: axes."radio.latency_s" = 1000000000.0: radio.' + LATENCY),
    # -- airship-emu faults (the fault campaign) -------------------------------------------------
    ("faults --jobs 0", "emu", FAULTS + ["--jobs", "0"], 2, r"^error: --jobs: must be >= 1, got 0$"),
    ("faults --duration 1e300", "emu", FAULTS + ["--duration", "1e300"], 2, "^error: --duration: " + DAY + r"1e\+300$"),
    ("faults --only unknown", "emu", FAULTS + ["--only", "bogus"],
     2, r"^error: --only: unknown target 'bogus' \(this board's targets: "),
    ("faults --matrix missing", "emu", FAULTS + ["--matrix", "{d}/nope.toml"],
     2, r"^error: --matrix .*nope.toml: No such file or directory$"),
    ("faults radio.latency_s", "emu", FAULTS + ["--set", "radio.latency_s=1e9"], 2, "^error: radio." + LATENCY),
    ("faults compass.i2c_address7", "emu", FAULTS + ["--set", "compass.i2c_address7=200"],
     2, r"^error: compass.i2c_address7: must be a 7-bit address, got 200$"),
    ("faults scenario unknown", "emu", FAULTS + ["--scenario", "no-such"],
     2, r"^error: scenario: no file or built-in scenario 'no-such'"),
    # -- python -m plant -----------------------------------------------------------------------
    ("plant --step 1e9", "plant", SIM + ["--step", "1e9"], 2, r"^error: --step: must be >= 0.0001 and <= 1 s, got 1e\+09$"),
    ("plant --step 0", "plant", SIM + ["--step", "0"], 2, r"^error: --step: must be >= 0.0001 and <= 1 s, got 0$"),
    ("plant --duration 1e300", "plant", SIM + ["--duration", "1e300"], 2, "^error: --duration: " + DAY + r"1e\+300$"),
    ("plant --rate 0", "plant", SIM + ["--rate", "0"], 2, r"^error: --rate: must be a finite number > 0, got 0$"),
    ("plant wind 1e300", "plant", SIM + ["--set", "wind.speed_mps=1e300"], 2, "^error: " + WIND + r"1e\+300$"),
    ("plant duration_s 1e15", "plant", SIM + ["--set", "duration_s=1e15"], 2, "^error: duration_s: " + DAY + r"1e\+15$"),
    ("plant scenario unknown", "plant", ["simulate", "--scenario", "no-such", "--csv", "{d}/sim.csv"],
     2, r"^error: scenario: no file or named scenario 'no-such'"),
    ("plant --set unknown", "plant", SIM + ["--set", "bogus.key=1"], 2, r"^error: bogus: unknown section"),
    ("plant --step abc", "plant", SIM + ["--step", "abc"],
     2, r"^python -m plant simulate: argument --step: invalid float value: 'abc' \(see --help\)$"),
    ("plant --csv a folder", "plant", ["simulate", "--scenario", "thesis-sim1", "--csv", "{d}/csv", "--duration", "1"],
     2, r"^error: .*/csv: Is a directory$"),
    ("plant serve --step 1e-9", "plant", ["serve", "--scenario", "thesis-sim1", "--step", "1e-9"],
     2, r"^error: --step: must be >= 0.0001 and <= 1 s, got 1e-09$"),
    ("plant serve scenario unknown", "plant", ["serve", "--scenario", "no-such"],
     2, r"^error: scenario: no file or named scenario 'no-such'"),
    ("plant unknown command", "plant", ["fly"], 2, r"^python -m plant: argument command: invalid choice: 'fly'"),
    # -- airship-gs ----------------------------------------------------------------------------
    ("gs --baud 0", "gs", GS + ["--baud", "0"], 2, r"^airship-gs: argument --baud: expected a positive number"),
    ("gs --radio bogus", "gs", ["--radio", "bogus://x", "--log", "{d}/out/flight.log"],
     2, r"^airship-gs: --radio bogus://x: invalid URL, protocol 'bogus' not known$"),
    ("gs --status-rate 1e9", "gs", GS + ["--status-rate", "1e9"],
     2, r"^airship-gs: argument --status-rate: expected a rate 0..100 Hz"),
    ("gs --status-rate nan", "gs", GS + ["--status-rate", "nan"],
     2, r"^airship-gs: argument --status-rate: expected a rate 0..100 Hz"),
    ("gs --script not UTF-8", "gs", GS + ["--script", "{i}/latin1.txt"],
     2, r"^airship-gs: --script .*latin1.txt: not UTF-8 text \(byte 0xe9 at offset 16\)$"),
    ("gs export missing log", "gs", ["export", "{d}/nope.log", "--csv", "{d}/csv"],
     2, r"^airship-gs export: cannot read .*nope.log: No such file or directory$"),
    ("gs export no --csv", "gs", ["export", "{d}/out/flight.log"],
     2, r"^airship-gs export: the following arguments are required: --csv \(see --help\)$"),
    ("gs plot no --out", "gs", ["plot", "{d}/out/flight.log"],
     2, r"^airship-gs plot: the following arguments are required: --out \(see --help\)$"),
    # -- python -m protocol --------------------------------------------------------------------
    ("protocol unknown kind", "protocol", ["decode", "bogus", "{d}/mcu.vcd"],
     2, r"^python -m protocol decode: argument kind: invalid choice: 'bogus'"),
    ("protocol missing file", "protocol", ["decode", "ubx", "{d}/nope.ubx"],
     2, r"^python -m protocol decode: cannot read .*nope.ubx: No such file or directory$"),
    ("protocol --direction for ubx", "protocol", ["decode", "ubx", "{i}/empty.ubx", "--direction", "up"],
     2, r"^python -m protocol decode: --direction applies to decode link only, not to decode ubx"),
    ("protocol no command", "protocol", [],
     2, r"^python -m protocol: the following arguments are required: command \(see --help\)$"),
]


def _main(command):
    if command == "emu":
        from firmware_emu.cli import main
    elif command == "plant":
        from plant.__main__ import main
    elif command == "gs":
        from groundstation.cli.main import main
    else:
        from protocol.cli import main
    return main


def _tree(root) -> dict:
    """Every file (path -> bytes) and folder (path -> None) under `root`."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames:
            out[os.path.relpath(os.path.join(dirpath, name), root)] = None
        for name in filenames:
            p = os.path.join(dirpath, name)
            with open(p, "rb") as f:
                out[os.path.relpath(p, root)] = f.read()
    return out


def test_the_table_has_at_least_100_cases_over_every_command():
    assert len(CASES) >= 100
    assert len({c[0] for c in CASES}) == len(CASES), "case ids are unique"
    assert {c[1] for c in CASES} == {"emu", "plant", "gs", "protocol"}
    emu = {c[2][0] for c in CASES if c[1] == "emu"}
    assert {"run", "serve", "sweep", "faults"} <= emu


@pytest.mark.parametrize("case, command, argv, status, line", CASES, ids=[c[0] for c in CASES])
def test_a_bad_input_is_one_line_and_loses_nothing(tmp_path, capsys, monkeypatch, case, command,
                                                   argv, status, line):
    d, i = tmp_path / "d", tmp_path / "in"
    for path, data in EARLIER.items():
        (d / path).parent.mkdir(parents=True, exist_ok=True)
        (d / path).write_bytes(data)
    i.mkdir()
    for name, data in INPUTS.items():
        (i / name).write_bytes(data)
    before = _tree(d)
    monkeypatch.chdir(d)        # (a relative default, e.g. sweep's out/sweep, lands here: checked)
    args = [a.replace("{d}", str(d)).replace("{i}", str(i)) for a in argv]
    try:
        rc = _main(command)(args)
    except SystemExit as e:     # argparse's usage errors
        rc = e.code
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1, err
    assert re.search(line, err[0]), err[0]
    assert rc == status, err[0]
    assert _tree(d) == before, "the earlier outputs are as they were, nothing added or removed"
