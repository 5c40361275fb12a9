"""`airship-emu serve --links DIR --disconnect radio:AT:UNTIL`: the radio pty hangs up and comes
back on virtual time, and a ground station that retries (groundstation's SerialLink, as
airship-gs uses it) sees the port go away and finds it again behind the same path. What is
asserted does not depend on how busy the machine is: the instants are virtual (the firmware's
tick in each packet), the counts are the bench's."""
import json
import os
import subprocess
import sys
import time

import pytest

from firmware_emu.bench.ends.port_disconnects import DisconnectSchedule, parse_disconnect
from groundstation.links.serial_link import SerialLink
from plant.config import ScenarioError
from protocol import link

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TICK_S = 0.02           # the firmware's Timer1 tick, one IMU packet each


def test_the_radio_pty_hangs_up_and_a_retrying_ground_station_finds_it_again(tmp_path):
    links = tmp_path / "ports"
    at_s, until_s, duration_s = 2.0, 4.0, 7.0
    serve = subprocess.Popen(
        [sys.executable, "-m", "firmware_emu", "serve", "--scenario", "checkout", "--speed", "2",
         "--duration", str(duration_s), "--out", str(tmp_path), "--links", str(links),
         "--disconnect", f"radio:{at_s:g}:{until_s:g}"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        paths = json.loads(serve.stdout.readline())
        assert os.path.realpath(links / "radio") == paths["radio"]
        port = SerialLink("radio", str(links / "radio"), reconnect_interval_s=0.05)
        parser = link.LinkParser("down")
        ticks_by_opening = []
        while serve.poll() is None:
            now = time.monotonic()
            data = port.read(now)
            while len(ticks_by_opening) < port.connects:    # a new opening: a fresh parser
                ticks_by_opening.append([])
                parser = link.LinkParser("down")
            for p in parser.feed(data):
                if p.name == "IMU":
                    ticks_by_opening[-1].append(p.fields["tick"])
            time.sleep(0.005)
        port.close()
        rc = serve.wait(timeout=30)
        err = serve.stderr.read()
    finally:
        if serve.poll() is None:
            serve.kill()
        serve.stdout.close()
        serve.stderr.close()
    assert rc == 0, err
    # opened, lost at the hang-up, opened again (and lost once more if serve's own closing at the
    # end was seen before it exited)
    assert port.connects == 2 and port.losses in (1, 2), (port.losses, port.connects)
    before, after = ticks_by_opening[0], ticks_by_opening[1]
    assert before and after
    # nothing sent while the cable was out arrives: the last packet before it was sent before
    # AT_S (within one 2 ms service slice and one packet's 3.3 ms on the line), the first one
    # after it at or after UNTIL_S (the ground station reopened within the 0.05 s retry, wall)
    assert max(before) * TICK_S <= at_s + 0.01, max(before) * TICK_S
    assert min(after) * TICK_S >= until_s - 0.01, min(after) * TICK_S
    summary = json.loads((tmp_path / "summary.json").read_text())
    radio = summary["ptys"]["radio"]
    assert radio["hangups"] == 1
    # the IMU packets alone are 50 a second of the 2 s: at least 100 packets' bytes were lost
    imu_bytes = link.IMU.frame_size
    assert radio["lost_while_down"] >= 100 * imu_bytes * 0.95, radio
    acted = summary["ptys"]["disconnects"]
    assert [(d["port"], d["state"], d["at_s"]) for d in acted] == [("radio", "down", at_s), ("radio", "up", until_s)]
    assert all(0 <= d["acted_s"] - d["at_s"] <= 0.005 for d in acted), acted    # within a slice
    assert not os.path.lexists(links / "radio"), "the link goes when serve stops"


@pytest.mark.parametrize("arg, message", [
    ("radio", "expected PORT:AT_S[:UNTIL_S]"),
    ("modem:1:2", "unknown port 'modem' (known: radio, camera)"),
    ("radio:x:2", "AT_S: expected a number of seconds, got 'x'"),
    ("radio:-1:2", "AT_S: expected a time >= 0 s"),
    ("radio:1:inf", "UNTIL_S: expected a time >= 0 s"),
    ("radio:3:2", "UNTIL_S must be after AT_S (3 s), got 2"),
    ("camera:1:2:3", "expected PORT:AT_S[:UNTIL_S]"),
])
def test_a_bad_disconnect_names_its_part(arg, message):
    with pytest.raises(ScenarioError) as e:
        parse_disconnect(arg)
    assert message in str(e.value) and str(e.value).startswith(f"--disconnect {arg}:")


def test_overlapping_windows_of_one_port_are_refused_and_the_schedule_runs_in_order():
    with pytest.raises(ScenarioError, match="radio: the windows from 1 s and from 2 s overlap"):
        DisconnectSchedule([parse_disconnect("radio:1:3"), parse_disconnect("radio:2:4")])
    with pytest.raises(ScenarioError, match="overlap"):
        DisconnectSchedule([parse_disconnect("radio:1"), parse_disconnect("radio:5:6")])
    s = DisconnectSchedule([parse_disconnect("camera:2:3"), parse_disconnect("radio:1:2"),
                            parse_disconnect("radio:2:2.5")])
    assert s.due(0.999) == []
    assert s.due(2.0) == [("radio", "down"), ("radio", "up"), ("camera", "down"), ("radio", "down")]
    assert s.due(10.0) == [("radio", "up"), ("camera", "up")]
    assert s.due(11.0) == []


def test_serve_refuses_disconnect_without_links_and_a_link_path_that_is_a_file(tmp_path):
    def serve(*args):
        return subprocess.run([sys.executable, "-m", "firmware_emu", "serve", "--scenario", "checkout",
                               "--duration", "1", *args], capture_output=True, text=True, cwd=ROOT,
                              timeout=120)
    r = serve("--disconnect", "radio:1:2")
    assert r.returncode == 2 and r.stderr.strip().splitlines() == [
        "error: --disconnect: needs --links DIR (a reopened pty gets a new path; the ground station "
        "opens DIR/radio or DIR/camera, which follow it)"]
    (tmp_path / "radio").write_text("mine")
    r = serve("--links", str(tmp_path))
    assert r.returncode == 2 and r.stderr.strip() == (
        f"error: --links {tmp_path}: {tmp_path / 'radio'} exists and is not a symlink (not replaced)")
    assert (tmp_path / "radio").read_text() == "mine"
