"""The ground station's core as a peer that is watched: the signals a fault campaign reads
(firmware_emu/campaign/, docs/faults.md "Fault campaign"), recorded as the flight goes.

    peer = WatchedStationPeer(scenario, ["gs:radio", "status:motor_timeout", "count:radio.checksum_errors"])
    Bench(scenario, peer=peer).run()
    peer.transitions -> {"gs:radio": [(t_s, True), (t_s, False), ...], ...}
    peer.sent_motors -> [(t_s, motor1_permille, motor2_permille), ...]   # every MOTORS written

A signal is read after every tick (each peer slice, 10 ms of virtual time), from the station's
own state, never changing it (the snapshot is a read; the IMU status comes from the packet
listener the audit uses too):
- `status:<bit>`: a gondola status bit (protocol.link.STATUS) of the latest IMU packet the
  station accepted, in its fault state (groundstation/core/status.py's `fault_when`: `gps_fix`
  and `compass_ok` clear, the others set);
- `gs:<key>`: `key` among the station's faults in force (`snapshot().faults`, docs/faults.md);
- `count:<port>.<counter>`: a counter of the station's port (`radio` or `camera`; a
  PortCounters field, `faulty` or `implausible`) has gone up since the previous slice;
- `gondola:<counter>`: a counter of the gondola's own that the station totals from the IMU
  packets (GondolaView: `cmd_bad`, `gps_bad`, `resets`, ...) has gone up since the previous
  slice. These two kinds are rig additions to the first two: bit errors that never lose a link
  are seen only in the counters (the uplink's only by the firmware's `cmd_bad`).

Only the changes are kept (`transitions`: (t_s, in fault) in time order, the first at the first
slice), so the memory is the number of changes, not the flight's length.
"""
from __future__ import annotations

from groundstation.core.receiver import PortCounters
from groundstation.core.snapshot import GondolaView
from groundstation.core.status import STATUS_BITS
from protocol.link import STATUS, LinkParser

from firmware_emu.bench.ends.peers.ground_station import GroundStationPeer

__all__ = ["WatchedStationPeer", "signal_problem", "STATION_FAULT_KEYS", "COUNTERS", "GONDOLA_COUNTERS"]

# every key groundstation/core/snapshot.py's station_faults can put in `faults`
STATION_FAULT_KEYS = tuple(sorted({"radio", "camera_link", "compass", "camera", "wind_vane",
                                   "heading_control", "position_control"}
                                  | {b.fault for b in STATUS_BITS}))
COUNTERS = tuple(name for name, kind in PortCounters.__annotations__.items()
                 if kind == "int") + ("faulty", "implausible")
GONDOLA_COUNTERS = tuple(name for name, kind in GondolaView.__annotations__.items() if kind == "int")
PORTS = ("radio", "camera")
_FAULT_WHEN = {b.name: b.fault_when for b in STATUS_BITS}


def signal_problem(name: object) -> str | None:
    """Why `name` is not a signal this peer can watch (None if it is)."""
    if not isinstance(name, str) or ":" not in name:
        return ("expected \"status:<bit>\", \"gs:<key>\", \"count:<port>.<counter>\" or "
                f"\"gondola:<counter>\", got {name!r}")
    kind, _, what = name.partition(":")
    if kind == "status":
        if what not in STATUS:
            return f"unknown status bit {what!r} (known: {', '.join(b for b in STATUS if b)})"
        if what not in _FAULT_WHEN:
            return f"status bit {what!r} has no fault state in groundstation/core/status.py"
        return None
    if kind == "gs":
        if what not in STATION_FAULT_KEYS:
            return f"unknown station fault {what!r} (known: {', '.join(STATION_FAULT_KEYS)})"
        return None
    if kind == "count":
        port, _, counter = what.partition(".")
        if port not in PORTS or counter not in COUNTERS:
            return (f"expected count:<port>.<counter> with port {' or '.join(PORTS)} and counter one "
                    f"of {', '.join(COUNTERS)}, got {name!r}")
        return None
    if kind == "gondola":
        if what not in GONDOLA_COUNTERS:
            return f"unknown gondola counter {what!r} (known: {', '.join(GONDOLA_COUNTERS)})"
        return None
    return f"unknown signal kind {kind!r} (known: status, gs, count, gondola)"


class WatchedStationPeer(GroundStationPeer):
    def __init__(self, scenario, signals=(), log=None):
        super().__init__(scenario, log=log)
        for s in signals:
            problem = signal_problem(s)
            if problem is not None:
                raise ValueError(f"signal {s!r}: {problem}")
        self.signals = tuple(signals)
        self.transitions: dict[str, list[tuple[float, bool]]] = {s: [] for s in self.signals}
        self._state: dict[str, bool | None] = dict.fromkeys(self.signals)
        self._counts: dict[str, int | None] = dict.fromkeys(self.signals)
        self._status: int | None = None
        self._needs_snapshot = any(s.startswith(("gs:", "count:", "gondola:")) for s in self.signals)
        self._uplink = LinkParser("up")
        self.sent_motors: list[tuple[float, int, int]] = []
        self.slice_hooks: list = []          # f(t_s) after each tick (the campaign's samplers)
        self.core.add_packet_listener(self._on_imu)

    def _on_imu(self, port: str, packet, t_s: float) -> None:
        if packet.name == "IMU":
            self._status = packet.fields["status"]

    def tick(self, t_s: float) -> bytes:
        out = super().tick(t_s)
        if out:
            for p in self._uplink.feed(bytes(out)):
                if p.name == "MOTORS":
                    self.sent_motors.append((t_s, p.fields["motor1_permille"], p.fields["motor2_permille"]))
        if self.signals:
            self._watch(t_s)
        for hook in self.slice_hooks:
            hook(t_s)
        return out

    def _watch(self, t_s: float) -> None:
        snap = self.core.snapshot() if self._needs_snapshot else None
        for name in self.signals:
            kind, _, what = name.partition(":")
            if kind == "status":
                s = self._status
                on = s is not None and bool(s >> STATUS.index(what) & 1) == bool(_FAULT_WHEN[what])
            elif kind == "gs":
                on = what in snap.faults
            else:
                if kind == "count":
                    port, _, counter = what.partition(".")
                    c = getattr(snap.radio_counters if port == "radio" else snap.camera_counters, counter)
                else:
                    c = getattr(snap.gondola, what) if snap.gondola is not None else 0
                last = self._counts[name]
                self._counts[name] = c
                on = last is not None and c > last
            if on != self._state[name]:
                self._state[name] = on
                self.transitions[name].append((t_s, on))
