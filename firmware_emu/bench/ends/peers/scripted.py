"""The scripted peer: a minimal ground station that sends the scenario's `[[script]]` commands
and parses what comes down the radio and the camera line with protocol/'s parsers.

    [[script]]
    at_s = 2.0                      # when (virtual seconds)
    command = "MOTORS"              # MOTORS, RESET_PIC, RESET_COMPASS, HEARTBEAT, RAW, SILENCE
    fields = { motor1_permille = 300, motor2_permille = 300 }
    repeat_hz = 10                  # optional: resend at this rate (MOTORS 10, HEARTBEAT 1, others 0)
    until_s = 30.0                  # optional: stop repeating at this time

Fields the packet needs but the entry leaves out are filled in as a ground station would:
MOTORS and HEARTBEAT `seq` count up per packet, HEARTBEAT `gs_time_ms` is the peer's virtual
clock, RESET_PIC / RESET_COMPASS `magic` is the right magic. A later entry of the same command
replaces its repetition (the ground station repeats the *current* motor command at 10 Hz,
docs/architecture.md). `SILENCE` stops every repetition (to provoke the firmware's motor
timeout); `RAW` sends `fields.hex` as is (e.g. a packet with a wrong checksum).
"""
from __future__ import annotations

import math

from plant.config import ScenarioError
from protocol import camera as camera_proto
from protocol import link

from firmware_emu.bench.kernel.scenario import Scenario
from firmware_emu.bench.ends.peers.base import GroundPeer

__all__ = ["ScriptedPeer", "ScriptEntry", "script_from_scenario", "COMMANDS"]

COMMANDS = ("MOTORS", "RESET_PIC", "RESET_COMPASS", "HEARTBEAT", "RAW", "SILENCE")
DEFAULT_REPEAT_HZ = {"MOTORS": 10.0, "HEARTBEAT": 1.0}
ENTRY_KEYS = ("at_s", "command", "fields", "repeat_hz", "until_s")
EPS_S = 1e-9


class ScriptEntry:
    __slots__ = ("index", "at_s", "command", "fields", "repeat_hz", "until_s", "raw")

    def __init__(self, index, at_s, command, fields, repeat_hz, until_s, raw=b""):
        self.index, self.at_s, self.command, self.fields = index, at_s, command, fields
        self.repeat_hz, self.until_s, self.raw = repeat_hz, until_s, raw


def _number(label: str, v, lo: float | None = 0.0) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ScenarioError(f"{label}: expected a finite number, got {v!r}")
    if lo is not None and v < lo:
        raise ScenarioError(f"{label}: must be >= {lo:g}, got {v!r}")
    return float(v)


def _autofill(command: str, fields: dict, t_s: float, seq: int) -> dict:
    out = dict(fields)
    if command in ("MOTORS", "HEARTBEAT"):
        out.setdefault("seq", seq & 0xFF)
    if command == "HEARTBEAT":
        out.setdefault("gs_time_ms", round(t_s * 1000) & 0xFFFF_FFFF)
    if command == "RESET_PIC":
        out.setdefault("magic", link.RESET_PIC_MAGIC)
    if command == "RESET_COMPASS":
        out.setdefault("magic", link.RESET_COMPASS_MAGIC)
    return out


def script_from_scenario(scenario: Scenario) -> list[ScriptEntry]:
    """The checked `[[script]]` entries, sorted by time (stable)."""
    entries = []
    for i, e in enumerate(scenario.script):
        label = f"script[{i}]"
        for key in e:
            if key not in ENTRY_KEYS:
                raise ScenarioError(f"{label}.{key}: unknown key (known: {', '.join(ENTRY_KEYS)})")
        if "at_s" not in e:
            raise ScenarioError(f"{label}.at_s: missing")
        if "command" not in e:
            raise ScenarioError(f"{label}.command: missing")
        at_s = _number(f"{label}.at_s", e["at_s"])
        command = e["command"]
        if command not in COMMANDS:
            raise ScenarioError(f"{label}.command: expected one of {', '.join(COMMANDS)}, got {command!r}")
        fields = e.get("fields", {})
        if not isinstance(fields, dict):
            raise ScenarioError(f"{label}.fields: expected a table, got {fields!r}")
        repeat_hz = _number(f"{label}.repeat_hz", e.get("repeat_hz", DEFAULT_REPEAT_HZ.get(command, 0.0)))
        until_s = e.get("until_s")
        if until_s is not None:
            until_s = _number(f"{label}.until_s", until_s)
        raw = b""
        if command == "RAW":
            if set(fields) != {"hex"} or not isinstance(fields["hex"], str):
                raise ScenarioError(f"{label}.fields: RAW takes exactly {{ hex = \"a5 4d ...\" }}")
            try:
                raw = bytes.fromhex(fields["hex"])
            except ValueError:
                raise ScenarioError(f"{label}.fields.hex: not hexadecimal bytes: {fields['hex']!r}") from None
        elif command == "SILENCE":
            if fields:
                raise ScenarioError(f"{label}.fields: SILENCE takes no fields")
        else:
            try:   # check the fields now, not mid-run
                link.encode(command, _autofill(command, fields, at_s, 0))
            except ValueError as err:
                raise ScenarioError(f"{label}.fields: {err}") from None
        entries.append(ScriptEntry(i, at_s, command, dict(fields), repeat_hz, until_s, raw))
    entries.sort(key=lambda x: x.at_s)
    return entries


class ScriptedPeer(GroundPeer):
    """Sends `[[script]]`, parses the radio's downlink and the camera line."""

    def __init__(self, entries: list[ScriptEntry], references=(None, None), keep_packets: bool = False):
        self.entries = entries
        self._next = 0
        self._repeats: dict[str, list] = {}      # command -> [entry, start_s, n]
        self._seq = {"MOTORS": 0, "HEARTBEAT": 0}
        self._references = references
        self.radio = link.LinkParser("down")
        self.camera = camera_proto.CameraParser()
        self.keep_packets = keep_packets
        self.received: list = []                 # (t_s, "radio"|"camera", Packet) if keep_packets
        self.sent: dict[str, int] = {}           # command -> packets sent (a count: flat memory)
        self.last_imu: dict | None = None
        self.last_gps: dict | None = None
        self.last_track: dict | None = None
        self.imu_packets = 0
        self.gps_packets = 0
        self.track_packets = 0

    # -- the slot's interface --------------------------------------------------------------------
    def feed_radio(self, data: bytes, t_s: float) -> None:
        for p in self.radio.feed(data):
            if p.name == "IMU":
                self.imu_packets += 1
                self.last_imu = p.fields
            elif p.name == "GPS":
                self.gps_packets += 1
                self.last_gps = p.fields
            if self.keep_packets:
                self.received.append((t_s, "radio", p))

    def feed_camera(self, data: bytes, t_s: float) -> None:
        for p in self.camera.feed(data):
            self.track_packets += 1
            self.last_track = p.fields
            if self.keep_packets:
                self.received.append((t_s, "camera", p))

    def tick(self, t_s: float) -> bytes:
        out = bytearray()
        entries = self.entries
        while self._next < len(entries) and entries[self._next].at_s <= t_s + EPS_S:
            e = entries[self._next]
            self._next += 1
            if e.command == "SILENCE":
                self._repeats.clear()
                self._count_sent("SILENCE")
            elif e.repeat_hz > 0:
                self._repeats[e.command] = [e, e.at_s, 0]
            else:
                self._repeats.pop(e.command, None)
                out += self._packet(e, t_s)
        for command in list(self._repeats):
            rep = self._repeats[command]
            e, start, n = rep
            due = start + n / e.repeat_hz
            while due <= t_s + EPS_S:
                if e.until_s is not None and due >= e.until_s - EPS_S:
                    del self._repeats[command]
                    break
                out += self._packet(e, t_s)
                n += 1
                due = start + n / e.repeat_hz
            else:
                rep[2] = n
        return bytes(out)

    def _count_sent(self, command: str) -> None:
        self.sent[command] = self.sent.get(command, 0) + 1

    def _packet(self, e: ScriptEntry, t_s: float) -> bytes:
        self._count_sent(e.command)
        if e.command == "RAW":
            return e.raw
        seq = self._seq.get(e.command, 0)
        if e.command in self._seq:
            self._seq[e.command] = seq + 1
        return link.encode(e.command, _autofill(e.command, e.fields, t_s, seq))

    # -- for the summary --------------------------------------------------------------------------
    def references(self, t_s: float):
        return self._references

    def link_stats(self) -> dict:
        return {"radio": self.radio.stats, "camera": self.camera.stats}

    def stats(self) -> dict:
        return {"kind": "scripted", "sent": dict(self.sent), "imu_packets": self.imu_packets,
                "gps_packets": self.gps_packets, "track_packets": self.track_packets,
                "last_imu": self.last_imu}
