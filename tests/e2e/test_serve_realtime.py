"""Real time over pseudo-terminals: `airship-emu serve` in a subprocess, a pyserial peer in
another; IMU packets arrive without loss or damage (their rate and jitter are printed), commands
written to the pty reach the firmware, the peer can close and reopen the port, SIGINT ends the
bench cleanly with its summary. Nothing asserted depends on how busy the machine is."""
import json
import os
import signal
import statistics
import subprocess
import sys
import time

import serial

from protocol import camera

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def test_serve_over_ptys_in_real_time(tmp_path):
    serve = subprocess.Popen([sys.executable, "-m", "firmware_emu", "serve", "--scenario", "checkout",
                              "--out", str(tmp_path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, cwd=ROOT)
    try:
        line = serve.stdout.readline()
        paths = json.loads(line)
        assert set(paths) == {"radio", "camera"}
        peer = subprocess.Popen([sys.executable, os.path.join(HERE, "pty_peer.py"), paths["radio"], "4.0"],
                                stdout=subprocess.PIPE, text=True)
        cam = serial.Serial(paths["camera"], 115200, timeout=0.1)
        got = bytearray()
        deadline = time.monotonic() + 1.0
        while time.monotonic() < deadline:
            got += cam.read(4096)
        cam.close()
        out, _ = peer.communicate(timeout=30)
    finally:
        serve.send_signal(signal.SIGINT)
        rc = serve.wait(timeout=30)
        err = serve.stderr.read()
        serve.stdout.close()
        serve.stderr.close()
    assert rc == 0, err
    seen = json.loads(out)

    # the camera line carries TRACK packets too (how many in the second it was read depends on
    # how busy the machine is: printed below, not asserted)
    tracks = camera.CameraParser().feed(bytes(got))
    assert tracks, "TRACK packets arrived"

    # IMU arrivals after the first half second (start-up and stale bytes left behind)
    t = [a for a in seen["arrivals"] if a >= 0.5]
    # not across the reopen (pyserial flushes the input when it opens a port, as on a real one)
    gaps = [b - a for a, b in zip(t, t[1:]) if b - a < 0.25]
    rate_hz = len(gaps) / sum(gaps)
    jitter_ms = [abs(g - 0.02) * 1000 for g in gaps]
    print(f"\nserve over a pty: {len(tracks)} TRACK packets in 1 s; "
          f"{len(t)} IMU packets at {rate_hz:.2f} Hz; interval mean "
          f"{statistics.mean(gaps) * 1000:.2f} ms, stdev {statistics.stdev(gaps) * 1000:.2f} ms; "
          f"|interval - 20 ms| median {statistics.median(jitter_ms):.2f} ms, "
          f"p99 {sorted(jitter_ms)[int(0.99 * (len(jitter_ms) - 1))]:.2f} ms, max {max(jitter_ms):.2f} ms")
    print(f"  reopened port: {seen['reopened_packets']} IMU packets in its 1.7 s")
    # The wall-clock figures above (rate, jitter) are what this test measures, but on a shared
    # 2-core machine another process can stall the bench or the peer for any time: they are
    # printed, not asserted. What is asserted cannot depend on load: the bytes are right, none
    # is lost while the port is open, commands reach the firmware, the port works after a reopen.
    assert seen["stats"]["checksum_errors"] == 0 and seen["stats"]["stop_errors"] == 0
    # no packet lost while the port is open: the firmware's Timer1 tick (one an IMU packet, 20 ms
    # of virtual time) counts up by one between arrivals that are not across the reopen
    imus = [i for i in seen["imus"] if i[0] >= 0.5]
    steps = [b[1] - a[1] for a, b in zip(imus, imus[1:]) if b[0] - a[0] < 0.25]
    assert steps and all(d == 1 for d in steps), sorted(set(steps))
    # commands written from 1 s on reached the firmware: it applies them (200 per mille; 0 is
    # its watchdog's stop, should a stalled peer leave it without commands) and counts them
    late = [i for i in seen["imus"] if i[0] >= 1.6]
    assert late and any(i[2] == 200 for i in late) and all(i[2] in (0, 200) for i in late)
    assert late[-1][3] >= 10
    assert seen["reopened_packets"] > 0, "the port works again after the peer reopened it"
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["mode"] == "serve"
    # virtual time covered at least the ticks the peer saw (the IMU tick: 20 ms, protocol/link.py)
    assert summary["simulated_s"] >= (seen["imus"][-1][1] - seen["imus"][0][1]) * 0.02
    assert summary["links"]["radio-up"]["bytes_at_gondola"] > 0
