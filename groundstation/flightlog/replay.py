"""Read a flight log back into packets and calibrated readings (for the CSV export and the plots).

Each stream is re-parsed with the same protocol parser the live core used, fed the logged
chunks in order, so every packet comes back with the time it arrived at live. Calibrated values
come from the same functions the core uses (`groundstation.core.readings`) with the
configuration the log recorded at its start (its `log_start` note) and the tether lengths its
later notes record, so a CSV's calibrated columns are what the operator saw. A damaged log is
read as far as it goes: protocol's reader recovers every intact record and reports the rest.
A file with neither a log header nor any intact record is not a flight log at all (random
bytes, an empty file, a text file): `FlightData.require_flight_log()` raises `NotAFlightLog`
for it, and the export and the plots call it before writing anything.
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any, Iterator

from protocol.camera import CameraParser
from protocol.control_record import CONTROL, decode_control
from protocol.link import LinkParser
from protocol.log import VERSION, LogReader
from protocol.sigframe import Packet

from groundstation.calibration import Calibration
from groundstation.config import ConfigError, GroundStationConfig
from groundstation.core.readings import (CameraReading, GpsReading, ImuReading, camera_reading,
                                         gps_reading, imu_reading)


class NotAFlightLog(ValueError):
    """The file holds nothing a flight log would: no log header and no intact record."""


class _LogStatus:
    """What a pass over a log found out about the file itself (`report`, `port_stats`, and the
    control records of the wrong size it skipped: how many, and the first as (t_s, size))."""

    report: dict[str, Any]
    port_stats: dict[str, dict[str, Any]]
    bad_control_count: int = 0
    bad_control_first: tuple[float, int] | None = None

    def not_a_flight_log(self) -> str | None:
        """Why this file is not a flight log, or None if it is one (however damaged).

        A damaged log keeps records after a bad header (they carry their own CRC), so only a
        file whose header is not a log's *and* that gave no intact record is refused.
        """
        r = self.report
        header = r.get("header")
        if header in ("ok", None) or r.get("frames", 0) > 0:
            return None
        if header == "missing":
            reason = "the file is empty"
        elif header == "truncated":
            reason = f"the file ends inside the log header, after {r.get('bytes_in', 0)} bytes"
        elif header == "unsupported-version":
            reason = (f"log format version {r.get('version')} without a record this reader "
                      f"(version {VERSION}) can read")
        else:
            reason = f"no log header and no intact record in its {r.get('bytes_in', 0)} bytes"
        return f"not a flight log ({reason})"

    def require_flight_log(self, source: object = None) -> None:
        """NotAFlightLog, naming the file (if source is a path) and why, unless this is a log."""
        reason = self.not_a_flight_log()
        if reason is not None:
            where = os.fspath(source) if isinstance(source, (str, os.PathLike)) else None
            raise NotAFlightLog(f"{where}: {reason}" if where else reason)

    def damage(self) -> list[str]:
        """Human-readable lines about what could not be read (empty if the log is intact)."""
        r = self.report
        lines = []
        if r.get("header") not in ("ok", None):
            lines.append(f"log header: {r['header']}")
        tail = r.get("tail_bytes") or 0
        gaps = r.get("gaps") or []
        middle = [g for g in gaps if g[0] + g[1] < r.get("bytes_in", 0)]
        if middle:
            total = sum(g[1] for g in middle)
            lines.append(f"{total} damaged bytes in {len(middle)} place(s) inside the log "
                         f"(first at offset {middle[0][0]}) were skipped")
        if tail:
            lines.append(f"the log ends with {tail} bytes that are not a whole record "
                         f"(cut off mid-record at offset {r['bytes_in'] - tail}); ignored")
        if self.bad_control_count:
            t_s, size = self.bad_control_first
            lines.append(f"{self.bad_control_count} control record(s) of the wrong size skipped "
                         f"(the first at {t_s:g} s: {size} bytes, expected {CONTROL.size})")
        for stream, stats in self.port_stats.items():
            faults = sum(stats.get(k, 0) for k in
                         ("checksum_errors", "length_errors", "stop_errors", "field_errors",
                          "truncated"))
            if faults:
                lines.append(f"{stream}: {faults} faulty packet(s) in the logged bytes "
                             f"(as received live)")
        return lines


@dataclass
class FlightData(_LogStatus):
    """Everything a log holds, in arrival order per stream, in memory. Times in seconds."""

    config: GroundStationConfig
    imu: list[tuple[Packet, ImuReading]] = field(default_factory=list)
    gps: list[tuple[Packet, GpsReading]] = field(default_factory=list)
    camera: list[tuple[Packet, CameraReading]] = field(default_factory=list)
    uplink: list[tuple[float, Packet]] = field(default_factory=list)
    control: list[dict[str, Any]] = field(default_factory=list)   # CONTROL fields + "t_log_s"
    notes: list[tuple[float, str]] = field(default_factory=list)
    report: dict[str, Any] = field(default_factory=dict)
    port_stats: dict[str, dict[str, Any]] = field(default_factory=dict)

    def events(self) -> Iterator[tuple]:
        """The same events as LogReplay.events(), from memory: in order within each kind (the
        kinds one after another, which is all the export and the plots rely on)."""
        for p, r in self.imu:
            yield "imu", r.t_s, p, r
        for p, r in self.gps:
            yield "gps", r.t_s, p, r
        for p, r in self.camera:
            yield "camera", r.t_s, p, r
        for t, p in self.uplink:
            yield "uplink", t, p, None
        for c in self.control:
            yield "control", c["t_log_s"], c, None
        for t, text in self.notes:
            yield "note", t, text, None


class LogReplay(_LogStatus):
    """A log read back as a stream of events, holding none of them: what the CSV export and the
    plots read, so that their memory does not grow with the flight's length.

        replay = LogReplay(path)
        for kind, t_s, a, b in replay.events():   # one pass over the file per call
            ...
        replay.config, replay.report, replay.port_stats, replay.damage()   # after a pass

    Events, in log order: ("imu" | "gps" | "camera", t_s, packet, reading), ("uplink", t_s,
    packet, None), ("control", t_s, CONTROL fields + "t_log_s", None), ("note", t_s, text,
    None). `config` is the configuration in force at the end of the pass (the last `log_start`
    note's), unless one was given. The file is opened here once, so that a log that cannot be
    read is refused before anything is written.
    """

    def __init__(self, path: str | os.PathLike | bytes,
                 config: GroundStationConfig | None = None) -> None:
        if isinstance(path, (str, os.PathLike)):
            open(path, "rb").close()
        self.path = path
        self._given = config
        self.config = config or GroundStationConfig()
        self.report: dict[str, Any] = {}
        self.port_stats: dict[str, dict[str, Any]] = {}

    def events(self) -> Iterator[tuple]:
        reader = LogReader(self.path)
        parsers = {1: LinkParser("down"), 2: LinkParser("up"), 3: CameraParser()}
        config = self._given or GroundStationConfig()
        cal = Calibration(config.calibration)
        tether_m = config.tether_length_m
        fixed_config = self._given is not None
        last_t = {1: 0.0, 2: 0.0, 3: 0.0}
        self.bad_control_count = 0
        self.bad_control_first = None

        def take(sid: int, packets: list[Packet], t_s: float) -> Iterator[tuple]:
            for p in packets:
                if sid == 1 and p.name == "IMU":
                    yield "imu", t_s, p, imu_reading(p.fields, t_s, cal)
                elif sid == 1:
                    yield "gps", t_s, p, gps_reading(p.fields, t_s, cal)
                elif sid == 3:
                    yield "camera", t_s, p, camera_reading(p.fields, t_s, cal, tether_m,
                                                           config.camera_height_m)
                else:
                    yield "uplink", t_s, p, None

        for record in reader:
            t_s = record.t_us / 1e6
            sid = record.stream_id
            if sid in parsers:
                last_t[sid] = t_s
                packets = parsers[sid].feed(record.data)
                if packets:
                    yield from take(sid, packets, t_s)
            elif sid == 4:
                try:
                    fields = decode_control(record.data)
                except ValueError:      # a control record of the wrong size: skipped, and told
                    if not self.bad_control_count:
                        self.bad_control_first = (t_s, len(record.data))
                    self.bad_control_count += 1
                    continue
                fields["t_log_s"] = t_s
                yield "control", t_s, fields, None
            elif sid == 5:
                text = record.data.decode("utf-8", errors="replace")
                yield "note", t_s, text, None
                event = _event(text)
                if event is None:
                    continue
                if event.get("event") == "log_start" and not fixed_config:
                    logged = _config_from_note(event.get("config"))
                    if logged is not None:
                        config = self.config = logged
                        cal = Calibration(logged.calibration)
                    tether_m = float(event.get("tether_length_m", config.tether_length_m))
                elif event.get("event") == "tether_length":
                    tether_m = float(event["tether_length_m"])
        port_stats = {}
        for sid, name in ((1, "radio-down"), (2, "radio-up"), (3, "camera")):
            yield from take(sid, parsers[sid].finish(), last_t[sid])
            port_stats[name] = parsers[sid].stats
        self.config = config
        self.port_stats = port_stats
        self.report = reader.report or {}


def replay_log(path: str | os.PathLike | bytes,
               config: GroundStationConfig | None = None) -> FlightData:
    """Decode a whole log into memory (FlightData). `config` overrides the one the log
    recorded. The export and the plots stream instead (LogReplay)."""
    replay = LogReplay(path, config)
    data = FlightData(config=replay.config)
    lists = {"imu": data.imu, "gps": data.gps, "camera": data.camera}
    for kind, t_s, a, b in replay.events():
        if kind in lists:
            lists[kind].append((a, b))
        elif kind == "uplink":
            data.uplink.append((t_s, a))
        elif kind == "control":
            data.control.append(a)
        else:
            data.notes.append((t_s, a))
    data.config = replay.config
    data.port_stats = replay.port_stats
    data.report = replay.report
    data.bad_control_count = replay.bad_control_count
    data.bad_control_first = replay.bad_control_first
    return data


def _event(text: str) -> dict[str, Any] | None:
    try:
        value = json.loads(text)
    except ValueError:
        return None
    return value if isinstance(value, dict) else None


def _config_from_note(mapping: Any) -> GroundStationConfig | None:
    if not isinstance(mapping, dict):
        return None

    def drop_none(table: dict) -> dict:
        return {k: (drop_none(v) if isinstance(v, dict) else v)
                for k, v in table.items() if v is not None}
    try:
        return GroundStationConfig.from_mapping(drop_none(mapping))
    except ConfigError:
        return None
