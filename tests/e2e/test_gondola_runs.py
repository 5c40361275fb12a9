"""The real gondola (devices + firmware) on the bench, through `airship-emu run`: determinism,
the plant over a pty, taps that other tools read, hardware-in-the-loop GPS replay, faults, and
the command line's errors."""
import json
import os
import signal
import subprocess
import sys
import threading
import time
import tty

import pytest
from pyubx2 import ERR_RAISE, UBXReader

from firmware_emu.cli import main
from firmware_emu.bench.ends.hil_gps import ubx_epochs
from firmware_emu.bench.outputs.summary import without_wall
from protocol import link

STREAMS = ("radio-down", "radio-down@gondola", "radio-up", "radio-up@ground", "gps", "camera")


def _run(tmp_path, name, *extra, scenario="checkout", duration="6"):
    out = tmp_path / name
    out.mkdir()
    taps = [f"--tap={s}={out / (s + '.bin')}" for s in STREAMS]
    rc = main(["run", "--scenario", scenario, "--duration", duration, "--out", str(out), "--quiet",
               *taps, *extra])
    assert rc == 0
    summary = json.loads((out / "summary.json").read_text())
    data = {s: (out / (s + ".bin")).read_bytes() for s in STREAMS}
    return summary, data


def _strip_paths(summary):
    s = without_wall(summary)
    s["scenario"] = dict(s["scenario"], file=None)
    return json.dumps(s, sort_keys=True)


def test_same_scenario_and_seed_give_byte_identical_taps_and_summary(tmp_path):
    s1, d1 = _run(tmp_path, "a")
    s2, d2 = _run(tmp_path, "b")
    assert d1 == d2
    assert _strip_paths(s1) == _strip_paths(s2)
    assert all(d1[s] for s in STREAMS), "every stream carried bytes"
    s3, d3 = _run(tmp_path, "c", "--seed", "2")
    assert d3["radio-down"] != d1["radio-down"], "another seed, other sensor noise"


def test_the_plant_over_a_pty_gives_the_same_bytes(tmp_path):
    s1, d1 = _run(tmp_path, "inprocess", duration="4")
    s2, d2 = _run(tmp_path, "pty", "--plant", "pty", duration="4")
    assert d1 == d2
    assert s2["plant"]["driver"] == "pty"
    assert s1["errors"] == s2["errors"] and s1["interrupts"] == s2["interrupts"]


def test_taps_parse_in_pyubx2_and_protocol_with_no_errors(tmp_path):
    summary, data = _run(tmp_path, "taps", "--set", "gps.time_to_first_fix_s=1")
    # ERR_RAISE: a bad checksum, length or message raises (the default, ERR_LOG, only logs it)
    msgs = [parsed for _, parsed in UBXReader(__import__("io").BytesIO(data["gps"]), protfilter=2,
                                              quitonerror=ERR_RAISE)]
    names = {m.identity for m in msgs}
    assert {"NAV-POSLLH", "NAV-VELNED", "NAV-SOL"} <= names
    # 4 Hz from the receiver's boot at 0.5 s: about 22 epochs of 3 messages in 6 s (the last may
    # still be on the line)
    assert 60 <= len(msgs) <= 70
    down = link.LinkParser("down")
    pk = down.feed(data["radio-down"]) + down.finish()
    assert down.stats["checksum_errors"] == down.stats["stop_errors"] == down.stats["length_errors"] == 0
    assert sum(p.name == "GPS" for p in pk) >= 15, "the firmware forwards the fixed epochs"
    assert summary["links"]["radio-down"]["peer"]["bad"] == 0


def test_the_summary_holds_the_command_contracts_figures(tmp_path):
    s, _ = _run(tmp_path, "s")
    assert s["simulated_s"] == 6.0 and s["wall_s"] > 0 and s["real_time_factor"] > 0
    for src in ("T1", "T2", "ADC", "U1RX", "U2RX", "IC1", "PWM", "MI2C"):
        row = s["interrupts"][src]
        assert row["count"] > 0 and row["latency_max_cycles"] >= row["latency_p99_cycles"] >= 4
        assert row["max_nesting"] >= 1 and 0 < row["cpu_load"] < 1
    assert s["interrupts"]["T1"]["count"] == 299, "T1 every 20 ms from the configuration at ~0 s"
    assert s["overruns"]["uart1_oerr"] == s["overruns"]["uart2_oerr"] == 0
    assert s["links"]["radio-up"]["firmware"]["bad"] == 0
    assert s["links"]["gps"]["monitor"]["bad"] == 0
    assert 0 < s["cpu"]["load"] < 0.2


def test_a_recorded_gps_stream_replays_into_uart2(tmp_path):
    _, d = _run(tmp_path, "record", "--set", "gps.time_to_first_fix_s=1")
    log = tmp_path / "gps.ubx"
    log.write_bytes(d["gps"])
    s, d2 = _run(tmp_path, "replay", "--gps", str(log))
    assert s["gps_source"]["kind"] == "replay" and s["gps_source"]["epochs_sent"] >= 20
    # the replay starts at t = 0 instead of the receiver's first epoch: same bytes, other times
    assert d2["gps"] == d["gps"][:len(d2["gps"])]
    assert s["links"]["gps"]["firmware"]["bad"] == 0
    assert s["links"]["radio-down"]["peer"]["messages"].get("GPS", 0) >= 15


def test_a_live_receiver_on_a_pty_feeds_uart2_in_a_realtime_run(tmp_path):
    """--gps PORT in `run --realtime`: the bench reads the port at every pacer slice. The
    'receiver' is a thread writing a recorded stream's epochs into a pty's master, one every
    50 ms (about 3 kB/s, half of 57600 baud), cycling through the log."""
    _, rec = _run(tmp_path, "record", "--set", "gps.time_to_first_fix_s=1")
    epochs = [b for _, b in ubx_epochs(rec["gps"])]
    master, slave = os.openpty()
    tty.setraw(slave)
    os.set_blocking(master, False)
    stop = threading.Event()

    def receiver():
        i = 0
        while not stop.wait(0.05):
            try:
                os.write(master, epochs[i % len(epochs)])
            except BlockingIOError:     # nobody reads the slave: a real line loses the bytes
                pass
            i += 1
    feeder = threading.Thread(target=receiver, daemon=True)
    feeder.start()
    try:
        s, d = _run(tmp_path, "live", "--realtime", "--gps", os.ttyname(slave), duration="2")
    finally:
        stop.set()
        feeder.join(timeout=5)
        os.close(master)
        os.close(slave)
    src = s["gps_source"]
    assert src["kind"] == "serial" and src["bytes_in"] > 0, src
    # what UART2 received is the receiver's bytes unchanged, in order (the first epochs written
    # before the bench opened the port are flushed by the open, as on a real port)
    assert d["gps"] and d["gps"] in b"".join(epochs) * 60
    assert s["links"]["gps"]["monitor"]["good"] > 0 and s["links"]["gps"]["monitor"]["bad"] == 0
    assert s["links"]["gps"]["firmware"]["good"] > 0 and s["links"]["gps"]["firmware"]["bad"] == 0
    assert s["links"]["radio-down"]["peer"]["messages"].get("GPS", 0) > 0, "forwarded to the ground"


def test_radio_bit_errors_are_counted_and_never_acted_on(tmp_path):
    f = tmp_path / "noisy.toml"
    f.write_text(open(__import__("firmware_emu.bench.kernel.scenario", fromlist=["x"]).scenario_file("checkout")).read()
                 + "\n[faults]\n[[faults.events]]\nat_s = 4.0\nuntil_s = 8.0\ntarget = \"radio-up\"\n"
                 "bit_error_rate = 0.01\n[[faults.events]]\nat_s = 2.0\ntarget = \"radio-down\"\n"
                 "bit_error_rate = 0.002\n")
    s, d = _run(tmp_path, "noisy", scenario=str(f), duration="10")
    down = s["links"]["radio-down"]["peer"]
    assert down["bad"] > 0 and down["good"] > 300, "corrupt packets are counted, the rest arrive"
    assert s["board"]["radio-up"]["bits_flipped"] > 0
    fw = s["board"]["firmware"]
    assert fw["cmd_bad"] > 0, "the firmware rejected the damaged commands"
    # every MOTORS the firmware accepted was one the peer sent: the applied commands are the
    # script's values only (0 or +-300 per mille)
    applied = {(p.fields["motor1_permille"], p.fields["motor2_permille"])
               for p in link.LinkParser("down").feed(d["radio-down@gondola"]) if p.name == "IMU"}
    assert applied <= {(0, 0), (300, 0)}


@pytest.mark.parametrize("args, message", [
    (["--scenario", "nope"], "error: scenario: no file or built-in scenario 'nope'"),
    (["--scenario", "checkout", "--set", "tether.length_m=-3"], "error: tether.length_m: must be > 0, got -3"),
    (["--scenario", "checkout", "--set", "gondola.motor_timeout_ms=\"soon\""],
     'error: gondola.motor_timeout_ms: expected an integer, got "soon"'),
    (["--scenario", "checkout", "--set", "sensors.gyro.noise_dps=\"low\""], "error: sensors.gyro.noise_dps: expected a number"),
    (["--scenario", "checkout", "--set", "bench.truth=\"cubic\""], "error: bench.truth: expected one of"),
    (["--scenario", "checkout", "--tap", "nowhere"], "error: --tap 'nowhere': expected STREAM=FILE"),
    (["--scenario", "checkout", "--gps", "loop://"], "error: --gps loop://: a live receiver needs --realtime"),
    (["--scenario", "checkout", "--gps", "/nonexistent.ubx"], "error: --gps /nonexistent.ubx: no such file or serial port"),
    (["--scenario", "checkout", "--gps", "/dev/ttyNOPE", "--realtime"],
     "error: --gps /dev/ttyNOPE: no such file or serial port"),
    (["--scenario", "checkout", "--tap", "radio-down=same.bin", "--tap", "camera=./same.bin"],
     "error: --tap 'camera=./same.bin': ./same.bin is already the file of --tap radio-down"),
])
def test_a_bad_run_prints_one_line_naming_the_field_and_exits_2(tmp_path, args, message):
    r = subprocess.run([sys.executable, "-m", "firmware_emu", "run", *args, "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=60, cwd=tmp_path)    # (relative taps)
    assert r.returncode == 2
    assert r.stderr.strip().startswith(message), r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("content, problem", [
    (b"", "the file is empty"),
    # 3000 bytes without a 0xB5 (UBX's first sync byte): no frame can start anywhere
    (bytes(i % 0xB5 for i in range(3000)), "no UBX frame in its 3000 bytes (not a u-blox binary log?)"),
])
def test_a_gps_file_without_ubx_frames_is_refused_in_one_line(tmp_path, capsys, content, problem):
    f = tmp_path / "not.ubx"
    f.write_bytes(content)
    assert main(["run", "--scenario", "checkout", "--gps", str(f), "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err.strip().splitlines() == [f"error: --gps {f}: {problem}"]
    assert not (tmp_path / "o" / "summary.json").exists()


def test_a_realtime_run_gives_the_bytes_of_a_fast_run(tmp_path):
    # locked to the wall clock at 3x (the emulator keeps up on this machine); even if the host
    # lagged, the in-process peer is fed on the virtual 10 ms grid, so the bytes cannot differ
    s1, d1 = _run(tmp_path, "fast", duration="2")
    s2, d2 = _run(tmp_path, "paced", "--realtime", "--speed", "3", duration="2")
    assert d1 == d2
    assert s2["mode"] == "realtime" and s2["pacer"]["speed"] == 3.0
    assert s2["wall_s"] >= 2.0 / 3.0 * 0.95, "it waited for the wall clock (5 % for timer slack)"


def _signal_a_run(args, send):
    """`airship-emu run ARGS --duration 600` in its own session, `send(process)` once it has
    said it is running (its stderr line), however long the start-up took; (status, out, err)."""
    p = subprocess.Popen([sys.executable, "-m", "firmware_emu", "run", "--duration", "600", *args],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         start_new_session=True)
    try:
        ready = p.stderr.readline()         # blocks until the run has begun (or the process ended)
        assert "running 600 s of virtual time (fast); Ctrl-C stops the run" in ready, ready
        time.sleep(0.5)     # into the run; how far it got does not matter (any 0 <= t < 600 s)
        send(p)
        out, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    return p.returncode, out, err


@pytest.mark.parametrize("plant", ["inprocess", "pty"])
def test_ctrl_c_stops_a_fast_run_and_still_writes_its_summary(tmp_path, plant):
    """As a terminal's Ctrl-C: SIGINT to the whole process group."""
    rc, out, err = _signal_a_run(["--scenario", "checkout", "--out", str(tmp_path), "--plant", plant],
                                 lambda p: os.killpg(p.pid, signal.SIGINT))
    assert rc == 0, err
    assert err == "", "no traceback, nothing but the readiness line"
    assert "checkout:" in out and "simulated" in out, "the terminal summary was printed"
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["interrupted"] is True and 0 <= s["simulated_s"] < 600
    assert s["plant"]["driver"] == plant


def test_sigterm_stops_a_run_as_ctrl_c_does_and_the_log_is_whole(tmp_path):
    """Item 7: SIGTERM (what a service manager or `kill` sends) to the process alone, once the
    run has begun: the outputs of what ran are written, exit 0, and the flight log reads to its
    end, no record cut off."""
    from protocol.log import read_log
    rc, out, err = _signal_a_run(["--scenario", "thesis-heading-step-50", "--out", str(tmp_path),
                                  "--no-plots"], lambda p: p.send_signal(signal.SIGTERM))
    assert rc == 0, err
    assert err == "", "no traceback, nothing but the readiness line"
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["interrupted"] is True and 0 <= s["simulated_s"] < 600
    records, report = read_log(tmp_path / "flight.log")
    assert report["header"] == "ok" and report["tail_bytes"] == 0 and report["gaps"] == []
    assert report["checksum_errors"] == 0 and report["length_errors"] == 0
    assert records and records[-1].t_us <= s["simulated_s"] * 1e6 + 1
    assert (tmp_path / "imu.csv").stat().st_size > 0 and (tmp_path / "truth.csv").stat().st_size > 0
    assert not [f for f in os.listdir(tmp_path) if f.endswith(".partial")]


def test_sigterm_before_the_run_has_begun_prints_one_line_and_exits_143(tmp_path, monkeypatch, capsys):
    # what cli.py's SIGTERM handler raises while the bench is still being built (the handler
    # itself is exercised by the subprocess above once the run's own is in place)
    import firmware_emu.bench.kernel.build as build_module
    from firmware_emu.cli import Terminated

    def terminated_build(*args, **kwargs):
        raise Terminated
    monkeypatch.setattr(build_module, "Bench", terminated_build)
    assert main(["run", "--scenario", "checkout", "--out", str(tmp_path / "o")]) == 143
    assert capsys.readouterr().err.strip().splitlines() == ["airship-emu: terminated before the run began"]
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("plant", ["inprocess", "pty"])
def test_a_plant_that_diverges_is_one_line_exit_3_after_the_outputs(tmp_path, capsys, plant):
    """Item 3: values within their bounds that a 1 s step cannot fly (a 100 m/s wind): the run
    ends at the first sample past the speed of sound (plant/divergence.py), before the devices
    fed from it see an absurd speed, and says so in one line after writing what ran."""
    out = tmp_path / "o"
    rc = main(["run", "--scenario", "checkout", "--duration", "10", "--out", str(out), "--quiet",
               "--plant", plant, "--set", "bench.plant_step_s=1", "--set", "wind.speed_mps=100"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 3
    assert err == ["error: plant diverged at t = 1.000 s with a 1 s step; reduce bench.plant_step_s "
                   "(every named scenario is stable up to 0.45 s, docs/plant.md); the outputs hold "
                   "the flight before t = 1.000 s"]
    s = json.loads((out / "summary.json").read_text())
    assert s["error"].startswith("plant diverged at t = 1.000 s") and s["simulated_s"] < 1.0 + 1e-9
    assert (out / "truth.csv").exists()


def test_ctrl_c_before_the_run_has_begun_prints_one_line_and_exits_130(tmp_path, monkeypatch, capsys):
    # the KeyboardInterrupt a Ctrl-C raises while the bench is still being built (or numpy is
    # still loading): no handler of the run's is in place yet
    import firmware_emu.bench.kernel.build as build_module

    def interrupted_build(*args, **kwargs):
        raise KeyboardInterrupt
    monkeypatch.setattr(build_module, "Bench", interrupted_build)
    assert main(["run", "--scenario", "checkout", "--out", str(tmp_path / "o")]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["airship-emu: interrupted before the run began"]
    assert not (tmp_path / "o" / "summary.json").exists()


def test_a_plant_that_dies_mid_run_gives_one_error_line_exit_1_and_the_summary_of_what_ran(tmp_path):
    p = subprocess.Popen([sys.executable, "-m", "firmware_emu", "run", "--scenario", "checkout",
                          "--duration", "600", "--out", str(tmp_path), "--plant", "pty"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        ready = p.stderr.readline()         # the plant server is up and being stepped
        assert "Ctrl-C stops the run" in ready, ready
        with open(f"/proc/{p.pid}/task/{p.pid}/children") as f:
            (plant_pid,) = [int(c) for c in f.read().split()]     # the only child: the server
        os.kill(plant_pid, signal.SIGKILL)
        out, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    assert p.returncode == 1, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: plant link: "), err       # no traceback
    assert lines[0].endswith("(python -m plant serve was killed by signal 9)"), err
    assert "checkout:" in out, "the terminal summary was printed"
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["error"] == lines[0][len("error: "):]
    assert 0 <= s["simulated_s"] < 600 and s["interrupted"] is False      # however far it got
    assert (tmp_path / "truth.csv").exists()


def test_an_artificially_slow_isr_overruns_uart2_and_the_summary_counts_it(tmp_path):
    # T1 (priority 3) made 20000 cycles (2.7 ms) slower holds off U2RX (priority 2) for longer
    # than UART2's 4-word FIFO + shift register last at 57600 (5 x 1280 cycles): bytes are lost
    s, _ = _run(tmp_path, "slow", "--set", 'gondola.slow_routine="T1"',
                "--set", "gondola.slow_routine_cycles=20000", duration="4")
    assert s["overruns"]["uart2_oerr"] > 0
    assert s["interrupts"]["U2RX"]["uart_oerr"] == s["overruns"]["uart2_oerr"]
    assert s["links"]["gps"]["firmware"]["uart_overruns"] > 0, "the firmware reports it in the IMU packet"
    fast, _ = _run(tmp_path, "normal", duration="4")
    assert fast["overruns"]["uart2_oerr"] == 0 and fast["interrupts"]["U2RX"]["uart_oerr"] == 0
