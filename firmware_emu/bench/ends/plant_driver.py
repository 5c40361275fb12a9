"""The plant behind the lockstep: in-process (default, fastest) or `python -m plant serve`
over a pseudo-terminal, speaking protocol.plantlink (docs/gondola.md "The plant link").

Both drivers answer `step(t_target_s, motor1_n, motor2_n) -> Truth` with the contract's
fields only (the extras re-derived by truth_feed.truth_from_fields), so a run gives the same
bytes whichever driver it uses.
"""
from __future__ import annotations

import json
import os
import select
import subprocess
import sys
import termios
import tty

from plant import Plant
from plant.config import plant_from_scenario
from protocol import plantlink

from firmware_emu.bench.kernel.scenario import Scenario
from firmware_emu.bench.kernel.truth_feed import contract_truth, truth_from_fields

__all__ = ["InProcessPlant", "PlantLinkClient", "PtyPlant", "PlantLinkError", "t_us"]


def t_us(t_s: float) -> int:
    """Plant-link time: whole microseconds (the lockstep's grid is a whole number of them)."""
    return round(t_s * 1e6)


class PlantLinkError(RuntimeError):
    pass


class InProcessPlant:
    """plant.Plant in this process."""

    mode = "inprocess"

    def __init__(self, scenario: Scenario, step_s: float):
        setup = plant_from_scenario(scenario.data, scenario.seed)
        self.plant = Plant(setup.params, setup.wind, setup.initial, step_s=step_s)

    def step(self, t_target_s: float, motor1_n: float, motor2_n: float):
        p = self.plant
        p.set_thrust(motor1_n, motor2_n)
        p.advance_to(t_us(t_target_s) / 1e6)     # the same number the plant server gets
        return contract_truth(p.truth(), (motor1_n, motor2_n))

    def close(self) -> None:
        pass


class PlantLinkClient:
    """The bench's end of the plant link over a pair of file descriptors (lockstep, one
    STEP then one TRUTH)."""

    mode = "link"

    def __init__(self, fd_in: int, fd_out: int, scenario_crc32: int, timeout_s: float = 30.0):
        self.fd_in, self.fd_out = fd_in, fd_out
        self.timeout_s = timeout_s
        self.parser = plantlink.PlantLinkParser()
        self.seq = 0
        self.bytes_out = 0
        self._write(plantlink.encode_hello(plantlink.VERSION, scenario_crc32))
        reply = self._read_frame("HELLO")
        if reply.name == "ERROR":
            raise PlantLinkError(f"plant: {reply.fields['text']}")
        if reply.name != "HELLO":
            raise PlantLinkError(f"plant link: expected HELLO, got {reply.name} {reply.fields}")
        if reply.fields["version"] != plantlink.VERSION:
            raise PlantLinkError(f"plant link: version {reply.fields['version']}, expected {plantlink.VERSION}")
        if reply.fields["scenario_crc32"] != scenario_crc32:
            raise PlantLinkError(f"plant link: the plant loaded another scenario "
                                 f"(CRC-32 {reply.fields['scenario_crc32']:08X}, ours {scenario_crc32:08X})")

    def _write(self, data: bytes) -> None:
        view = memoryview(data)
        while view:
            try:
                n = os.write(self.fd_out, view)
            except OSError as e:    # a dead plant: EPIPE on a pipe, EIO on a pty whose end closed
                raise PlantLinkError(f"plant link: write failed (the plant is gone?): "
                                     f"{e.strerror or e}") from None
            view = view[n:]
        self.bytes_out += len(data)

    def _read_frame(self, waiting_for: str):
        while True:
            frames = self.parser.feed(b"")
            if frames:
                return frames[0]
            r, _, _ = select.select([self.fd_in], [], [], self.timeout_s)
            if not r:
                raise PlantLinkError(f"plant link: no {waiting_for} within {self.timeout_s} s")
            try:
                data = os.read(self.fd_in, 4096)
            except OSError as e:
                raise PlantLinkError(f"plant link: read failed waiting for {waiting_for}: {e}") from None
            if not data:
                raise PlantLinkError(f"plant link: the plant closed the link waiting for {waiting_for}")
            frames = self.parser.feed(data)
            if frames:
                if len(frames) > 1:
                    raise PlantLinkError(f"plant link: {len(frames)} frames for one request")
                return frames[0]

    def step(self, t_target_s: float, motor1_n: float, motor2_n: float):
        self.seq += 1
        target = t_us(t_target_s)
        self._write(plantlink.encode_step(self.seq, target, motor1_n, motor2_n))
        f = self._read_frame(f"TRUTH {self.seq}")
        if f.name == "ERROR":
            raise PlantLinkError(f"plant: {f.fields['text']}")
        if f.name != "TRUTH" or f.fields["seq"] != self.seq or f.fields["t_us"] != target:
            raise PlantLinkError(f"plant link: expected TRUTH seq {self.seq} t_us {target}, got "
                                 f"{f.name} {f.fields.get('seq')} {f.fields.get('t_us')}")
        return truth_from_fields(f.fields, (motor1_n, motor2_n))

    def close(self) -> None:
        pass


def _raw(fd: int) -> None:
    tty.setraw(fd)
    attrs = termios.tcgetattr(fd)
    attrs[3] &= ~termios.ECHO
    termios.tcsetattr(fd, termios.TCSANOW, attrs)


class PtyPlant:
    """Spawn `python -m plant serve --pty` for this scenario and talk to it over its pty."""

    mode = "pty"

    def __init__(self, scenario: Scenario, step_s: float, python: str | None = None,
                 timeout_s: float = 30.0):
        if scenario.path is None:
            raise PlantLinkError("--plant pty: the scenario must come from a file")
        cmd = [python or sys.executable, "-m", "plant", "serve", "--pty", "--scenario",
               str(scenario.path), "--seed", str(scenario.seed), "--step", repr(step_s)]
        for o in scenario.overrides:
            cmd += ["--set", o]
        # its own session: a terminal's Ctrl-C (to the foreground process group) stops the
        # bench, which then steps no more and hangs up; the plant must not die under it first
        self.proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, start_new_session=True)
        self.fd = None
        try:
            line = self._first_line(timeout_s)
            try:
                path = json.loads(line)["plant"]
            except (ValueError, KeyError, TypeError):
                raise PlantLinkError(f"python -m plant serve printed {line!r}, expected "
                                     '{"plant": PATH}') from None
            self.fd = os.open(path, os.O_RDWR | os.O_NOCTTY)
            _raw(self.fd)
            self.client = PlantLinkClient(self.fd, self.fd, scenario.source_crc32, timeout_s)
        except BaseException:
            self.close()
            raise

    def _first_line(self, timeout_s: float) -> str:
        out = self.proc.stdout
        r, _, _ = select.select([out], [], [], timeout_s)
        line = out.readline().decode("utf-8", "replace") if r else ""
        if not line:
            self.proc.kill()
            err = self.proc.stderr.read().decode("utf-8", "replace").strip()
            raise PlantLinkError(f"python -m plant serve did not start: {err or 'no output'}")
        return line

    def step(self, t_target_s: float, motor1_n: float, motor2_n: float):
        try:
            return self.client.step(t_target_s, motor1_n, motor2_n)
        except PlantLinkError as e:
            try:
                rc = self.proc.wait(timeout=1.0)     # a dead server explains a broken link
            except subprocess.TimeoutExpired:
                raise e from None
            how = f"was killed by signal {-rc}" if rc < 0 else f"exited with status {rc}"
            raise PlantLinkError(f"{e} (python -m plant serve {how})") from None

    def close(self) -> None:
        if self.fd is not None:
            os.close(self.fd)       # the server sees the hang-up and exits
            self.fd = None
        elif self.proc.poll() is None:
            self.proc.terminate()   # never connected (a failed or interrupted start): no hang-up to see
        if self.proc.poll() is None:
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.terminate()
                self.proc.wait(timeout=5)
        for f in (self.proc.stdout, self.proc.stderr):
            if f is not None:
                f.close()
