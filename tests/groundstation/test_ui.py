"""The terminal UI driven by textual's test pilot: every button does what it says, a refused
command is shown as an error notification, `q` quits.

Nothing here waits a fixed time for something to happen: each step waits for its condition
(`_until`), polling every 20 ms for at most WAIT_S, so a loaded machine only makes the tests
slower, never wrong. The link timeout is set long (LINK_TIMEOUT_S) for the same reason: the
compass reading written at the start must stay fresh for "Set Reference Point" and "Align"
however slowly the test runs.
"""
import asyncio
import os

import pytest

from protocol.link import LinkParser
from protocol.log import LogWriter, read_log, decode_record

from groundstation.clock import WallClock
from groundstation.config import GroundStationConfig
from groundstation.control.references import HeadingSource
from groundstation.core.station import GroundStation
from groundstation.links.live import LiveStation
from groundstation.links.serial_link import SerialLink
from groundstation.ui.app import GroundStationApp

from tests.groundstation.fakes import PtyEnd, imu_packet

WAIT_S = 10.0            # generous: a condition normally holds within a few polls
POLL_S = 0.02
LINK_TIMEOUT_S = 600.0


def _app(end: PtyEnd, **config):
    clock = WallClock()
    core = GroundStation(GroundStationConfig.from_mapping(
        {"link_timeout_s": LINK_TIMEOUT_S, **config}), clock)
    live = LiveStation(core, SerialLink("radio", end.path), None, clock)
    return GroundStationApp(live), live


async def _until(pilot, condition, what: str) -> None:
    """Let the app run until condition() holds; fail naming `what` after WAIT_S."""
    for _ in range(int(WAIT_S / POLL_S)):
        if condition():
            return
        await pilot.pause(POLL_S)
    assert condition(), f"not within {WAIT_S} s: {what}"


class Gondola:
    """The device side of the radio pty: what the ground station sent, parsed."""

    def __init__(self, end: PtyEnd) -> None:
        self.end = end
        self.parser = LinkParser("up")
        self.packets = []

    def collect(self) -> list:
        self.packets += self.parser.feed(self.end.read_available())
        return self.packets

    def names(self) -> list[str]:
        return [p.name for p in self.collect()]

    def motors(self) -> list[tuple[int, int]]:
        return [(p.fields["motor1_permille"], p.fields["motor2_permille"])
                for p in self.collect() if p.name == "MOTORS"]

    def forget(self) -> None:
        self.collect()
        self.packets = []


def _toasts(app, severity: str) -> list[str]:
    """The text of the notifications on screen with this severity."""
    return [str(t.render()) for t in app.screen.query("Toast") if t.has_class(f"-{severity}")]


def _drive(body, tmp_path=None, **config):
    """Run body(pilot, app, live, gondola) in a running app on a fresh pty; clean up after."""
    end = PtyEnd()
    app, live = _app(end, **config)
    gondola = Gondola(end)

    async def run():
        async with app.run_test(size=(160, 45), notifications=True) as pilot:
            # one IMU packet: compass 90.0 deg, so the commands that need a reading have one
            end.write(imu_packet(compass_tenths_deg=900))
            await _until(pilot, lambda: live.core.latest_imu is not None, "the IMU packet read")
            gondola.forget()                           # what was sent before the presses
            return await body(pilot, app, live, gondola)

    try:
        return asyncio.run(run())
    finally:
        live.shutdown()
        end.close()


async def _click(pilot, selector: str) -> None:
    # textual's Button ignores a click during its 0.2 s "-active" press effect (a debounce),
    # so a second press of the same button waits for the first one's effect to end
    button = pilot.app.query_one(selector)
    await _until(pilot, lambda: not button.has_class("-active"), f"{selector} ready for a press")
    assert await pilot.click(selector), f"the click missed {selector}"


# -- the Control Manager ---------------------------------------------------------------------

@pytest.mark.parametrize("name", ["heading", "position"])
def test_a_controller_button_toggles_it_and_its_indicator_and_sends_motors_at_once(name):
    async def body(pilot, app, live, gondola):
        indicator = app.query_one(f"#{name}-indicator")
        on = lambda: getattr(live.core.loop, f"{name}_on")  # noqa: E731
        await _click(pilot, f"#{name}-toggle")
        await _until(pilot, lambda: on() and indicator.has_class("on")
                     and not indicator.has_class("off"), f"{name} on and its indicator green")
        # the switch-on command goes at once (ahead of the 10 Hz repeat): a MOTORS arrives
        await _until(pilot, lambda: "MOTORS" in gondola.names(), "a MOTORS packet")
        await _click(pilot, f"#{name}-toggle")
        await _until(pilot, lambda: not on() and indicator.has_class("off")
                     and not indicator.has_class("on"), f"{name} off and its indicator red")

    _drive(body, heading_reference_deg=0.0)


def test_the_wind_vane_and_compass_buttons_select_the_heading_source():
    async def body(pilot, app, live, gondola):
        refs = live.core.loop.references
        await _click(pilot, "#source-vane")
        await _until(pilot, lambda: refs.heading_source is HeadingSource.WIND_VANE,
                     "the wind vane selected")
        assert live.core.snapshot().heading_source == "wind_vane"
        await _click(pilot, "#source-compass")
        await _until(pilot, lambda: refs.heading_source is HeadingSource.COMPASS,
                     "the compass selected")

    _drive(body)


def test_set_reference_point_takes_the_compass_heading():
    async def body(pilot, app, live, gondola):
        await _click(pilot, "#set-ref")
        await _until(pilot, lambda: live.core.snapshot().heading_reference_deg == 90.0,
                     "the heading reference set to the compass's 90.0 deg")
        # no camera fix: the reference point stays the image centre (4.2.6's default)
        assert live.core.snapshot().position_reference_m == (0.0, 0.0)

    _drive(body)


def test_align_with_camera_x_axis_stores_the_compass_heading():
    async def body(pilot, app, live, gondola):
        await _click(pilot, "#align")
        await _until(pilot, lambda: live.core.snapshot().camera_x_heading_deg == 90.0,
                     "the camera's x axis at the compass's 90.0 deg")

    _drive(body)


@pytest.mark.parametrize("button, packet", [("#reset-pic", "RESET_PIC"),
                                            ("#reset-compass", "RESET_COMPASS")])
def test_a_reset_button_sends_its_packet_once(button, packet):
    async def body(pilot, app, live, gondola):
        await _click(pilot, button)
        await _until(pilot, lambda: packet in gondola.names(), f"a {packet} packet")
        # a few more polls: one press is one packet, and not the other reset
        for _ in range(10):
            await pilot.pause(POLL_S)
        names = gondola.names()
        assert names.count(packet) == 1
        assert not ({"RESET_PIC", "RESET_COMPASS"} - {packet}) & set(names)   # not the other reset

    _drive(body)


# -- Motor Thrust --------------------------------------------------------------------------------

def test_manual_sends_the_typed_percentages_and_switches_the_controllers_off():
    async def body(pilot, app, live, gondola):
        live.core.set_heading_control(True)
        app.query_one("#m1").value = "25"
        app.query_one("#m2").value = "-25"
        await _click(pilot, "#motors-set")
        await _until(pilot, lambda: (250, -250) in gondola.motors(), "MOTORS 250 -250")
        assert not live.core.loop.heading_on and live.core.snapshot().motors.mode == "manual"

    _drive(body, heading_reference_deg=0.0)


def test_stop_sends_zero_thrust():
    async def body(pilot, app, live, gondola):
        live.core.set_manual_motors(30.0, 30.0)
        await _until(pilot, lambda: (300, 300) in gondola.motors(), "MOTORS 300 300 first")
        await _click(pilot, "#motors-stop")
        await _until(pilot, lambda: gondola.motors()[-1] == (0, 0), "MOTORS 0 0")
        snap = live.core.snapshot()
        assert (snap.motors.motor1_pct, snap.motors.motor2_pct) == (0.0, 0.0)

    _drive(body)


# -- Files ---------------------------------------------------------------------------------------

def test_log_start_and_stop_write_a_flight_log_at_the_typed_path(tmp_path):
    path = tmp_path / "ui.ashlog"

    async def body(pilot, app, live, gondola):
        app.query_one("#log-path").value = str(path)
        await _click(pilot, "#log-start")
        await _until(pilot, lambda: live.core.logging and live.log_path == str(path),
                     "logging to the typed path")
        await _click(pilot, "#log-stop")
        await _until(pilot, lambda: not live.core.logging and live.log_path is None,
                     "logging stopped")

    _drive(body)
    records, report = read_log(str(path))
    assert report["header"] == "ok" and report["tail_bytes"] == 0
    notes = [decode_record(r) for r in records if r.stream_id == 5]
    assert '"log_start"' in notes[0] and '"log_stop"' in notes[-1]


def test_convert_writes_the_four_csv_files_of_the_typed_log(tmp_path):
    log = tmp_path / "flight.ashlog"
    LogWriter(str(log)).close()
    out = tmp_path / "csv"

    async def body(pilot, app, live, gondola):
        app.query_one("#csv-log").value = str(log)
        app.query_one("#csv-dir").value = str(out)
        await _click(pilot, "#csv-convert")
        await _until(pilot, lambda: any("wrote 4 CSV files" in t
                                        for t in _toasts(app, "information")),
                     "the 'wrote 4 CSV files' notification")

    _drive(body)
    assert sorted(os.listdir(out)) == ["camera.csv", "control.csv", "gps.csv", "imu.csv"]


# -- refusals and quitting -----------------------------------------------------------------------

def test_a_refused_command_is_shown_as_an_error_not_raised():
    end = PtyEnd()
    app, live = _app(end)

    async def drive():
        async with app.run_test(size=(160, 45), notifications=True) as pilot:
            await _click(pilot, "#align")     # no compass reading yet: refused
            await _until(pilot, lambda: any("no fresh compass reading" in t
                                            for t in _toasts(app, "error")),
                         "the refusal shown as an error notification")
            return app.is_running, live.core.snapshot().camera_x_heading_deg

    try:
        running, camera_x = asyncio.run(drive())
    finally:
        live.shutdown()
        end.close()
    assert running and camera_x == 0.0              # still running, nothing changed


@pytest.mark.parametrize("content, message", [(None, "no log file"),
                                              (b"not a log at all", "not a flight log")])
def test_convert_of_a_missing_file_or_a_non_log_is_shown_as_an_error(tmp_path, content, message):
    path = tmp_path / "x.ashlog"
    if content is not None:
        path.write_bytes(content)

    async def body(pilot, app, live, gondola):
        app.query_one("#csv-log").value = str(path)
        app.query_one("#csv-dir").value = str(tmp_path / "csv")
        await _click(pilot, "#csv-convert")
        await _until(pilot, lambda: any(message in t for t in _toasts(app, "error")),
                     f"an error notification saying {message!r}")

    _drive(body)
    assert not (tmp_path / "csv").exists()


def test_q_quits():
    async def body(pilot, app, live, gondola):
        await pilot.press("q")
        await _until(pilot, lambda: not app.is_running, "the app stopped")
        return app.return_code

    assert _drive(body) in (0, None)
