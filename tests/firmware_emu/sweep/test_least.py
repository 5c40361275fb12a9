"""[report] least: the least value of an axis held in every seed at it and at every value above,
per combination of the other axes; and the plots drawn from a table (no flights here: the
tables are made up, so each answer is known)."""
import pytest

from firmware_emu.sweep.least import least_table
from firmware_emu.sweep.metrics import NUMERIC_METRICS
from firmware_emu.sweep.plots import write_plots
from firmware_emu.sweep.spec import load_spec

SPEC = """\
scenario = "thesis-wind-3-30"
duration_s = 5
seeds = [1, 2]
[axes]
"wind.speed_mps" = [1.0, 3.0]
"motors.max_forward_thrust_n" = [1.0, 2.0, 3.0]
[report]
least = "motors.max_forward_thrust_n"
"""


def row(wind, thrust, seed, held, status="ok", yaw_s=0.0):
    r = {"point": 0, "wind.speed_mps": wind, "motors.max_forward_thrust_n": thrust, "seed": seed,
         "status": status, "error": "" if status == "ok" else "boom", "wall_s": 1.0,
         "realtime_factor": 5.0}
    for name in NUMERIC_METRICS:
        r[name] = None if status != "ok" else float(thrust)
    if status == "ok":
        r["yaw_saturated_s"] = yaw_s
        r["position_error_max_m"] = 0.5 if held else 3.0
    r["held"] = None if status != "ok" else held
    return r


@pytest.fixture
def spec(tmp_path):
    (tmp_path / "s.toml").write_text(SPEC)
    return load_spec(tmp_path / "s.toml")


def test_least_is_held_in_every_seed_there_and_above(spec):
    rows = [
        # 1 m/s: 1 N holds in seed 1 only, 2 N and 3 N in both -> least 2 N
        row(1.0, 1.0, 1, True), row(1.0, 1.0, 2, False),
        row(1.0, 2.0, 1, True, yaw_s=4.0), row(1.0, 2.0, 2, True, yaw_s=2.0),
        row(1.0, 3.0, 1, True), row(1.0, 3.0, 2, True),
        # 3 m/s: 1 N holds (luck), 2 N does not, 3 N errors in one seed -> none holds
        row(3.0, 1.0, 1, True), row(3.0, 1.0, 2, True),
        row(3.0, 2.0, 1, False), row(3.0, 2.0, 2, False),
        row(3.0, 3.0, 1, True), row(3.0, 3.0, 2, False, status="error"),
    ]
    table = {r["wind.speed_mps"]: r for r in least_table(spec, rows)}
    assert table[1.0]["least"] == 2.0 and table[1.0]["values_held"] == 2
    assert table[1.0]["yaw_saturated_s_at_least"] == pytest.approx(3.0)    # the mean of the seeds
    assert table[3.0]["least"] is None and table[3.0]["values_held"] == 1
    assert table[3.0]["yaw_saturated_s_at_least"] is None


def test_the_plots_of_a_table(spec, tmp_path):
    rows = [row(w, t, s, t > 1.0) for w in (1.0, 3.0) for t in (1.0, 2.0, 3.0) for s in (1, 2)]
    names = write_plots(tmp_path / "plots", spec, rows)
    assert names == ["envelope_wind.speed_mps__motors.max_forward_thrust_n.png",
                     "metrics_vs_wind.speed_mps.png", "metrics_vs_motors.max_forward_thrust_n.png",
                     "least_motors.max_forward_thrust_n.png"]
    for n in names:
        assert (tmp_path / "plots" / n).stat().st_size > 10_000      # a drawn figure, not empty
