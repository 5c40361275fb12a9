"""The lockstep: thrust sampled at each step instant and held over the step, truth one step
ahead; the plant link (python -m plant serve) answering exactly as the in-process plant."""
import json
import os
import subprocess
import sys

import pytest

from firmware_emu.bench.kernel.lockstep import Lockstep, step_cycles_for
from firmware_emu.bench.ends.plant_driver import InProcessPlant, PlantLinkClient, PlantLinkError, PtyPlant
from firmware_emu.bench.kernel.scenario import load_scenario
from firmware_emu.bench.kernel.truth_feed import TruthFeed
from firmware_emu.mcu.scheduler import Scheduler
from plant import Plant
from plant.serve import PlantServer
from protocol import plantlink

FCY = 7_372_800


class RecordingPlant:
    """Records each STEP; answers with a Truth stamped at the target."""

    def __init__(self, scenario):
        self.inner = InProcessPlant(scenario, 0.02)
        self.calls = []

    def step(self, t, m1, m2):
        self.calls.append((t, m1, m2))
        return self.inner.step(t, m1, m2)


def test_step_is_a_whole_number_of_cycles():
    assert step_cycles_for(0.02, FCY) == 147456
    with pytest.raises(ValueError, match="bench.plant_step_s: .* whole number of cycles"):
        step_cycles_for(0.0201234567, FCY)


def test_thrust_is_sampled_at_each_step_instant_and_the_plant_runs_one_step_ahead():
    sched = Scheduler(FCY)
    plant = RecordingPlant(load_scenario("checkout"))
    asked = []

    def thrust(t):
        asked.append((sched.now, t))
        return (t, -t)        # a thrust that names the instant it was sampled at

    ls = Lockstep(sched, FCY, plant, 0.02, TruthFeed(), thrust)
    ls.start()
    # at start: truth(0), then the first interval with the thrust of t = 0
    assert plant.calls == [(0.0, 0.0, 0.0), (0.02, 0.0, -0.0)]
    assert ls.feed.newest.t_s == 0.02
    sched.run_until(147456 * 3)
    assert [c for c, _ in asked] == [0, 147456, 294912, 442368], "sampled at the step events"
    assert plant.calls[2:] == [(0.04, 0.02, -0.02), (0.06, 0.04, -0.04), (0.08, 0.06, -0.06)]
    # while the MCU is inside [t_k, t_k+1] the truth at t_k+1 is known
    assert ls.feed.newest.t_s == pytest.approx(0.08, abs=1e-12)


def test_recorders_see_each_plant_sample_once_in_order():
    sched = Scheduler(FCY)
    seen = []
    ls = Lockstep(sched, FCY, InProcessPlant(load_scenario("checkout"), 0.02), 0.02, TruthFeed(),
                  lambda t: (0.0, 0.0))
    ls.recorders.append(lambda tr: seen.append(tr.t_s))
    ls.start()
    sched.run_until(147456 * 5)
    assert seen == pytest.approx([0.0, 0.02, 0.04, 0.06, 0.08, 0.1], abs=1e-12)


def _server():
    s = load_scenario("checkout")
    p = InProcessPlant(s, 0.02).plant
    return PlantServer(p, 1234)


def _frames(data):
    parser = plantlink.PlantLinkParser()
    return parser.feed(data)


@pytest.mark.parametrize("request_bytes, error", [
    (plantlink.encode_step(1, 0, 0.0, 0.0), "STEP before HELLO"),
    (plantlink.encode_hello(1, 1234) + plantlink.encode_step(2, 0, 0.0, 0.0), "STEP seq 2: expected 1"),
    (plantlink.encode_hello(1, 1234) + plantlink.encode_step(1, 30001, 0.0, 0.0), "not on the plant's 0.02 s step grid"),
    (plantlink.encode_hello(1, 1234) + plantlink.encode_step(1, 0, float("nan"), 0.0), "thrusts must be finite"),
    (plantlink.encode_hello(2, 1234), "version 2 not supported"),
    (plantlink.encode_hello(1, 4321), "scenario mismatch"),
    (plantlink.encode_hello(1, 4321) + plantlink.encode_step(1, 0, 0.0, 0.0), "scenario mismatch"),
    (plantlink.encode_truth(1, 0, {n: (0.0, 0.0, 0.0) if n in plantlink.TRUTH_VECTORS else 0.0
                                   for n in plantlink.TRUTH_FIELDS}), "unexpected TRUTH"),
])
def test_plant_server_answers_a_bad_request_with_an_error_saying_why(request_bytes, error):
    frames = _frames(_server().feed(request_bytes))
    assert frames[-1].name == "ERROR"
    assert error in frames[-1].fields["text"]


def test_plant_server_refuses_to_go_back_in_time():
    srv = _server()
    srv.feed(plantlink.encode_hello(1, 1234) + plantlink.encode_step(1, 40000, 0.0, 0.0))
    f = _frames(srv.feed(plantlink.encode_step(2, 20000, 0.0, 0.0)))[0]
    assert f.name == "ERROR" and "before the plant's time" in f.fields["text"]


def _serve_over_stdio(s):
    """`python -m plant serve` on the scenario's file, seed and a 0.02 s step, over stdio pipes."""
    return subprocess.Popen([sys.executable, "-m", "plant", "serve", "--scenario", str(s.path),
                             "--seed", str(s.seed), "--step", "0.02"],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE)


def test_plant_link_over_stdio_gives_the_in_process_trajectory_bit_for_bit():
    s = load_scenario("checkout")
    proc = _serve_over_stdio(s)
    try:
        client = PlantLinkClient(proc.stdout.fileno(), proc.stdin.fileno(), s.source_crc32, timeout_s=20)
        local = InProcessPlant(s, 0.02)
        for k in range(200):
            thrust = (0.5 * (k % 7) / 7, -0.3 * (k % 5) / 5)
            assert client.step(k * 0.02, *thrust) == local.step(k * 0.02, *thrust), k
    finally:
        proc.stdin.close()
        assert proc.wait(timeout=10) == 0, "the server exits cleanly at end of input"
        proc.stdout.close()


def test_a_plant_that_died_between_steps_is_a_plant_link_error_not_an_os_error():
    # Killed after a TRUTH, the plant is gone when the next STEP is written: the write fails
    # (EPIPE here, EIO on a pty), which must be the link's error, so that `run` writes what ran
    # and says one line (exit 1), not a usage error reading ': Input/output error' (exit 2).
    s = load_scenario("checkout")
    proc = _serve_over_stdio(s)
    try:
        client = PlantLinkClient(proc.stdout.fileno(), proc.stdin.fileno(), s.source_crc32, timeout_s=20)
        client.step(0.02, 0.0, 0.0)
        proc.kill()
        proc.wait(timeout=10)
        with pytest.raises(PlantLinkError, match="plant link: (write failed|the plant closed)"):
            client.step(0.04, 0.0, 0.0)      # no reader left: the write fails at once
    finally:
        proc.stdin.close()
        proc.stdout.close()


def test_pty_plant_gives_the_in_process_trajectory_and_the_server_exits_on_hangup():
    s = load_scenario("checkout", ["wind.speed_mps=2.5"])
    remote = PtyPlant(s, 0.02)
    local = InProcessPlant(s, 0.02)
    try:
        for k in range(100):
            assert remote.step(k * 0.02, 1.0, 0.8) == local.step(k * 0.02, 1.0, 0.8)
    finally:
        remote.close()
    assert remote.proc.returncode == 0


def test_the_pty_plant_runs_in_its_own_process_group_so_a_terminal_ctrl_c_spares_it():
    # a terminal's Ctrl-C signals its foreground process group: the plant must not die under a
    # run that is still stepping it (the bench stops, then hangs up the link)
    remote = PtyPlant(load_scenario("checkout"), 0.02)
    try:
        assert os.getpgid(remote.proc.pid) == remote.proc.pid != os.getpgrp()
    finally:
        remote.close()
    assert remote.proc.returncode == 0


def test_a_plant_started_on_another_scenario_is_refused(tmp_path):
    s = load_scenario("checkout")
    proc = subprocess.Popen([sys.executable, "-m", "plant", "serve", "--scenario", str(s.path)],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE)
    try:
        with pytest.raises(RuntimeError, match="plant: scenario mismatch: the client's file has CRC-32"):
            PlantLinkClient(proc.stdout.fileno(), proc.stdin.fileno(), s.source_crc32 ^ 1, timeout_s=20)
        assert proc.wait(timeout=10) == 1, "the plant stops after refusing the HELLO"
    finally:
        proc.stdin.close()
        proc.wait(timeout=10)
        proc.stdout.close()


def test_plant_serve_with_a_bad_scenario_exits_2_naming_the_field(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text("[tether]\nlength_m = -3\n")
    r = subprocess.run([sys.executable, "-m", "plant", "serve", "--pty", "--scenario", str(f)],
                       capture_output=True, text=True, timeout=30)
    assert r.returncode == 2
    assert r.stderr.strip() == "error: tether.length_m: must be > 0, got -3"
    assert r.stdout == "", "no pty path is printed for a scenario that cannot run"


def test_plant_serve_pty_prints_one_json_line_with_the_path():
    s = load_scenario("checkout")
    proc = subprocess.Popen([sys.executable, "-m", "plant", "serve", "--pty", "--scenario", str(s.path)],
                            stdout=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        path = json.loads(line)["plant"]
        assert os.path.exists(path) and path.startswith("/dev/pts/")
    finally:
        proc.terminate()
        assert proc.wait(timeout=10) == 0, "SIGTERM is a clean exit"
        proc.stdout.close()


def test_plant_driver_step_matches_plant_advance():
    """The in-process driver is the plant itself: same grid, same numbers."""
    s = load_scenario("checkout")
    d = InProcessPlant(s, 0.02)
    ref = Plant(d.plant.params, d.plant.wind, d.plant.initial, step_s=0.02)
    for k in range(1, 50):
        ref.set_thrust(0.7, 0.1)
        ref.advance_to(k * 0.02)
        assert d.step(k * 0.02, 0.7, 0.1).position_ned_m == ref.truth().position_ned_m
