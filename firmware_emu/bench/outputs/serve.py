"""`airship-emu serve`: real-time emulation with the radio and the camera on pseudo-terminals.

    airship-emu serve --scenario NAME|FILE [--speed X] [--duration S] [--out DIR] ...
    -> {"radio": "/dev/pts/3", "camera": "/dev/pts/4"}      (one JSON line on stdout, flushed)

Virtual time is locked to the wall clock by the pacer (2 ms slices). At every slice:
- radio-down bytes (the ground end of the radio) and camera bytes whose stop bits have ended
  are written to the radio and camera ptys;
- bytes a peer wrote to the radio pty enter the radio-up line (at 115200, behind anything still
  being sent) at the current virtual time; bytes written to the camera pty are discarded (the
  tracker does not listen);
- the --gps port, if any, is serviced the same way.
While waiting for the next slice the bench blocks in select() on both ptys, so a peer's bytes
are picked up within one slice. The ptys are raw and the bench keeps their slave ends open: a
peer can open, close and reopen them (pty_port.py). SIGINT or SIGTERM ends the run cleanly
(summary.json is written if --out was given) with exit code 0.

The summary's error statistics know only the scenario file's references (REFERENCES_NOTE, in
summary.json as errors.references_from = "scenario"): the ground station on the ptys is another
program, and the bench sees its commands as radio bytes only.
"""
from __future__ import annotations

import json
import os
import select
import signal
import sys

from plant.config import ScenarioError

from firmware_emu.bench.kernel.bench import Bench
from firmware_emu.bench.kernel.build import build_bench
from firmware_emu.bench.kernel.line import LineReceiver, LineSender
from firmware_emu.bench.outputs.output_paths import check_output_paths, make_directory, remove_directories
from firmware_emu.bench.kernel.pacer import Pacer, WallClock
from firmware_emu.bench.ends.plant_driver import PlantLinkError
from firmware_emu.bench.ends.port_disconnects import DisconnectSchedule
from firmware_emu.bench.ends.pty_port import PtyPort
from firmware_emu.bench.outputs.run import as_diverged, configuration_errors, write_summary
from firmware_emu.bench.kernel.scenario import load_scenario
from firmware_emu.bench.outputs.stop_signals import stop_on_signals

__all__ = ["serve_scenario", "PtyGround", "REFERENCES_NOTE"]

# the ground station is another program: the bench cannot see the references it flies to
REFERENCES_NOTE = {
    "references_from": "scenario",
    "references_note": "the error statistics use the references the scenario's [groundstation] "
                       "puts in force from the start; what an external ground station commands "
                       "over the radio (e.g. `ref heading 0` typed in airship-gs) is not seen: "
                       "for statistics against it, write that reference in the scenario file",
}


class PtyGround:
    """The ground ends of the radio and camera lines on two ptys."""

    def __init__(self, bench: Bench, radio: PtyPort | None = None, camera: PtyPort | None = None,
                 links_dir: str | None = None, disconnects=()):
        w = bench.wires
        link = (lambda n: os.path.join(links_dir, n)) if links_dir else (lambda n: None)
        self.radio = radio or PtyPort("radio", link=link("radio"))
        self.camera = camera or PtyPort("camera", link=link("camera"))
        self._fcy_hz = bench.fcy_hz
        self.disconnects = DisconnectSchedule(list(disconnects))
        self.radio_down = LineReceiver(w.radio_down_ground, 115200)
        self.camera_in = LineReceiver(w.camera, 115200)
        self.radio_up = LineSender(w.radio_up_ground, 115200)
        self._pending_up = bytearray()
        self.camera_bytes_ignored = 0

    def paths(self) -> dict:
        return {"radio": self.radio.path, "camera": self.camera.path}

    def wait(self, timeout_s: float) -> None:
        """The pacer's wait: block until due or until a peer writes (read it now)."""
        fds = [p.master for p in (self.radio, self.camera) if not p.down]
        r, _, _ = select.select(fds, [], [], max(0.0, timeout_s))
        if r:
            self._collect()

    def _collect(self) -> None:
        self._pending_up += self.radio.read()
        self.camera_bytes_ignored += len(self.camera.read())

    def service(self, cycle: int) -> None:
        if self.disconnects:
            for port, what in self.disconnects.due(cycle / self._fcy_hz):
                p = self.radio if port == "radio" else self.camera
                p.hang_up() if what == "down" else p.reconnect()
        data = self.radio_down.take(cycle)
        if data:
            self.radio.write(data)
        data = self.camera_in.take(cycle)
        if data:
            self.camera.write(data)
        self._collect()
        if self._pending_up:
            self.radio_up.send(cycle, bytes(self._pending_up))
            self._pending_up.clear()

    def close(self) -> None:
        self.radio.close()
        self.camera.close()

    def stats(self) -> dict:
        out = {"radio": self.radio.stats(), "camera": self.camera.stats(),
               "camera_bytes_ignored": self.camera_bytes_ignored}
        if self.disconnects.done:
            out["disconnects"] = self.disconnects.done
        return out


def check_links(links_dir, disconnects) -> None:
    """`--links DIR` can hold the ports' symlinks; `--disconnect` needs it (a reopened pty has a
    new path). ScenarioError naming the option and the problem."""
    if disconnects and not links_dir:
        raise ScenarioError("--disconnect: needs --links DIR (a reopened pty gets a new path; the ground "
                            "station opens DIR/radio or DIR/camera, which follow it)")
    if not links_dir:
        return
    if os.path.exists(links_dir) and not os.path.isdir(links_dir):
        raise ScenarioError(f"--links {links_dir}: not a directory")
    for name in ("radio", "camera"):
        path = os.path.join(links_dir, name)
        if os.path.lexists(path) and not os.path.islink(path):
            raise ScenarioError(f"--links {links_dir}: {path} exists and is not a symlink (not replaced)")
    # (the folder is made by serve_scenario once everything else is checked too)


def serve_scenario(scenario_name: str, *, duration_s=None, seed=None, overrides=(), out_dir=None,
                   speed=1.0, slice_s=0.002, taps=None, vcd=None, plant="inprocess", gps=None,
                   make_board=None, stdout=None, links_dir=None, disconnects=()) -> dict:
    stdout = stdout or sys.stdout
    check_links(links_dir, disconnects)
    scenario = load_scenario(scenario_name, overrides, seed=seed)
    check_output_paths(out_dir, taps, vcd, outputs=("summary.json",))
    made = []       # the directories of --out made here (removed again if the run is refused)
    try:
        with configuration_errors():
            pacer = Pacer(speed=speed, slice_s=slice_s)
            if out_dir:             # (a tap may be written into it)
                made = make_directory(out_dir)
            bench = build_bench(scenario, plant=plant, ground="external", taps=taps, vcd=vcd,
                                gps=gps, make_board=make_board)
            if links_dir:
                made += make_directory(links_dir)
    except BaseException:
        remove_directories(made)
        raise
    ground = PtyGround(bench, links_dir=links_dir, disconnects=disconnects)
    pacer.wait = ground.wait
    bench.services.append(ground.service)     # (the --gps port's service is the bench's own)
    with stop_on_signals([], (signal.SIGINT, signal.SIGTERM)) as stopping:
        clock = WallClock()
        try:
            stdout.write(json.dumps(ground.paths()) + "\n")
            stdout.flush()
            t0 = clock.now_s()
            failure = None
            try:
                bench.run(duration_s, pacer=pacer, stop=lambda: bool(stopping))
            except PlantLinkError as e:     # the plant went away: summarise what ran, then say so
                failure = e
            except FloatingPointError as e:     # the plant diverged: likewise
                failure = as_diverged(e, bench)
            summary = bench.summary(clock.now_s() - t0, "serve", pacer)
            summary["errors"].update(REFERENCES_NOTE)
            summary["ptys"] = ground.stats()
            if failure is not None:
                summary["error"] = str(failure)
        finally:
            bench.close()
            ground.close()
    if out_dir:
        write_summary(summary, out_dir)
    if failure is not None:
        raise failure
    return summary
