"""`python -m plant simulate`: fly a scenario alone and write the truth trajectory as CSV."""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass

from plant.config import ScenarioError, load_scenario, plant_from_scenario, thrust_from_table
from plant.config.bounds import check_duration
from plant.divergence import PlantDiverged, is_physical
from plant.plant import DEFAULT_STEP_S, Plant

COLUMNS = ["t_s", "x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg", "u_mps", "v_mps", "w_mps",
           "p_rps", "q_rps", "r_rps", "tether_tension_n", "wind_n_mps", "wind_e_mps", "wind_d_mps",
           "motor1_n", "motor2_n", "on_ground"]
TOP_LEVEL = {"name", "description", "duration_s", "seed"}
PLANT_TABLES = {"airship", "tether", "wind", "initial", "thrust"}
# Sections docs/architecture.md gives to other owners (firmware_emu's bench reads them: the list
# is firmware_emu.bench.kernel.scenario.SECTIONS without the plant's, checked by tests/plant/test_config.py).
# `plant simulate` flies only a scenario's plant part and leaves their contents to their owners.
OWNED_ELSEWHERE = {"gondola", "gps", "compass", "sensors", "motors", "radio", "camera", "faults",
                   "groundstation", "bench", "summary"}
OWNED_ELSEWHERE_ARRAYS = {"operator", "script"}     # [[operator]], [[script]]: arrays of tables


@dataclass
class Run:
    plant: Plant
    thrust: object
    duration_s: float
    name: str


def prepare(scenario: str, duration_s: float | None = None, seed: int | None = None,
            overrides: list[str] | None = None, step_s: float = DEFAULT_STEP_S) -> Run:
    data = load_scenario(scenario, overrides)
    for key, value in data.items():
        if key in OWNED_ELSEWHERE or key in OWNED_ELSEWHERE_ARRAYS:
            continue                       # another package's section: not ours to read
        if key in PLANT_TABLES and not isinstance(value, dict):
            raise ScenarioError(f"{key}: expected a table ([{key}]), got {value!r}")
        if isinstance(value, dict):
            if key not in PLANT_TABLES:
                known = sorted(PLANT_TABLES | OWNED_ELSEWHERE | OWNED_ELSEWHERE_ARRAYS)
                raise ScenarioError(f"{key}: unknown section (known: {', '.join(known)})")
        elif key not in TOP_LEVEL:
            raise ScenarioError(f"{key}: unknown top-level key (known: {', '.join(sorted(TOP_LEVEL))})")
    setup = plant_from_scenario(data, seed)
    # the file's duration_s is checked even when --duration replaces it: a bad file is a bad file
    scenario_duration_s = check_duration("duration_s", data.get("duration_s", 60.0))
    duration_s = (scenario_duration_s if duration_s is None
                  else check_duration("--duration", duration_s))     # (bounds.py: one day)
    thrust = thrust_from_table(data.get("thrust", {}), setup.params.airship.motor_yaw_arm_m)
    plant = Plant(setup.params, setup.wind, setup.initial, step_s=step_s)
    return Run(plant, thrust, duration_s, data.get("name", scenario))


def thrust_changes(thrust, step_s: float) -> list[tuple[int, tuple[float, float]]]:
    """(grid step n, thrust pair from step n on) for each change of the schedule `thrust`.

    The plant holds its inputs over a step, so a change takes effect at the first grid point at or
    after its time (a change at 10.52 s acts from 10.55 s on a 50 ms grid). `plant simulate` and the
    solve_ivp check (plant.validation) both change the thrust here, at the same instant."""
    steps = sorted({max(0, math.ceil(t / step_s - 1e-9)) for t in thrust.times_s if t != float("-inf")})
    return [(n, thrust.at(n * step_s + 1e-9 * step_s)) for n in steps]


def trajectory(run: Run, rate_hz: float):
    """Fly `run`, yielding one row (COLUMNS) per output sample as it is reached; nothing is kept.

    The rate is checked at once (ScenarioError). Iterating raises PlantDiverged at the first row
    whose state is not finite or not physical; the rows before it have been yielded."""
    p = run.plant
    steps_per_row = 1.0 / (rate_hz * p.step_s)
    k = round(steps_per_row)
    if k < 1 or abs(steps_per_row - k) > 1e-9 * steps_per_row:
        raise ScenarioError(f"rate: 1/rate must be a whole number of plant steps ({p.step_s} s), got {rate_hz} Hz")
    return _rows(run, k)


def _rows(run: Run, k: int):
    p = run.plant
    length_m = p.params.airship.length_m
    changes = thrust_changes(run.thrust, p.step_s)
    n_end = math.floor(run.duration_s / p.step_s + 1e-9)
    n = 0
    p.set_thrust(*run.thrust.at(0.0))
    ci = 0
    while True:
        if n % k == 0:
            tr = p.truth()
            if not is_physical(tr, length_m):
                raise PlantDiverged(tr.t_s, p.step_s)
            yield [tr.t_s, *tr.position_ned_m, math.degrees(tr.roll_rad), math.degrees(tr.pitch_rad),
                   tr.heading_deg, *tr.velocity_body_mps, *tr.rates_body_rps, tr.tether_tension_n,
                   *tr.wind_ned_mps, *tr.thrust_n, int(tr.on_ground)]
        if n >= n_end:
            return
        while ci < len(changes) and changes[ci][0] <= n:
            p.set_thrust(*changes[ci][1])
            ci += 1
        try:
            p.step()
        except FloatingPointError:
            raise PlantDiverged((n + 1) * p.step_s, p.step_s) from None
        n += 1


def simulate(run: Run, rate_hz: float) -> list[list]:
    """Every row of trajectory(run, rate_hz), as a list (for tests and short runs)."""
    return list(trajectory(run, rate_hz))


def write_csv(run: Run, path: str, rate_hz: float) -> int:
    """Stream the trajectory to the CSV file `path`, row by row; returns the number of rows."""
    rows = trajectory(run, rate_hz)          # a bad rate fails here, before the file is made
    n = 0
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(COLUMNS)
        for row in rows:
            w.writerow([f"{v:.6g}" if isinstance(v, float) else v for v in row])
            n += 1
    return n
