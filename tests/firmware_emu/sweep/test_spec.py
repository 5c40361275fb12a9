"""The spec: what it expands to (grid, ranges, links, samples, keys) and every refusal being one
line naming the key, before any flight (no flight is flown by these tests: the checks build
benches, they never run them)."""
import pathlib
import textwrap

import pytest

from firmware_emu.cli import main
from firmware_emu.sweep.points import flights_of, points_of
from firmware_emu.sweep.spec import SpecError, check_against_scenario, load_spec

BASE = 'scenario = "thesis-wind-3-30"\nduration_s = 5\nseeds = [1, 2]\n'


def write(tmp_path, text, name="spec.toml") -> pathlib.Path:
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def spec_of(tmp_path, text):
    return load_spec(write(tmp_path, text))


def test_grid_is_the_product_of_the_axes_in_order_last_axis_fastest(tmp_path):
    spec = spec_of(tmp_path, BASE + """
        [axes]
        "wind.speed_mps" = [1.0, 2.0]
        "motors.max_forward_thrust_n" = { from = 1.0, to = 2.0, steps = 3 }
        [links]
        "groundstation.mixer.max_forward_thrust_n" = "motors.max_forward_thrust_n"
        "groundstation.mixer.max_yaw_moment_nm" = { axis = "motors.max_forward_thrust_n", scale = 0.9, offset = 0.1 }
        """)
    points = points_of(spec)
    assert [tuple(p.values.values())[:2] for p in points] == [
        (1.0, 1.0), (1.0, 1.5), (1.0, 2.0), (2.0, 1.0), (2.0, 1.5), (2.0, 2.0)]
    # linked keys follow their axis: the same value, or scale * x + offset (to 12 digits)
    assert [p.values["groundstation.mixer.max_forward_thrust_n"] for p in points[:3]] == [1.0, 1.5, 2.0]
    assert [p.values["groundstation.mixer.max_yaw_moment_nm"] for p in points[:3]] == [1.0, 1.45, 1.9]
    flights = flights_of(spec, points)
    assert [(f.point.index, f.seed) for f in flights][:4] == [(0, 1), (0, 2), (1, 1), (1, 2)]
    assert len({f.key for f in flights}) == 12


def test_a_flights_key_changes_with_its_point_seed_duration_and_the_scenario_content(tmp_path):
    scenario = (pathlib.Path(__file__).parents[3] / "firmware_emu/scenarios/thesis-wind-3-30.toml").read_text()
    (tmp_path / "s.toml").write_text(scenario)
    text = 'scenario = "s.toml"\nduration_s = 5\nseeds = [1]\n[axes]\n"wind.speed_mps" = [1.0]\n'
    key = flights_of(spec_of(tmp_path, text))[0].key
    assert flights_of(spec_of(tmp_path, text))[0].key == key             # same spec: same key
    assert flights_of(spec_of(tmp_path, text.replace("[1.0]", "[1.5]")))[0].key != key
    assert flights_of(spec_of(tmp_path, text.replace("seeds = [1]", "seeds = [2]")))[0].key != key
    assert flights_of(spec_of(tmp_path, text.replace("duration_s = 5", "duration_s = 6")))[0].key != key
    (tmp_path / "s.toml").write_text(scenario + "\n# a comment is content too\n")
    assert flights_of(spec_of(tmp_path, text))[0].key != key


@pytest.mark.parametrize("method", ["latin-hypercube", "random"])
def test_samples_are_reproducible_and_inside_the_axes(tmp_path, method):
    text = BASE + f"""
        [axes]
        "wind.speed_mps" = {{ from = 0.0, to = 6.0 }}
        "tether.length_m" = [5.0, 10.0, 20.0]
        [sample]
        method = "{method}"
        count = 30
        seed = 7
        """
    a, b = points_of(spec_of(tmp_path, text)), points_of(spec_of(tmp_path, text))
    assert [p.values for p in a] == [p.values for p in b]
    assert len(a) == 30
    assert all(0.0 <= p.values["wind.speed_mps"] <= 6.0 for p in a)
    assert {p.values["tether.length_m"] for p in a} <= {5.0, 10.0, 20.0}
    other = points_of(spec_of(tmp_path, text.replace("seed = 7", "seed = 8")))
    assert [p.values for p in other] != [p.values for p in a]


def test_latin_hypercube_puts_one_point_in_each_stratum_of_each_axis(tmp_path):
    spec = spec_of(tmp_path, BASE + """
        [axes]
        "wind.speed_mps" = { from = 0.0, to = 5.0 }
        "motors.max_forward_thrust_n" = { from = 1.0, to = 3.0 }
        [sample]
        count = 20
        seed = 3
        """)
    points = points_of(spec)
    for key, lo, hi in (("wind.speed_mps", 0.0, 5.0), ("motors.max_forward_thrust_n", 1.0, 3.0)):
        strata = sorted(int((p.values[key] - lo) / (hi - lo) * 20) for p in points)
        assert strata == list(range(20)), key


def test_a_relative_scenario_file_is_found_beside_the_spec(tmp_path):
    sub = tmp_path / "specs"
    sub.mkdir()
    (sub / "mine.toml").write_text('duration_s = 10\nseed = 4\n[wind]\nspeed_mps = 1.0\n')
    spec = load_spec(write(sub, 'scenario = "mine.toml"\n[axes]\n"wind.speed_mps" = [1.0, 2.0]\n'))
    assert spec.scenario_path == sub / "mine.toml"
    assert spec.duration_s == 10.0 and spec.seeds == (4,)      # the scenario's, by default


def test_the_spec_as_run_reads_back_to_the_same_flights(tmp_path):
    spec = spec_of(tmp_path, BASE + """
        [axes]
        "wind.speed_mps" = [1.0, 2.0]
        "groundstation.mixer.saturation" = ["per_motor", "yaw_priority"]
        "motors.max_forward_thrust_n" = { from = 1.0, to = 2.0, steps = 2 }
        [links]
        "groundstation.mixer.max_forward_thrust_n" = "motors.max_forward_thrust_n"
        [criteria]
        position_error_max_m = 1.5
        """)
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "scenario.toml").write_bytes(spec.scenario_bytes)
    again = load_spec(write(tmp_path / "run", spec.as_toml("scenario.toml")))
    assert [f.key for f in flights_of(again)] == [f.key for f in flights_of(spec)]
    assert again.criteria == {"position_error_max_m": 1.5}


BAD = [
    ('bogus = 1\nscenario = "thesis-wind-3-30"\n[axes]\n"wind.speed_mps" = [1.0]\n',
     "bogus: unknown key"),
    ('duration_s = 5\n[axes]\n"wind.speed_mps" = [1.0]\n', "scenario: missing"),
    ('scenario = "no-such-scenario"\n[axes]\n"wind.speed_mps" = [1.0]\n', "scenario: no file"),
    (BASE, "axes: missing"),
    (BASE + "[axes]\n", "axes: empty"),
    (BASE + '[axes]\n"wind.speed_mps" = []\n', 'axes."wind.speed_mps": empty'),
    (BASE + '[axes]\n"wind.speed_mps" = [1.0, 1.0]\n', 'axes."wind.speed_mps": a value is listed twice'),
    (BASE + '[axes]\n"wind.speed_mps" = [1.0, "fast"]\n', 'axes."wind.speed_mps": expected a list'),
    (BASE + '[axes]\n"wind.speed_mps" = { from = 3.0, to = 1.0, steps = 3 }\n',
     'axes."wind.speed_mps".to: must be greater than from'),
    (BASE + '[axes]\n"wind.speed_mps" = { from = 1.0, to = 3.0 }\n', 'axes."wind.speed_mps".steps: missing'),
    (BASE + '[axes]\n"wind.speed_mps" = { from = 1.0, to = 3.0, steps = 1 }\n',
     'axes."wind.speed_mps".steps: must be >= 2'),
    (BASE + '[axes]\n"wind.speed_mps" = { from = 1.0, to = 3.0, step = 2 }\n',
     'axes."wind.speed_mps".step: unknown key'),
    (BASE + '[axes]\n"wind.speed_mps" = 3.0\n', 'axes."wind.speed_mps": expected a list'),
    (BASE + '[axes]\nspeed = [1.0]\n', "axes.speed: expected a SECTION.KEY"),
    (BASE + '[axes]\n"weather.speed_mps" = [1.0]\n', "unknown section 'weather'"),
    (BASE + '[axes]\n"script.at_s" = [1.0]\n', "[[script]] is an array of tables"),
    (BASE + '[axes]\nseed = [1, 2]\n', "axes.seed: seed is set by the spec itself"),
    # keys and values the scenario does not accept: the bench's own loaders, named
    (BASE + '[axes]\n"wind.gustiness" = [1.0]\n',
     'axes."wind.gustiness" = 1.0: wind.gustiness: unknown key for model "constant"'),
    (BASE + '[axes]\n"motors.max_forward_thrust_n" = [2.0, -1.0]\n',
     'axes."motors.max_forward_thrust_n" = -1.0: motors.max_forward_thrust_n: must be > 0'),
    (BASE + '[axes]\n"wind.speed_mps" = { from = -1.0, to = 3.0, steps = 3 }\n',
     'axes."wind.speed_mps" = -1.0: wind.speed_mps: must be >= 0'),
    (BASE + '[axes]\n"groundstation.mixer.saturation" = ["per_motor", "sideways"]\n',
     'axes."groundstation.mixer.saturation" = "sideways": groundstation.mixer.saturation'),
    (BASE + '[axes]\n"motors.max_forward_thrust_n" = [2.0]\n[links]\n"groundstation.mixer.max_yaw_moment_nm" = '
     '{ axis = "motors.max_forward_thrust_n", scale = -1.0 }\n',
     'axes."motors.max_forward_thrust_n" = 2.0: groundstation.mixer: max_yaw_moment_nm: expected a positive'),
    (BASE + '[axes]\n"wind.speed_mps" = [1.0]\n[links]\n"wind.from_deg" = "wind.direction"\n',
     'links."wind.from_deg": links to \'wind.direction\', which is not an axis'),
    (BASE + '[axes]\n"wind.speed_mps" = [1.0]\n[links]\n"wind.speed_mps" = "wind.speed_mps"\n',
     'links."wind.speed_mps": is an axis already'),
    (BASE + '[axes]\n"wind.speed_mps" = [1.0]\n[links]\n"wind.from_deg" = { axis = "wind.speed_mps", factor = 2 }\n',
     'links."wind.from_deg".factor: unknown key'),
    (BASE + '[axes]\n"wind.speed_mps" = [1.0]\n[criteria]\nposition_error_p99_m = 1.0\n',
     "criteria.position_error_p99_m: unknown key"),
    (BASE + '[axes]\n"wind.speed_mps" = [1.0]\n[criteria]\nposition_error_max_m = "small"\n',
     "criteria.position_error_max_m: expected a number"),
    (BASE + '[axes]\n"wind.speed_mps" = [1.0]\n[sample]\nmethod = "sobol"\ncount = 5\n',
     "sample.method: expected one of latin-hypercube, random"),
    (BASE + '[axes]\n"wind.speed_mps" = [1.0]\n[sample]\ncount = 0\n', "sample.count: must be >= 1"),
    (BASE + '[axes]\n"wind.speed_mps" = { from = 1.0, to = 3.0, steps = 3 }\n[sample]\ncount = 5\n',
     'axes."wind.speed_mps".steps: not used with [sample]'),
    (BASE + '[axes]\n"wind.speed_mps" = [1.0]\n[report]\nleast = "motors.max_forward_thrust_n"\n',
     "report.least: 'motors.max_forward_thrust_n' is not an axis"),
    ('scenario = "thesis-wind-3-30"\nseeds = []\n[axes]\n"wind.speed_mps" = [1.0]\n', "seeds: expected a non-empty list"),
    ('scenario = "thesis-wind-3-30"\nseeds = [1, 1]\n[axes]\n"wind.speed_mps" = [1.0]\n', "seeds: a seed is listed twice"),
    ('scenario = "thesis-wind-3-30"\nduration_s = 0\n[axes]\n"wind.speed_mps" = [1.0]\n', "duration_s: must be > 0"),
    ('scenario = "thesis-wind-3-30"\n[axes\n', "not valid TOML"),
]


@pytest.mark.parametrize("text, message", BAD, ids=[m for _, m in BAD])
def test_a_bad_spec_is_one_line_naming_the_key_and_exit_2_before_any_flight(tmp_path, capsys, text, message):
    path = write(tmp_path, text)
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--workers", "1", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert message in err, err
    assert not (out / "rows.jsonl").exists()       # nothing flown, nothing written


def test_a_combination_is_checked_at_the_first_point(tmp_path):
    # each value passes alone; together (the first point) the ESC refuses them
    spec = spec_of(tmp_path, BASE + """
        [axes]
        "motors.stop_pulse_s" = [0.00095, 0.001]
        "motors.min_valid_pulse_s" = [0.00098, 0.0009]
        """)
    with pytest.raises(SpecError, match=r"^the first point .*motors.min_valid_pulse_s: must be in"):
        check_against_scenario(spec, points_of(spec)[0].values)


@pytest.mark.parametrize("argv, message", [
    (["sweep"], "sweep: give a SPEC.toml or --builtin NAME"),
    (["sweep", "--builtin", "no-such"], "--builtin: no built-in spec 'no-such' (built-in: actuator-envelope"),
    (["sweep", "--builtin", "actuator-envelope", "--workers", "0"], "--workers: must be >= 1"),
])
def test_bad_arguments_are_one_line_and_exit_2(capsys, argv, message):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err


def test_the_builtin_specs_pass_every_check():
    from firmware_emu.sweep.spec import builtin_spec_path, builtin_specs
    assert {"actuator-envelope", "actuator-envelope-here"} <= set(builtin_specs())
    for name in builtin_specs():
        spec = load_spec(builtin_spec_path(name))
        points = points_of(spec)
        assert check_against_scenario(spec, points[0].values) >= len(spec.axes)
        assert all(p.values["wind.altitude_m"] == p.values["tether.length_m"] for p in points)
    full = load_spec(builtin_spec_path("actuator-envelope"))
    assert len(flights_of(full)) == 8 * 4 * 2 * 8 * 3
