"""`python -m plant serve`: the plant as its own process behind the lockstep plant link.

    python -m plant serve --scenario FILE [--seed N] [--step S] [--set section.key=value] [--pty]

The link is protocol.plantlink (docs/protocol.md section 9; the bench's side in docs/gondola.md
"The plant link"). The client sends HELLO (version, CRC-32 of the scenario file's bytes); the
server answers HELLO with its own, or ERROR if the version or the scenario differs, and then
stops (exit 1).
Then each STEP (seq, t_target_us, motor thrusts held over the step) is answered by one TRUTH
with the same seq and t_us == t_target_us, or by an ERROR saying why (STEP before HELLO, seq
not the previous + 1, a target behind the plant or off its step grid, non-finite thrust).
All values are IEEE doubles, so the trajectory is bit-identical to an in-process plant.

Without --pty the link is stdin/stdout. With --pty the server opens a pseudo-terminal (raw
mode), prints `{"plant": PATH}` as one JSON line on stdout and serves whoever opens PATH; it
exits when the client hangs up, at end of input, or on SIGINT/SIGTERM.
"""
from __future__ import annotations

import json
import math
import os
import select
import signal
import sys
import termios
import tty
import zlib

from plant.config import ScenarioError, apply_overrides, plant_from_scenario, scenario_path
from plant.config.bounds import check_step
from plant.config.files import parse_scenario, read_scenario_bytes
from plant.plant import Plant
from protocol import plantlink

__all__ = ["PlantServer", "main_serve"]


class PlantServer:
    """The sans-IO core of the server: bytes in, bytes out."""

    def __init__(self, plant: Plant, scenario_crc32: int):
        self.plant = plant
        self.scenario_crc32 = scenario_crc32
        self.parser = plantlink.PlantLinkParser()
        self.hello = False
        self.stopped = False        # a HELLO was refused: nothing more to say
        self.seq = 0
        self.steps = 0

    def feed(self, data: bytes) -> bytes:
        out = bytearray()
        for frame in self.parser.feed(data):
            if self.stopped:
                break
            out += self._answer(frame)
        return bytes(out)

    def _answer(self, frame) -> bytes:
        f = frame.fields
        if frame.name == "HELLO":
            if f["version"] != plantlink.VERSION:
                self.stopped = True
                return plantlink.encode_error(
                    f"plant link version {f['version']} not supported (this plant speaks {plantlink.VERSION})")
            if f["scenario_crc32"] != self.scenario_crc32:
                self.stopped = True
                return plantlink.encode_error(
                    f"scenario mismatch: the client's file has CRC-32 {f['scenario_crc32']:08X}, "
                    f"this plant loaded {self.scenario_crc32:08X}")
            self.hello = True
            return plantlink.encode_hello(plantlink.VERSION, self.scenario_crc32)
        if frame.name != "STEP":
            return plantlink.encode_error(f"unexpected {frame.name} frame: the client sends HELLO and STEP")
        if not self.hello:
            return plantlink.encode_error("STEP before HELLO")
        if f["seq"] != self.seq + 1:
            return plantlink.encode_error(f"STEP seq {f['seq']}: expected {self.seq + 1}")
        p = self.plant
        target_s = f["t_target_us"] / 1e6
        n = math.floor(target_s / p.step_s + 1e-9)
        if abs(n * p.step_s * 1e6 - f["t_target_us"]) >= 0.5:
            return plantlink.encode_error(
                f"STEP t_target_us {f['t_target_us']}: not on the plant's {p.step_s} s step grid")
        try:
            p.set_thrust(f["motor1_thrust_n"], f["motor2_thrust_n"])
            p.advance_to(target_s)
        except (ValueError, FloatingPointError) as e:
            return plantlink.encode_error(f"STEP seq {f['seq']}: {e}")
        self.seq = f["seq"]
        self.steps += 1
        t = p.truth()
        return plantlink.encode_truth(self.seq, f["t_target_us"],
                                      {name: getattr(t, name) for name in plantlink.TRUTH_FIELDS})


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def _serve_fds(server: PlantServer, fd_in: int, fd_out: int, slave_fd: int | None = None) -> int:
    while True:
        try:
            select.select([fd_in], [], [])
            data = os.read(fd_in, 65536)
        except OSError:            # EIO: the client closed the pty
            return 0
        if not data:
            return 0
        if slave_fd is not None:
            # the client is there: drop our copy of the slave so its hang-up reaches us
            os.close(slave_fd)
            slave_fd = None
        out = server.feed(data)
        if out:
            try:
                _write_all(fd_out, out)
            except OSError:
                return 0
        if server.stopped:
            return 1


def main_serve(args) -> int:
    """The `serve` subcommand (args from plant/__main__.py)."""
    try:
        check_step("--step", args.step)         # bounds.py
        path = scenario_path(args.scenario)
        raw = read_scenario_bytes(path)
        crc = zlib.crc32(raw)
        data = apply_overrides(parse_scenario(path, raw), args.set)   # the bytes the CRC covers
        setup = plant_from_scenario(data, args.seed)
        plant = Plant(setup.params, setup.wind, setup.initial, step_s=args.step)
    except ScenarioError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    server = PlantServer(plant, crc)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
    try:
        if not args.pty:
            return _serve_fds(server, sys.stdin.fileno(), sys.stdout.fileno())
        master, slave = os.openpty()
        tty.setraw(slave)
        attrs = termios.tcgetattr(slave)
        attrs[3] &= ~termios.ECHO
        termios.tcsetattr(slave, termios.TCSANOW, attrs)
        print(json.dumps({"plant": os.ttyname(slave)}), flush=True)
        return _serve_fds(server, master, master, slave)
    except KeyboardInterrupt:
        return 0

