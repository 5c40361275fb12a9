"""The [groundstation] section: defaults, every key, and errors that name the field."""
import pytest

from groundstation.config import ConfigError, GroundStationConfig
from groundstation.control.mixing import DeadBandPolicy
from groundstation.control.references import HeadingSource


def test_defaults():
    c = GroundStationConfig.from_mapping(None)
    assert (c.heading_on, c.position_on, c.heading_ts_s, c.heading_source) == \
        (False, False, 0.5, HeadingSource.COMPASS)
    assert c.heading_reference_deg is None and c.position_reference_m == (0.0, 0.0)
    assert c.tether_length_m == 5.0 and c.link_timeout_s == 1.0 and c.camera_height_m is None
    assert c.vane_min_resultant == 0.5


def test_every_key():
    c = GroundStationConfig.from_mapping({
        "heading_on": True, "position_on": True, "heading_ts_s": 1.0, "heading_source": "vane",
        "heading_reference_deg": 30, "position_reference_m": [1, -2.5], "tether_length_m": 20,
        "camera_height_m": 18.5, "link_timeout_s": 0.5, "vane_min_resultant": 0.3,
        "calibration": {"gyro_zero_v": 2.45, "camera_fov_deg": 50.0},
        "mixer": {"dead_band_policy": "pass_through", "reverse_efficiency": 0.75}})
    assert c.heading_source is HeadingSource.WIND_VANE and c.heading_ts_s == 1.0
    assert c.position_reference_m == (1.0, -2.5) and c.heading_reference_deg == 30.0
    assert c.calibration.gyro_zero_v == 2.45 and c.calibration.camera_fov_deg == 50.0
    assert c.mixer.dead_band_policy is DeadBandPolicy.PASS_THROUGH
    assert c.mixer.reverse_efficiency == 0.75
    assert c.vane_min_resultant == 0.3


@pytest.mark.parametrize("table, message", [
    ({"heading_onn": True}, "groundstation.heading_onn: unknown key"),
    ({"heading_on": 1}, "groundstation.heading_on: expected true or false"),
    ({"heading_ts_s": 0.7}, "groundstation.heading_ts_s: expected 0.5 or 1"),
    ({"heading_source": "gps"}, "groundstation.heading_source: expected"),
    ({"tether_length_m": "long"}, "groundstation.tether_length_m: expected a number"),
    ({"tether_length_m": -5}, "groundstation.tether_length_m: expected a positive"),
    ({"link_timeout_s": 0}, "groundstation.link_timeout_s: expected a positive"),
    ({"vane_min_resultant": 1.0}, "groundstation.vane_min_resultant: expected a resultant length in [0, 1)"),
    ({"vane_min_resultant": -0.1}, "groundstation.vane_min_resultant: expected a resultant length"),
    ({"position_reference_m": [1]}, "groundstation.position_reference_m: expected [x, y]"),
    ({"calibration": {"gyro_zer_v": 2.5}}, "groundstation.calibration.gyro_zer_v: unknown key"),
    ({"calibration": {"gyro_zero_v": "2.5"}}, "groundstation.calibration.gyro_zero_v: expected a number"),
    ({"mixer": {"dead_band": 5}}, "groundstation.mixer.dead_band: unknown key"),
    ({"mixer": {"dead_band_policy": "ignore"}}, "groundstation.mixer.dead_band_policy: expected one of"),
])
def test_bad_values_are_refused_naming_the_field(table, message):
    with pytest.raises(ConfigError) as exc:
        GroundStationConfig.from_mapping(table)
    assert str(exc.value).startswith(message), str(exc.value)


def test_a_scenario_file_gives_its_groundstation_table(tmp_path):
    path = tmp_path / "scenario.toml"
    path.write_text('name = "x"\n[wind]\nspeed_mps = 3\n[groundstation]\nheading_on = true\n'
                    'tether_length_m = 20.0\n')
    c = GroundStationConfig.from_toml_file(str(path))
    assert c.heading_on and c.tether_length_m == 20.0
    path.write_text('name = "x"\n')
    with pytest.raises(ConfigError, match="no \\[groundstation\\] table"):
        GroundStationConfig.from_toml_file(str(path))


def test_to_dict_loads_back_to_the_same_config():
    c = GroundStationConfig.from_mapping({"heading_on": True, "heading_source": "wind_vane",
                                          "position_reference_m": [1, 2],
                                          "mixer": {"dead_band_policy": "compensate"}})
    table = {k: v for k, v in c.to_dict().items() if v is not None}
    assert GroundStationConfig.from_mapping(table) == c
