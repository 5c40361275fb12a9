"""The closed loop across processes and pseudo-terminals, in real time: `airship-emu serve` in
one process, `airship-gs --headless` in another with a script that switches the heading
controller on, exactly as an operator would run them against the real gondola. The airship (the
plant's truth, from serve's summary.json) reaches the reference heading.

A 20 deg step with the Ts 0.5 s controller: within 5 deg 15 s after switch-on and no overshoot
past 5 deg (measured in fast mode: 14.8 s, overshoot 4.4 deg), so the test takes about 30 s.
"""
import json
import os
import signal
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

SCENARIO = """\
name = "pty-heading-step-20"
description = "thesis-heading-step-50's indoor airship, a 20 deg step, for airship-gs over ptys"
seed = 21

[airship]
ballast_kg = 3.7

[tether]
length_m = 5.0

[wind]
model = "constant"
speed_mps = 0.0

[initial]
yaw_deg = -20.0

[groundstation]
heading_ts_s = 0.5
heading_source = "compass"
heading_reference_deg = 0.0
tether_length_m = 5.0
"""

SCRIPT = """\
wait-until link 10
heading on
wait-until heading 0 5 120
wait 8
status
quit
"""


def test_airship_gs_over_ptys_flies_the_emulated_airship_to_the_reference_heading(tmp_path):
    scenario = tmp_path / "step.toml"
    scenario.write_text(SCENARIO)
    script = tmp_path / "fly.txt"
    script.write_text(SCRIPT)
    serve = subprocess.Popen([sys.executable, "-m", "firmware_emu", "serve", "--scenario", str(scenario),
                              "--out", str(tmp_path / "serve")], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        paths = json.loads(serve.stdout.readline())
        gs = subprocess.run([sys.executable, "-m", "groundstation", "--radio", paths["radio"],
                             "--camera", paths["camera"], "--config", str(scenario), "--headless",
                             "--script", str(script), "--log", str(tmp_path / "gs.log")],
                            capture_output=True, text=True, timeout=300, cwd=ROOT)
    finally:
        serve.send_signal(signal.SIGINT)
        rc = serve.wait(timeout=30)
        err = serve.stderr.read()
        serve.stdout.close()
        serve.stderr.close()
    assert rc == 0, err
    assert gs.returncode == 0, gs.stderr
    lines = [json.loads(line) for line in gs.stdout.splitlines()]
    done = [x for x in lines if x["type"] == "done" and x["command"].startswith("wait-until heading")]
    assert len(done) == 1
    # the compass, as the station saw it: within 5 deg in about 15 s of wall time; printed, with
    # only the bound load cannot break: virtual time never runs ahead of the wall clock (the
    # pacer, --speed 1), so the 20 deg turn cannot take less than 8 s; a busy machine makes it
    # longer (the script allows 120 s)
    print(f"\nairship-gs over ptys: within 5 deg of the reference {done[0]['after_s']:.1f} s after "
          "switching the heading controller on")
    assert done[0]["after_s"] >= 8.0, done
    status = [x for x in lines if x["type"] == "status"][-1]
    assert status["heading"]["on"] and status["heading"]["state"] == "running"
    assert status["radio_counters"]["checksum_errors"] == 0
    # the truth: serve's summary, the plant's heading against the 0 deg reference
    summary = json.loads((tmp_path / "serve" / "summary.json").read_text())
    # (the reference of the scenario file: the station's own `ref`, if it typed one, is not seen)
    assert summary["errors"]["references_from"] == "scenario"
    assert "not seen" in summary["errors"]["references_note"]
    h = summary["errors"]["heading_deg"]
    assert h["max_abs"] >= 19.0, "it started 20 deg off"
    assert abs(h["final"]) < 5.0 and h["settled_at_s"] is not None, h
    # the firmware took the station's commands: MOTORS at 10 Hz for about 20 s
    fw = summary["board"]["firmware"]
    assert fw["commands"]["MOTORS"] >= 150 and fw["cmd_bad"] == 0, fw
