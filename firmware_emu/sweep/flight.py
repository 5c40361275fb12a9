"""One flight of a sweep, in the worker's own process (no subprocess per flight):

    fly(scenario_toml, scenario_name, overrides, duration_s, seed) -> outcome dict

`scenario_toml` is the scenario file's text, not its path, so that a worker on another machine
(a Dask cluster) needs the rig installed but not the user's files. `overrides` maps --set keys
to values, applied exactly as `airship-emu run --set KEY=VALUE` applies them (each value
written as its TOML literal). The bench is the one `airship-emu run` builds (the ground
station's core as the peer when the scenario has `[groundstation]`), with no outputs written.

The outcome: {"status": "ok" | "error", "error": one line or "", "metrics": {...} | None,
"wall_s", "cpu_s" (this process's CPU seconds), "realtime_factor"}. Any exception of the flight (a scenario the loaders refuse in
this combination of values, a crash mid-run) is an "error" outcome with its one-line message:
a failing point is a row, never the end of a sweep. KeyboardInterrupt and SystemExit pass.
"""
from __future__ import annotations

import pathlib
import time

from plant.config import ScenarioError

__all__ = ["fly", "build_bench", "SaturationRecord", "one_line"]


def one_line(e: BaseException) -> str:
    text = " ".join(str(e).split())
    if isinstance(e, ScenarioError):
        return text
    return f"{type(e).__name__}: {text}" if text else type(e).__name__


def build_bench(scenario_toml: str, scenario_name: str, overrides: dict, duration_s: float,
                seed: int):
    """The bench `airship-emu run --set ...` would fly, built from the scenario's text."""
    from plant.config.files import apply_overrides, parse_scenario

    from ..bench import Bench
    from ..bench.outputs.run import configuration_errors
    from ..bench.kernel.scenario import scenario_from_dict
    from .spec import toml_literal
    sets = [f"{k}={toml_literal(v)}" for k, v in overrides.items()]
    path = pathlib.Path(f"{scenario_name}.toml")
    with configuration_errors():
        data = apply_overrides(parse_scenario(path, scenario_toml.encode("utf-8")), sets)
        scenario = scenario_from_dict(data, duration_s=duration_s, seed=seed, overrides=tuple(sets),
                                      default_name=scenario_name)
        return Bench(scenario)


class SaturationRecord:
    """A lockstep recorder: the seconds (plant steps x step_s) in which the ground station's
    heading output, position output or a motor command was at its limit, as of the latest
    controller sample (GroundStationPeer.saturation). Zero with a peer that has no controllers."""

    def __init__(self, peer, step_s: float):
        self._saturation = peer.saturation if peer is not None else None
        self.step_s = step_s
        self.yaw = self.thrust = self.motor = 0

    def record(self, truth) -> None:
        if self._saturation is None:
            return
        now = self._saturation()
        if now is None:                 # a peer without controllers
            self._saturation = None
            return
        yaw, thrust, motor = now
        self.yaw += yaw
        self.thrust += thrust
        self.motor += motor

    def seconds(self) -> dict:
        return {"yaw": self.yaw * self.step_s, "thrust": self.thrust * self.step_s,
                "motor": self.motor * self.step_s}


def fly(scenario_toml: str, scenario_name: str, overrides: dict, duration_s: float, seed: int) -> dict:
    from .metrics import metrics_from_summary
    t0 = time.perf_counter()
    c0 = time.process_time()
    bench = None
    outcome = None
    try:
        bench = build_bench(scenario_toml, scenario_name, overrides, duration_s, seed)
        saturation = SaturationRecord(bench.peer, bench.params.plant_step_s)
        bench.lockstep.recorders.append(saturation.record)
        bench.run(duration_s)
        wall_s = time.perf_counter() - t0
        summary = bench.summary(wall_s)
        metrics = metrics_from_summary(summary, saturation.seconds())
        outcome = {"status": "ok", "error": "", "metrics": metrics}
    except Exception as e:      # noqa: BLE001 - every failure of a flight is that flight's row
        outcome = {"status": "error", "error": one_line(e), "metrics": None}
    finally:
        if bench is not None:
            try:
                bench.close()
            except Exception as e:      # noqa: BLE001
                if outcome is not None and outcome["status"] == "ok":
                    outcome = {"status": "error", "error": one_line(e), "metrics": None}
    wall_s = time.perf_counter() - t0
    outcome["wall_s"] = wall_s
    outcome["cpu_s"] = time.process_time() - c0      # (the journal's, for benchmarks: not a column)
    outcome["realtime_factor"] = duration_s / wall_s if outcome["status"] == "ok" and wall_s > 0 else None
    return outcome
