"""Scenario files: the top level, the set of sections, the bench's own sections; every error one
line naming the field."""
import pytest

from firmware_emu.bench.kernel.faults import faults_from_scenario
from firmware_emu.bench.kernel.params import BenchParams, bench_params_from_table
from firmware_emu.bench.ends.peers.ground_station import ground_station_config, stated_references
from firmware_emu.bench.ends.peers.operator import operator_from_scenario
from firmware_emu.bench.ends.peers.scripted import script_from_scenario
from firmware_emu.bench.outputs.summary import summary_params_from_table
from firmware_emu.bench.kernel.scenario import load_scenario, named_scenarios, scenario_from_dict
from firmware_emu.bench.kernel.seeds import device_seed
from plant.config import ScenarioError, plant_from_scenario


def test_every_builtin_scenario_loads_and_its_plant_sections_are_valid():
    names = named_scenarios()
    assert "checkout" in names
    for name in names:
        s = load_scenario(name)
        assert s.name == name, "a built-in's name is its file name"
        assert s.duration_s > 0 and s.description
        plant_from_scenario(s.data, s.seed)
        script_from_scenario(s)
        faults_from_scenario(s)
        bench_params_from_table(s.section("bench"))
        summary_params_from_table(s.section("summary"))
        stated_references(s)
        if "groundstation" in s.data:
            ground_station_config(s)
            operator_from_scenario(s)


def test_command_line_duration_and_seed_replace_the_files():
    s = load_scenario("checkout", duration_s=2.5, seed=99)
    assert (s.duration_s, s.seed) == (2.5, 99)
    assert s.data["seed"] == 99, "plant_from_scenario(data) must see the seed in force"


def test_overrides_are_applied_and_remembered():
    s = load_scenario("checkout", ["tether.length_m=10"])
    assert s.data["tether"]["length_m"] == 10
    assert s.overrides == ("tether.length_m=10",)


def test_the_source_checksum_is_of_the_file_bytes(tmp_path):
    import zlib
    f = tmp_path / "s.toml"
    f.write_text('name = "x"\nduration_s = 1\n')
    assert load_scenario(str(f)).source_crc32 == zlib.crc32(f.read_bytes())


@pytest.mark.parametrize("data, message", [
    ({"nmae": "x"}, "nmae: unknown top-level key"),
    ({"windd": {"speed_mps": 1}}, "windd: unknown section"),
    ({"thrust": {"motor1_n": 1}}, "thrust: is for `python -m plant simulate` only"),
    ({"duration_s": "long"}, 'duration_s: expected a number, got "long"'),
    ({"duration_s": -1}, "duration_s: must be > 0"),
    ({"duration_s": 1e15}, "duration_s: must be > 0 and <= 86400 s (one day), got 1e+15"),
    ({"seed": 1.5}, "seed: expected an integer"),
    ({"seed": -3}, "seed: expected an integer"),
    ({"name": 3}, "name: expected a string"),
    ({"wind": 3}, "wind: expected a table"),
    ({"script": {"at_s": 1}}, "script: expected an array of tables"),
])
def test_a_bad_top_level_names_the_field(data, message):
    with pytest.raises(ScenarioError) as e:
        scenario_from_dict(data)
    assert message in str(e.value)
    assert "\n" not in str(e.value)


def test_an_unknown_file_or_name_lists_the_builtins():
    with pytest.raises(ScenarioError, match="built-in: .*checkout"):
        load_scenario("no-such-scenario")


def test_invalid_toml_names_the_file(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text("duration_s = = 3\n")
    with pytest.raises(ScenarioError, match="not valid TOML"):
        load_scenario(str(f))


@pytest.mark.parametrize("table, message", [
    ({"plant_stepp_s": 0.02}, "bench.plant_stepp_s: unknown key"),
    ({"truth": "cubic"}, 'bench.truth: expected one of interpolated, held, got "cubic"'),
    ({"plant_step_s": 0}, "bench.plant_step_s: must be >= 0.0001 and <= 1 s, got 0"),
    ({"plant_step_s": 1e9}, "bench.plant_step_s: must be >= 0.0001 and <= 1 s, got 1e+09"),
    ({"peer_slice_s": "fast"}, 'bench.peer_slice_s: expected a number, got "fast"'),
    ({"peer_slice_s": 1e9}, "bench.peer_slice_s: must be >= 0.0001 and <= 0.1 s, got 1e+09"),
    ({"peer_slice_s": 1e-9}, "bench.peer_slice_s: must be >= 0.0001 and <= 0.1 s, got 1e-09"),
])
def test_bench_section_errors_name_the_field(table, message):
    with pytest.raises(ScenarioError) as e:
        bench_params_from_table(table)
    assert message in str(e.value)


def test_bench_section_defaults():
    assert bench_params_from_table({}) == BenchParams(0.02, "interpolated", 0.01)


@pytest.mark.parametrize("entry, message", [
    ({"command": "MOTORS"}, "script[0].at_s: missing"),
    ({"at_s": 1}, "script[0].command: missing"),
    ({"at_s": 1, "command": "FLY"}, "script[0].command: expected one of"),
    ({"at_s": -1, "command": "HEARTBEAT"}, "script[0].at_s: must be >= 0"),
    ({"at_s": 1, "command": "MOTORS", "fields": {"motor1_permille": 2000, "motor2_permille": 0}},
     "script[0].fields: MOTORS.motor1_permille = 2000 is outside -1000..1000"),
    ({"at_s": 1, "command": "MOTORS", "fields": {"motor1_permille": 0}},
     "script[0].fields: MOTORS: missing field 'motor2_permille'"),
    ({"at_s": 1, "command": "RAW", "fields": {"hex": "zz"}}, "script[0].fields.hex: not hexadecimal"),
    ({"at_s": 1, "command": "HEARTBEAT", "every": 2}, "script[0].every: unknown key"),
    ({"at_s": 1, "command": "SILENCE", "fields": {"x": 1}}, "script[0].fields: SILENCE takes no fields"),
])
def test_script_errors_name_the_entry_and_field(entry, message):
    with pytest.raises(ScenarioError) as e:
        script_from_scenario(scenario_from_dict({"script": [entry]}))
    assert message in str(e.value)


@pytest.mark.parametrize("faults, message", [
    ({"event": []}, "faults.event: unknown key"),
    ({"events": [{"target": "radio-down"}]}, "faults.events[0].at_s: missing"),
    ({"events": [{"at_s": 1}]}, "faults.events[0].target"),
    ({"events": [{"at_s": 5, "until_s": 2, "target": "radio-down"}]}, "faults.events[0].until_s: must be after"),
])
def test_fault_errors_name_the_event(faults, message):
    with pytest.raises(ScenarioError) as e:
        faults_from_scenario(scenario_from_dict({"faults": faults}))
    assert message in str(e.value)


def test_references_are_read_from_the_groundstation_section():
    # the ground station's own vocabulary (GroundStationConfig): the reference point is in camera
    # axes, which the default tracker (at the anchor, x to the north) makes north and east
    s = scenario_from_dict({"groundstation": {"heading_reference_deg": 10, "position_reference_m": [1, 2]}})
    assert stated_references(s) == (10.0, (1.0, 2.0))
    # a camera turned to 90 deg: its x is east, its y south
    s = scenario_from_dict({"groundstation": {"position_reference_m": [1, 2]}, "camera": {"x_heading_deg": 90.0}})
    href, (n, e) = stated_references(s)
    assert href is None and n == pytest.approx(-2.0, abs=1e-12) and e == pytest.approx(1.0, abs=1e-12)
    # following the vane, no fixed heading reference is stated
    s = scenario_from_dict({"groundstation": {"heading_source": "wind_vane", "heading_reference_deg": 10}})
    assert stated_references(s)[0] is None
    assert stated_references(scenario_from_dict({})) == (None, None)
    with pytest.raises(ScenarioError, match=r"groundstation.position_reference_m: expected \[x, y\]"):
        stated_references(scenario_from_dict({"groundstation": {"position_reference_m": [1]}}))
    with pytest.raises(ScenarioError, match=r"groundstation.anything_else: unknown key"):
        stated_references(scenario_from_dict({"groundstation": {"anything_else": True}}))


def test_the_tether_length_the_station_uses_defaults_to_the_flown_one():
    s = scenario_from_dict({"tether": {"length_m": 20.0}, "groundstation": {}})
    assert ground_station_config(s).tether_length_m == 20.0
    s = scenario_from_dict({"tether": {"length_m": 20.0}, "groundstation": {"tether_length_m": 9.0}})
    assert ground_station_config(s).tether_length_m == 9.0, "what the operator typed stands"


@pytest.mark.parametrize("entries, message", [
    ([{"at_s": 1.0}], r"operator\[0\].command: missing"),
    ([{"command": "heading on"}], r"operator\[0\].at_s: missing"),
    ([{"at_s": -1, "command": "heading on"}], r"operator\[0\].at_s: expected a time >= 0"),
    ([{"at_s": 1, "command": "heading sideways"}], r"operator\[0\].command: heading: expected 'on' or 'off'"),
    ([{"at_s": 1, "command": "wait 3"}], r"operator\[0\].command: 'wait' is a command of airship-gs's driver"),
    ([{"at_s": 1, "command": "heading on", "when": 2}], r"operator\[0\].when: unknown key"),
])
def test_operator_entries_are_checked_naming_the_entry(entries, message):
    with pytest.raises(ScenarioError, match=message):
        operator_from_scenario(scenario_from_dict({"operator": entries}))


def test_operator_entries_run_in_time_order_and_file_order_at_equal_times():
    acts = operator_from_scenario(scenario_from_dict({"operator": [
        {"at_s": 5, "command": "position on"}, {"at_s": 2, "command": "ref heading 0"},
        {"at_s": 2, "command": "heading on"}]}))
    assert [(a.at_s, a.text) for a in acts] == [(2.0, "ref heading 0"), (2.0, "heading on"), (5.0, "position on")]


def test_summary_section_is_checked():
    assert summary_params_from_table({}).heading_band_deg == 5.0
    with pytest.raises(ScenarioError, match="summary.position_band_m: must be > 0"):
        summary_params_from_table({"position_band_m": 0})
    with pytest.raises(ScenarioError, match="summary.band: unknown key"):
        summary_params_from_table({"band": 1})


def test_device_seeds_are_stable_distinct_and_fit_63_bits():
    # Pinned values: a change here changes every seeded run's bytes (docs/gondola.md "Seeds").
    assert device_seed(1, "gyro") == 6998700627312597203
    assert device_seed(7, "radio-down") == 3718000614152078903
    seeds = {device_seed(s, n) for s in (0, 1, 2) for n in ("gyro", "compass", "gps", "esc1", "esc2")}
    assert len(seeds) == 15
    assert all(0 <= x < 2 ** 63 for x in seeds)
    with pytest.raises(ValueError, match="scenario_seed"):
        device_seed(-1, "gyro")


def test_a_scenario_file_that_is_not_utf8_or_unreadable_is_one_line_naming_it(tmp_path):
    """airship-emu reads scenario files through the plant's readers, so a binary file or a
    folder is the same one-line error as in `plant simulate`, not a decode traceback."""
    f = tmp_path / "binary.toml"
    f.write_bytes(b"name = 'x'\n\xff\xfe\x00")
    with pytest.raises(ScenarioError, match=r"not valid TOML: not UTF-8 text \(byte 11\)"):
        load_scenario(str(f))
    d = tmp_path / "folder.toml"
    d.mkdir()
    with pytest.raises(ScenarioError, match="no file or built-in scenario"):
        load_scenario(str(d))
