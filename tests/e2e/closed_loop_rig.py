"""Flying a closed-loop scenario in-process for the e2e tests: the bench with the ground
station's core as its peer, the truth recorded beside the references in force, and the core's
control records kept (its flight log, in memory)."""
from __future__ import annotations

import io
import math
from dataclasses import dataclass

from firmware_emu.bench import Bench, load_scenario
from firmware_emu.bench.ends.peers.ground_station import GroundStationPeer
from firmware_emu.bench.outputs.truth_record import TruthRecord
from protocol.log import LogWriter, read_log, decode_record


@dataclass
class Flight:
    summary: dict
    rows: list                 # TruthRecord rows at 10 Hz
    control: list              # the core's CONTROL records (dicts), in order
    peer: GroundStationPeer

    def times(self):
        return [r[0] for r in self.rows]

    def heading_error(self):
        """(t, ref - heading wrapped to +-180) where a heading reference is in force."""
        return [(r[0], (r[5] - r[4] + 180.0) % 360.0 - 180.0) for r in self.rows if r[5] is not None]

    def heading_minus_wind(self):
        return [(r[0], (r[8] - r[4] + 180.0) % 360.0 - 180.0) for r in self.rows if r[8] is not None]

    def distance_from_reference(self):
        return [(r[0], math.hypot(r[6] - r[1], r[7] - r[2])) for r in self.rows if r[6] is not None]

    def distance_from_anchor(self):
        return [(r[0], math.hypot(r[1], r[2])) for r in self.rows]


def fly(name: str, duration_s: float | None, overrides=(), seed=None, on_packet=None, edit=None) -> Flight:
    """The scenario flown (duration_s None: its own). `on_packet(port, packet, t_s)`: a listener on
    the ground station's packets; `edit(scenario)`: changes the loaded scenario before the flight."""
    scenario = load_scenario(name, list(overrides), duration_s=duration_s, seed=seed)
    if edit is not None:
        edit(scenario)
    buffer = io.BytesIO()
    log = LogWriter(buffer)
    peer = GroundStationPeer(scenario, log=log)
    if on_packet is not None:
        peer.add_packet_listener(on_packet)
    bench = Bench(scenario, peer=peer)
    truth = TruthRecord(bench.errors.references)
    bench.lockstep.recorders.append(truth.record)
    try:
        bench.run()
        summary = bench.summary(None)
    finally:
        bench.close()
    records, _ = read_log(buffer.getvalue())
    control = [d for d in (decode_record(r) for r in records)
               if isinstance(d, dict) and "u1_nm" in d]
    return Flight(summary, truth.rows, control, peer)


def within(series, t0, t1):
    return [v for t, v in series if t0 <= t < t1]


def first_time(series, predicate, after_s=0.0):
    for t, v in series:
        if t >= after_s and predicate(v):
            return t
    return None
