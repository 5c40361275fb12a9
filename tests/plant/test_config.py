"""Scenario loading: named scenarios, overrides, and errors that name the field."""
import pathlib
import subprocess
import sys

import numpy as np
import pytest

from plant.config import ScenarioError, apply_overrides, load_scenario, named_scenarios, plant_from_scenario
from plant.simulate import prepare

THESIS = ["thesis-sim1", "thesis-sim2-1", "thesis-sim2-2.5", "thesis-sim2-4", "thesis-sim3-yaw",
          "thesis-sim3-thrust-0", "thesis-sim3-thrust-2"]


def test_every_thesis_scenario_is_shipped_and_loads():
    assert set(THESIS) <= set(named_scenarios())
    for name in named_scenarios():
        prepare(name)


def test_thesis_scenarios_say_what_the_issue_says():
    s1 = plant_from_scenario(load_scenario("thesis-sim1"))
    assert s1.initial.on_ground and s1.params.tether.length_m == 20.0
    assert s1.wind.velocity_ned(0, 20) == pytest.approx((0.0, -2.0, 0.0), abs=1e-12)   # across the hull
    for v in (1, 2.5, 4):
        w = plant_from_scenario(load_scenario(f"thesis-sim2-{v}")).wind.velocity_ned(0, 20)
        assert w == pytest.approx((-v, 0.0, 0.0))                                      # on the nose
    assert prepare("thesis-sim3-yaw").thrust.at(0.0) == pytest.approx((1.5, -1.5))
    assert prepare("thesis-sim3-thrust-2").thrust.at(0.0) == (2.0, 2.0)


def test_plant_reads_only_its_sections_of_a_bigger_scenario():
    scenario = {"seed": 3, "tether": {"length_m": 10.0}, "gps": {"rate_hz": 4}, "groundstation": {"ts_s": 1.0}}
    assert plant_from_scenario(scenario).params.tether.length_m == 10.0


@pytest.mark.parametrize("override, message", [
    ("tether.length_m=-3", "tether.length_m: must be > 0, got -3"),
    ("tether.lenght_m=3", "tether.lenght_m: unknown key"),
    ('wind.speed_mps="fast"', 'wind.speed_mps: expected a number, got "fast"'),
    ("airship.hull_mass_kg=-1", "airship.hull_mass_kg: must be > 0"),
    ("airship.gas=neon", "airship.gas: expected one of hydrogen, helium"),
    ("tether.model=rope", "tether.model: expected one of elastic, thesis, none"),
    ("airship.aero.fins=1", "airship.aero.fins: expected true or false"),
    ("initial.position_ned_m=[0, 0]", "initial.position_ned_m: expected 3 values"),
    ("wind.model=hurricane", "wind.model: expected one of"),
    ("wind.sample_s=1", 'wind.sample_s: unknown key for model "constant"'),
    ("thrust.motor3_n=1", "thrust.motor3_n: unknown key"),
])
def test_bad_values_are_errors_naming_the_field(override, message):
    with pytest.raises(ScenarioError) as e:
        prepare("thesis-sim1", overrides=[override])
    assert message in str(e.value)
    assert "\n" not in str(e.value)


def test_overrides_parse_toml_values_and_create_tables():
    s = apply_overrides({}, ["tether.length_m=10", "wind.model=dryden", "initial.position_ned_m=[1, 2, -5]"])
    assert s == {"tether": {"length_m": 10}, "wind": {"model": "dryden"}, "initial": {"position_ned_m": [1, 2, -5]}}


def test_cli_bad_scenario_is_one_line_and_exit_code_2(tmp_path):
    r = subprocess.run([sys.executable, "-m", "plant", "simulate", "--scenario", "thesis-sim1",
                        "--csv", str(tmp_path / "o.csv"), "--set", "tether.length_m=-3"],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr == "error: tether.length_m: must be > 0, got -3\n"


def test_cli_writes_the_same_bytes_for_the_same_seed(tmp_path):
    out = []
    for i in range(2):
        f = tmp_path / f"o{i}.csv"
        r = subprocess.run([sys.executable, "-m", "plant", "simulate", "--scenario", "thesis-random-3",
                            "--duration", "20", "--seed", "4", "--csv", str(f), "--rate", "5"],
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        out.append(f.read_bytes())
    assert out[0] == out[1]
    header = out[0].splitlines()[0].decode()
    assert header.startswith("t_s,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg,u_mps,v_mps,w_mps,p_rps,q_rps,r_rps,tether_tension_n")
    assert len(out[0].splitlines()) == 1 + 20 * 5 + 1


RIG_SCENARIOS = sorted((pathlib.Path(__file__).resolve().parents[2] / "firmware_emu" / "scenarios").glob("*.toml"))


def test_the_sections_left_to_other_owners_are_those_the_rig_reads():
    # docs/architecture.md's table: every section firmware_emu's bench accepts is either the
    # plant's or one `plant simulate` leaves to its owner, tables and arrays of tables alike.
    from firmware_emu.bench.kernel import scenario as rig
    from plant import simulate
    assert set(rig.SECTIONS) == set(rig.PLANT_SECTIONS) | simulate.OWNED_ELSEWHERE | simulate.OWNED_ELSEWHERE_ARRAYS
    assert set(rig.ARRAY_SECTIONS) == simulate.OWNED_ELSEWHERE_ARRAYS
    assert set(rig.TOP_LEVEL) == simulate.TOP_LEVEL


@pytest.mark.parametrize("path", RIG_SCENARIOS, ids=lambda p: p.stem)
def test_plant_simulate_flies_the_plant_part_of_every_rig_scenario(path, tmp_path):
    # A whole-rig scenario has [summary], [bench], [[operator]], [[script]] ...: ignored here;
    # without [thrust] the motors give no thrust.
    run = prepare(str(path), 2.0)
    assert run.thrust.at(0.0) == (0.0, 0.0)
    rig = load_scenario(str(path))
    assert run.plant.params == plant_from_scenario(rig).params
    r = subprocess.run([sys.executable, "-m", "plant", "simulate", "--scenario", str(path), "--duration", "1",
                        "--csv", str(tmp_path / "o.csv")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert len((tmp_path / "o.csv").read_text().splitlines()) == 1 + 11       # header, 0.0 .. 1.0 s at 10 Hz


@pytest.mark.parametrize("text, message", [
    ("[windd]\nspeed_mps = 1\n", "windd: unknown section (known: airship, bench, camera"),
    ('nmae = "x"\n', "nmae: unknown top-level key"),
    ("airship = 3\n", "airship: expected a table ([airship]), got 3"),
])
def test_an_unknown_section_or_key_is_still_an_error(text, message, tmp_path):
    f = tmp_path / "s.toml"
    f.write_text(text)
    with pytest.raises(ScenarioError) as e:
        prepare(str(f))
    assert message in str(e.value)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "plant", *args], capture_output=True, text=True)


@pytest.mark.parametrize("command", ["simulate", "serve"])
def test_a_scenario_file_that_is_not_text_is_an_error_naming_it(command, tmp_path):
    f = tmp_path / "binary.toml"
    f.write_bytes(b"name = \"x\"\n\xd0\xcf\x11\xe0 binary")
    extra = ["--csv", str(tmp_path / "o.csv")] if command == "simulate" else []
    r = _cli(command, "--scenario", str(f), *extra)
    assert r.returncode == 2
    assert r.stderr == f"error: scenario {f}: not valid TOML: not UTF-8 text (byte 11)\n"


@pytest.mark.skipif(not pathlib.Path("/proc/self/mem").exists(), reason="needs Linux's /proc")
def test_a_scenario_that_cannot_be_read_is_blamed_on_the_scenario_not_the_csv(tmp_path):
    # /proc/self/mem is a file whose read at offset 0 fails with EIO
    r = _cli("simulate", "--scenario", "/proc/self/mem", "--csv", str(tmp_path / "o.csv"))
    assert r.returncode == 2
    assert r.stderr == "error: scenario /proc/self/mem: cannot be read: Input/output error\n"
    assert not (tmp_path / "o.csv").exists()


DAY = "must be > 0 and <= 86400 s (one day)"
STEP = "must be >= 0.0001 and <= 1 s"
RATE = "must be a finite number > 0"


@pytest.mark.parametrize("flag, value, rule, shown", [
    ("--duration", "inf", DAY, "inf"), ("--duration", "nan", DAY, "nan"), ("--duration", "0", DAY, "0"),
    ("--duration", "1e300", DAY, "1e+300"), ("--duration", "86401", DAY, "86401"),
    ("--step", "nan", STEP, "nan"), ("--step", "-0.05", STEP, "-0.05"), ("--step", "inf", STEP, "inf"),
    ("--step", "1e-300", STEP, "1e-300"), ("--step", "1e9", STEP, "1e+09"),
    ("--rate", "nan", RATE, "nan"), ("--rate", "0", RATE, "0"), ("--rate", "inf", RATE, "inf")])
def test_cli_bounds_duration_step_and_rate(flag, value, rule, shown, tmp_path, capsys):
    # bounds.py: a day of flight at most, a step between 0.1 ms and 1 s (1e300 used to run for
    # ever, 1e-300 too)
    from plant.__main__ import main
    assert main(["simulate", "--scenario", "thesis-sim1", "--csv", str(tmp_path / "o.csv"), flag, value]) == 2
    assert capsys.readouterr().err == f"error: {flag}: {rule}, got {shown}\n"
    assert not (tmp_path / "o.csv").exists()


@pytest.mark.parametrize("args, t_s", [(["--scenario", "thesis-sim2-4", "--step", "1", "--rate", "1"], 7.0),
                                       (["--scenario", "thesis-sim1", "--set", "airship.ballast_kg=1e6"], 4.4)])
def test_a_diverging_run_says_so_in_one_line_and_writes_no_unphysical_row(args, t_s, tmp_path, capsys):
    # RK4 at 1 s is far past the tether's stability limit (~0.45 s); a 1e6 kg ballast sinks
    # into the ground spring faster than a 50 ms step can follow. Both used to write rows of
    # 1e72 and end in a FloatingPointError traceback.
    from plant.__main__ import main
    out = tmp_path / "o.csv"
    assert main(["simulate", *args, "--duration", "60", "--csv", str(out)]) == 3
    err = capsys.readouterr().err
    assert err.startswith(f"error: plant diverged at t = {t_s:.3f} s with a ") and "reduce --step" in err
    assert err.count("\n") == 1
    rows = np.loadtxt(out, delimiter=",", skiprows=1)
    assert rows[-1, 0] < t_s and np.all(np.isfinite(rows))
    assert np.all(np.linalg.norm(rows[:, 7:10], axis=1) < 340.0)      # below the speed of sound


@pytest.mark.parametrize("override, message", [
    # a NED sign slip: 20 m up is z = -20; z = +20 starts the gondola 21 m underground, and the
    # ground spring used to throw the airship 17.7 m north within 5 s
    ("initial.position_ned_m=[0, 0, 20]", "initial.position_ned_m: the gondola starts 21 m below the ground"),
    ("initial.position_ned_m=[0, 0, -0.5]", "initial.position_ned_m: the gondola starts 0.5 m below the ground"),
    ("airship.hull_station_area_loss_m2=[0.452, -0.396, 0.283]",
     "airship.hull_station_area_loss_m2[1]: must be >= 0, got -0.396"),
    ("airship.hull_station_diameter_m=[1.065, 0.765, -0.3]", "airship.hull_station_diameter_m[2]: must be >= 0"),
    ("airship.hull_station_from_nose_m=[6.5, 7.0, 9.0]",
     "airship.hull_station_from_nose_m[2]: must lie on the hull, in [0, length_m], got 9"),
])
def test_non_physical_initial_states_and_hull_stations_are_errors_naming_the_field(override, message):
    with pytest.raises(ScenarioError) as e:
        prepare("thesis-sim2-1", overrides=[override])
    assert message in str(e.value) and "\n" not in str(e.value)


def test_a_gondola_resting_on_the_ground_or_flying_is_accepted():
    # r_gc = 1 m: z = -1 rests the gondola on the ground (depth 0); pitched 60 deg it is 0.5 m up
    for overrides in (["initial.position_ned_m=[0, 0, -1]"],
                      ["initial.position_ned_m=[0, 0, -0.6]", "initial.pitch_deg=60"],
                      ["initial.position_ned_m=[0, 0, 5]", "airship.ground_contact=false"]):
        prepare("thesis-sim2-1", overrides=overrides)


def test_the_files_duration_is_checked_even_when_duration_is_given():
    with pytest.raises(ScenarioError, match='^duration_s: expected a number, got "a"$'):
        prepare("thesis-sim1", duration_s=10.0, overrides=['duration_s="a"'])
    with pytest.raises(ScenarioError, match=r"^duration_s: must be > 0 and <= 86400 s \(one day\), got -5$"):
        prepare("thesis-sim1", duration_s=10.0, overrides=["duration_s=-5"])


def test_the_dataclasses_check_themselves_when_built_in_python():
    # the same checks as the scenario path, in __post_init__: a ValueError naming the field
    from plant.initial import InitialState
    from plant.parameters import AirshipParams, PlantParams, TetherParams
    from plant.parameters.checks import ParameterError
    from plant.plant import Plant
    cases = [(lambda: AirshipParams(ballast_kg=-1.0), "ballast_kg: must be >= 0, got -1"),
             (lambda: AirshipParams(hull_station_area_loss_m2=(0.452, -0.1, 0.283)),
              "hull_station_area_loss_m2[1]: must be >= 0"),
             (lambda: AirshipParams(length_m=float("nan")), "length_m: must be a finite number, got nan"),
             (lambda: TetherParams(length_m=0.0), "length_m: must be > 0, got 0"),
             (lambda: TetherParams(model="rope"), "model: expected one of elastic, thesis, none"),
             (lambda: InitialState(velocity_body_mps=(0.0, float("inf"), 0.0)),
              "velocity_body_mps[1]: must be a finite number, got inf"),
             (lambda: InitialState(position_ned_m=(0.0, 0.0, -20.0), on_ground=True),
              "position_ned_m: give either a position or on_ground = true, not both"),
             (lambda: Plant(PlantParams(), initial=InitialState(position_ned_m=(0.0, 0.0, 20.0))),
              "position_ned_m: the gondola starts 21 m below the ground")]
    for make, message in cases:
        with pytest.raises(ParameterError) as e:
            make()
        assert str(e.value).startswith(message), str(e.value)


class _StillPlant:
    """A stand-in with the Plant's interface whose truth costs nothing, so that write_csv's own
    memory can be traced over many rows (tracemalloc makes the real derivative 100x slower)."""

    def __init__(self):
        from plant import PlantParams, Truth
        self.params, self.step_s, self._n = PlantParams(), 0.05, 0
        z3 = (0.0, 0.0, 0.0)
        self._truth = Truth(0.0, z3, z3, 0.0, 0.0, 0.0, z3, z3, z3, z3, z3, z3, 0.0, False)

    def set_thrust(self, motor1_n, motor2_n):
        pass

    def step(self):
        self._n += 1

    def truth(self):
        return self._truth


def test_write_csv_streams_its_rows_and_keeps_none_in_memory(tmp_path):
    import tracemalloc
    from plant.config import thrust_from_table
    from plant.simulate import Run, write_csv
    peaks = []
    for rows in (1_000, 10_000):
        run = Run(_StillPlant(), thrust_from_table({}), (rows - 1) * 0.05, "still")
        tracemalloc.start()
        assert write_csv(run, str(tmp_path / "o.csv"), 20.0) == rows
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    # Keeping the rows costs ~0.6 kB each (20 Python numbers and a list): 6 MB for 10,000. Streamed,
    # the peak is the file buffer and one row, the same for 1,000 rows as for 10,000 (measured
    # equal to within a few kB); 100 kB allows for the allocator's noise.
    assert peaks[1] - peaks[0] < 100_000, peaks
    lines = (tmp_path / "o.csv").read_text().splitlines()
    assert len(lines) == 10_001 and lines[0].startswith("t_s,x_m,")


@pytest.mark.parametrize("command", [["scenarios"], ["simulate", "--scenario", "thesis-sim1", "--duration", "1"]])
def test_only_serve_imports_the_plant_link(command, tmp_path):
    # plant/ may import protocol/ only for serve; the other subcommands should not load it
    args = command + (["--csv", str(tmp_path / "o.csv")] if command[0] == "simulate" else [])
    code = ("import sys; from plant.__main__ import main; main(%r); "
            "print(sorted(m for m in sys.modules if m == 'protocol' or m.startswith(('protocol.', 'plant.serve'))))"
            % (args,))
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[-1] == "[]"
