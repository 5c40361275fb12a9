"""Flying a scenario with device faults for the e2e fault tests, in-process with the ground
station's core as the peer: what the firmware sent (the station's flight log: every IMU and GPS
packet with the time it arrived), what the station made of it (its notes, and its snapshot's
`faults` sampled every 0.1 s), its CONTROL records, and the truth at 10 Hz."""
from __future__ import annotations

import io
import json
from dataclasses import dataclass

from firmware_emu.bench import Bench, load_scenario
from firmware_emu.bench.ends.peers.ground_station import GroundStationPeer
from firmware_emu.bench.ends.peers.registry import make_peer
from firmware_emu.bench.outputs.truth_record import TruthRecord
from protocol import link
from protocol.log import LogWriter, decode_record, read_log

# the station's core flies every scenario here; a scenario's scripted [[script]] is dropped
NO_SCRIPT = ("script=[]",)


def events_toml(events) -> str:
    """`faults.events=[...]` for an override, from dicts."""
    def value(v):
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(v)
    return "faults.events=[" + ", ".join(
        "{" + ", ".join(f"{k}={value(v)}" for k, v in e.items()) + "}" for e in events) + "]"


@dataclass
class FaultFlight:
    summary: dict
    imu: list            # (t_s arrived at the station, fields)
    gps: list            # (t_s, fields)
    notes: list          # (t_s, dict): the station's events
    control: list        # (t_s, dict): its CONTROL records
    faults: list         # (t_s, dict): the station's snapshot().faults, every 0.1 s
    truth: list          # TruthRecord rows (t, north, east, down, heading, ..., thrust1, thrust2, ...)
    board: object        # the run's GondolaBoard (its devices, firmware and MCU, after the run)
    snapshot: object     # the station's Snapshot at the end (None with the scripted peer)

    def imu_between(self, t0, t1):
        return [f for t, f in self.imu if t0 <= t < t1]

    def gps_between(self, t0, t1):
        return [f for t, f in self.gps if t0 <= t < t1]

    def status_first(self, bit: str, value: int, after_s: float):
        """The arrival time of the first IMU packet after `after_s` whose `bit` is `value`."""
        mask = 1 << link.STATUS.index(bit)
        return next((t for t, f in self.imu if t >= after_s and bool(f["status"] & mask) == bool(value)),
                    None)

    def status_share(self, bit: str, t0: float, t1: float) -> float:
        mask = 1 << link.STATUS.index(bit)
        packets = self.imu_between(t0, t1)
        return sum(1 for f in packets if f["status"] & mask) / len(packets)

    def fault_first(self, key: str, present: bool, after_s: float):
        """The first sample time after `after_s` when the station's faults have (or lack) `key`."""
        return next((t for t, f in self.faults if t >= after_s and (key in f) == present), None)

    def fault_share(self, key: str, t0: float, t1: float) -> float:
        samples = [f for t, f in self.faults if t0 <= t < t1]
        return sum(1 for f in samples if key in f) / len(samples)

    def event_times(self, event: str, **match):
        return [t for t, n in self.notes if n.get("event") == event
                and all(n.get(k) == v for k, v in match.items())]


def fault_flight(scenario: str, duration_s: float, events, overrides=NO_SCRIPT,
                 seed=None, scripted: bool = False) -> FaultFlight:
    """`scripted`: the scenario's scripted peer instead of the station (no log, notes, faults)."""
    s = load_scenario(scenario, [*overrides, events_toml(events)], duration_s=duration_s, seed=seed)
    buffer = io.BytesIO()
    peer = make_peer("scripted", s, None) if scripted else GroundStationPeer(s, log=LogWriter(buffer))
    bench = Bench(s, peer=peer)
    truth = TruthRecord(bench.errors.references)
    faults = []
    every = max(1, round(0.1 / bench.params.plant_step_s))
    steps = [0]

    def sample(state):
        steps[0] += 1
        if steps[0] % every == 0 and not scripted:
            faults.append((state.t_s, dict(peer.core.snapshot().faults)))
    bench.lockstep.recorders.extend((truth.record, sample))
    try:
        bench.run()
        summary = bench.summary(None)
    finally:
        bench.close()
    imu, gps, notes, control = [], [], [], []
    parser = link.LinkParser("down")
    for r in read_log(buffer.getvalue())[0] if not scripted else ():
        t = r.t_us / 1e6
        if r.stream == "radio-down":
            for p in parser.feed(r.data):
                (imu if p.name == "IMU" else gps).append((t, p.fields))
        elif r.stream == "note":
            text = decode_record(r)
            if text.startswith("{"):
                notes.append((t, json.loads(text)))
        elif r.stream == "control":
            control.append((t, decode_record(r)))
    snapshot = None if scripted else peer.core.snapshot()
    return FaultFlight(summary, imu, gps, notes, control, faults, truth.rows, bench.board, snapshot)
