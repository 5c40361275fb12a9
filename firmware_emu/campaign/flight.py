"""One flight of a campaign, in the worker's own process: the base scenario with one row's fault
added to its `[[faults.events]]` (or none: the fault-free reference), flown closed loop with the
ground station's core as the peer, watched, and returned as a record the verdicts read.

    fly_row(base, overrides, duration_s, seed, row_dict | None) -> record (a dict of plain values
                                                                    and numpy arrays)

The bench is the one `airship-emu run` builds for the scenario (Bench, the in-process plant),
with no outputs written. What is watched, none of it changing the flight (every figure is
read, never written):
- at each plant step (the lockstep, 50 Hz): the heading and position errors exactly as
  summary.json's statistics take them (the values the bench's ErrorStats just added: NaN while
  no reference is held) and the thrust of each motor as the plant got it;
- at each peer slice (10 ms): the station's signals (station_watch.py), every MOTORS the station
  wrote, and the firmware's applied command per motor (its changes);
- every MOTORS the firmware accepted (the uplink's listeners, as the bench's audit).
"""
from __future__ import annotations

import copy
import math
import time

import numpy as np

from plant.config import ScenarioError

from ..sweep.flight import one_line

__all__ = ["fly_row", "build_row_scenario"]


def build_row_scenario(base: str, overrides, duration_s, seed, row: dict | None):
    """The base scenario (a built-in name or a file, with --set overrides) with the row's fault
    appended to its [[faults.events]]."""
    from ..bench.kernel.scenario import load_scenario, scenario_from_dict
    scenario = load_scenario(base, list(overrides), duration_s=duration_s, seed=seed)
    if row is None:
        return scenario
    data = copy.deepcopy(scenario.data)
    faults = dict(data.get("faults", {}))
    event = {"at_s": row["at_s"], "until_s": row["until_s"], "target": row["target"], **row["settings"]}
    faults["events"] = list(faults.get("events", [])) + [event]
    data["faults"] = faults
    return scenario_from_dict(data, path=scenario.path, overrides=scenario.overrides,
                              source_crc32=scenario.source_crc32, default_name=scenario.name)


class _Series:
    """Growing columns of floats (a list per column; numpy at the end)."""

    def __init__(self, *names):
        self.names = names
        self.cols = [[] for _ in names]

    def add(self, *values):
        for col, v in zip(self.cols, values):
            col.append(v)

    def arrays(self) -> dict:
        return {n: np.asarray(c, dtype=float) for n, c in zip(self.names, self.cols)}


def fly_row(base: str, overrides, duration_s, seed, row: dict | None) -> dict:
    from ..bench import Bench
    from ..bench.ends.peers.station_watch import WatchedStationPeer
    from ..bench.outputs.run import configuration_errors
    t0 = time.perf_counter()
    record: dict = {"row": None if row is None else row["name"], "survived": False, "error": "",
                    "simulated_s": 0.0}
    errors = _Series("t_s", "heading_deg", "position_m")
    thrust = _Series("t_s", "motor1_n", "motor2_n")
    applied = _Series("t_s", "motor1_permille", "motor2_permille")
    accepted: list[float] = []
    bench = peer = None
    try:
        with configuration_errors():
            scenario = build_row_scenario(base, overrides, duration_s, seed, row)
            if "groundstation" not in scenario.data or scenario.script:
                raise ScenarioError(f"--scenario {base}: a campaign's base needs the ground station "
                                    "([groundstation], no [[script]]): its answers are what is judged")
            peer = WatchedStationPeer(scenario, () if row is None else row["detected_by"])
            bench = Bench(scenario, peer=peer)
        fcy = bench.fcy_hz
        sched = bench.mcu.sched
        stats = bench.errors
        heading, position = stats.heading.whole, stats.position.whole
        seen = [0, 0]

        def on_step(truth):     # after the bench's ErrorStats.record (appended before this)
            h = heading.last if heading.n > seen[0] else math.nan
            p = position.last if position.n > seen[1] else math.nan
            seen[0], seen[1] = heading.n, position.n
            errors.add(truth.t_s, h, p)
        bench.lockstep.recorders.append(on_step)
        plant_thrust = bench.lockstep.thrust

        def thrust_seen(t_s):
            m1, m2 = plant_thrust(t_s)
            thrust.add(t_s, m1, m2)
            return m1, m2
        bench.lockstep.thrust = thrust_seen
        fw = bench.board.firmware
        motors = fw.motors
        last = [None]

        def on_slice(t_s):
            a = (motors.applied[1], motors.applied[2])
            if a != last[0]:
                last[0] = a
                applied.add(t_s, *a)
        peer.slice_hooks.append(on_slice)
        fw.uplink.listeners.append(
            lambda p: p.name == "MOTORS" and accepted.append(sched.now / fcy))
        mp = bench.board.esc1.params, bench.board.esc2.params
        record["motor"] = [{"max_forward_thrust_n": p.max_forward_thrust_n,
                            "reverse_efficiency": p.reverse_efficiency,
                            "thrust_curve_exponent": p.thrust_curve_exponent,
                            "speed_time_constant_s": p.speed_time_constant_s} for p in mp]
        record["motor_timeout_ms"] = fw.params.motor_timeout_ms
        record["stated_bands"] = {"heading_deg": bench.summary_params.heading_band_deg,
                                  "position_m": bench.summary_params.position_band_m}
        bench.run(scenario.duration_s)
        record["simulated_s"] = bench.now_s
        summary = bench.summary(time.perf_counter() - t0)
        record["trust"] = {k: {"accepted": v["accepted"], "accepted_corrupt": v["accepted_corrupt"]}
                           for k, v in summary["trust"].items()}
        snap = peer.core.snapshot()
        record["implausible"] = {"radio": snap.radio_counters.implausible,
                                 "camera": snap.camera_counters.implausible}
        record["faults_switched"] = summary["faults"]["switched"]
        record["survived"] = record["simulated_s"] >= scenario.duration_s - 1e-9
        if not record["survived"]:
            record["error"] = f"the run stopped at {record['simulated_s']:.3f} s"
    except ScenarioError:
        raise                   # a bad base or row: the campaign's one line, not a verdict
    except Exception as e:      # noqa: BLE001 - a crash mid-flight is this row's "survived" verdict
        record["error"] = one_line(e)
        if bench is not None:
            record["simulated_s"] = bench.now_s
    finally:
        if bench is not None:
            try:
                bench.close()
            except Exception as e:      # noqa: BLE001
                record["survived"] = False
                record["error"] = record["error"] or one_line(e)
    record["errors"] = errors.arrays()
    record["thrust"] = thrust.arrays()
    record["applied"] = applied.arrays()
    record["accepted_motors_s"] = np.asarray(accepted, dtype=float)
    record["sent_motors"] = np.asarray(peer.sent_motors if peer is not None else [], dtype=float).reshape(-1, 3)
    record["transitions"] = {} if peer is None else {k: list(v) for k, v in peer.transitions.items()}
    record["wall_s"] = time.perf_counter() - t0
    return record
