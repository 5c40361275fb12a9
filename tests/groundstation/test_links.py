"""The live drivers: pyserial links that reconnect (socket:// on localhost, ptys) and the live loop.

These run on the wall clock against real ptys and sockets, so nothing here asserts how much
happens in a fixed time: each test runs until its condition holds (at most WAIT_S, generous: a
condition normally holds in well under a second) and keeps only loose sanity bounds on wall time,
so a loaded machine makes them slower, never wrong. The exact timing (10 Hz MOTORS, 1 Hz
HEARTBEAT, the Ts grid) is the core's and is tested on a simulated clock in test_core_timing.py.
"""
import socket
import time

from groundstation.clock import WallClock
from groundstation.config import GroundStationConfig
from groundstation.core.station import GroundStation
from groundstation.links.live import LiveStation
from groundstation.links.serial_link import SerialLink

from tests.groundstation.fakes import GondolaStandIn, PtyEnd


def _server():
    srv = socket.socket()
    srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    srv.bind(("127.0.0.1", 0))
    srv.listen(1)
    srv.settimeout(5)
    return srv, srv.getsockname()[1]


WAIT_S = 15.0


def _run_live_until(live, condition, what: str) -> float:
    """Poll the live loop until condition() holds; the wall time it took. Fails after WAIT_S."""
    start = time.monotonic()
    while not condition():
        assert time.monotonic() - start < WAIT_S, f"not within {WAIT_S} s: {what}"
        live.poll()
        live.wait()
    return time.monotonic() - start


def _read_until(link, now, want, timeout_s=WAIT_S):
    data = b""
    deadline = time.monotonic() + timeout_s
    while len(data) < want and time.monotonic() < deadline:
        data += link.read(now)
        time.sleep(0.005)
    return data


def _wait_lost(link, now):
    """Read (at link time `now`) until the link notices its peer closed; fails after WAIT_S."""
    deadline = time.monotonic() + WAIT_S
    while link.connected and time.monotonic() < deadline:
        assert link.read(now) == b"", "nothing was sent after the close"
        time.sleep(0.005)
    assert not link.connected, f"the close not noticed within {WAIT_S} s"


def test_a_socket_link_reports_the_loss_and_reconnects():
    srv, port = _server()
    link = SerialLink("radio", f"socket://127.0.0.1:{port}", reconnect_interval_s=0.5)
    try:
        assert link.ensure_open(0.0)
        conn, _ = srv.accept()
        conn.sendall(b"first")
        assert _read_until(link, 0.1, 5) == b"first"
        conn.close()
        _wait_lost(link, 0.2)
        events = link.take_events()
        assert not link.connected and any("went away" in e for e in events), events
        assert link.read(0.6) == b"" and not link.connected     # retry not due before 0.7 s
        link.read(0.75)
        conn, _ = srv.accept()
        assert link.connected and any("reconnected" in e for e in link.take_events())
        conn.sendall(b"again")
        assert _read_until(link, 0.8, 5) == b"again"
        conn.close()
    finally:
        link.close()
        srv.close()


def test_a_missing_port_is_reported_once_and_retried():
    link = SerialLink("camera", "/dev/this-port-does-not-exist", reconnect_interval_s=0.1)
    assert link.read(0.0) == b"" and link.read(0.2) == b""
    events = link.take_events()
    assert len(events) == 1 and "cannot open /dev/this-port-does-not-exist" in events[0]


def test_writes_to_a_port_that_is_down_are_counted_not_raised():
    link = SerialLink("radio", "/dev/this-port-does-not-exist")
    assert link.write(b"12345", 0.0) == 0 and link.bytes_dropped == 5


def test_a_pty_whose_device_side_closes_is_lost():
    end = PtyEnd()
    link = SerialLink("radio", end.path, reconnect_interval_s=10.0)
    try:
        assert link.ensure_open(0.0)
        end.write(b"abc")
        assert _read_until(link, 0.1, 3) == b"abc"
        end.close()
        _wait_lost(link, 0.2)
        assert any("went away" in e for e in link.take_events())
    finally:
        link.close()


def test_the_live_loop_flies_against_a_gondola_and_stops_its_motors_on_shutdown():
    gondola = GondolaStandIn(heading_deg=10.0).start()
    clock = WallClock()
    core = GroundStation(GroundStationConfig.from_mapping(
        {"heading_on": True, "heading_reference_deg": 0.0}), clock)
    live = LiveStation(core, SerialLink("radio", gondola.path), None, clock)
    try:
        t0 = clock.now_s()

        def flying():
            return (core.snapshot().radio_counters.good >= 40
                    and len(gondola.packets("MOTORS")) >= 10
                    and any(p.fields["motor2_permille"] != 0               # it is steering
                            for p in gondola.packets("MOTORS"))
                    and len(gondola.packets("HEARTBEAT")) >= 1)

        _run_live_until(live, flying, "40 IMU packets read, 10 MOTORS steering, a HEARTBEAT")
        elapsed_s = clock.now_s() - t0
        motors = len(gondola.packets("MOTORS"))
        assert core.snapshot().link.radio == "ok"
        # sanity bound only: never more than the 10 Hz repeat plus the switch-on command sent
        # at once (+1 for the repeat on the boundary); a slow machine can only send fewer
        assert motors <= 10 * elapsed_s + 2, (motors, elapsed_s)
    finally:
        live.shutdown()
        time.sleep(0.1)
        last = gondola.packets("MOTORS")[-1]
        gondola.stop()
    assert last.fields["motor1_permille"] == 0 == last.fields["motor2_permille"]
    assert any("opened" in e for e in core.snapshot().events)


def test_the_live_loop_notes_a_port_that_went_away():
    gondola = GondolaStandIn().start()
    clock = WallClock()
    core = GroundStation(GroundStationConfig.from_mapping({"link_timeout_s": 0.3}), clock)
    live = LiveStation(core, SerialLink("radio", gondola.path, reconnect_interval_s=5.0), None,
                       clock)
    try:
        _run_live_until(live, lambda: core.snapshot().link.radio == "ok", "the radio link up")
        gondola.stop()
        _run_live_until(live, lambda: any("went away" in e for e in core.snapshot().events),
                        "the port noted as gone")
        # no packet since: the link goes to lost once link_timeout_s (0.3 s) has passed
        _run_live_until(live, lambda: core.snapshot().link.radio == "lost", "the link lost")
    finally:
        live.shutdown()


def test_the_wall_clock_paces_the_live_loop():
    clock = WallClock()
    target = clock.now_s() + 0.03
    clock.sleep_until(target)
    assert clock.now_s() >= target
    before = clock.now_s()
    clock.sleep_until(before - 5.0)          # a deadline in the past returns at once
    # loose: a sleep for the deadline's distance (5 s) fails it; a loaded machine's delay won't
    assert clock.now_s() - before < 2.5
