"""The layout codec: clear errors naming the field, exact round trips, range checks on decode."""
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from protocol.layout import Field, Layout

DEMO = Layout("DEMO", (
    Field("count", "U1"),
    Field("angle", "U2", lo=0, hi=3599, special=(0xFFFF,)),
    Field("delta", "I2", lo=-1000, hi=1000),
    Field("reserved0", "U1"),
    Field("speed", "R8"),
    Field("vec", "R8", count=3),
))


def demo(**over):
    values = dict(count=1, angle=10, delta=-5, speed=1.5, vec=(1.0, 2.0, 3.0))
    values.update(over)
    return values


def test_size_is_the_sum_of_the_field_sizes():
    assert DEMO.size == 1 + 2 + 2 + 1 + 8 + 24


def test_round_trip_fills_reserved_fields_with_zero():
    out = DEMO.decode(DEMO.encode(demo()))
    assert out == dict(demo(), reserved0=0)


@pytest.mark.parametrize("over, message", [
    (dict(count=256), "DEMO.count = 256 is outside 0..255"),
    (dict(count=-1), "DEMO.count = -1 is outside 0..255"),
    (dict(angle=3600), "DEMO.angle = 3600 is outside 0..3599 or 0xFFFF"),
    (dict(delta=1001), "DEMO.delta = 1001 is outside -1000..1000"),
    (dict(count=1.5), "DEMO.count: expected an integer, got 1.5"),
    # A bool is an int to Python but not a value of a U1 field: a caller's True is refused.
    (dict(count=True), "DEMO.count: expected an integer, got True (a bool; send 1 or 0)"),
    (dict(angle=False), "DEMO.angle: expected an integer, got False (a bool; send 1 or 0)"),
    (dict(speed=True), "DEMO.speed: expected a number, got True"),
    (dict(speed="fast"), "DEMO.speed: expected a number, got 'fast'"),
    (dict(vec=(1.0, 2.0)), "DEMO.vec: expected 3 values"),
    (dict(bogus=1), "DEMO: unknown field 'bogus'"),
])
def test_bad_values_raise_value_error_naming_the_field(over, message):
    with pytest.raises(ValueError) as err:
        DEMO.encode(demo(**over))
    assert message in str(err.value)


def test_missing_field_is_named():
    values = demo()
    del values["delta"]
    with pytest.raises(ValueError, match="DEMO: missing field 'delta'"):
        DEMO.encode(values)


def test_special_value_is_accepted_and_violation_reports_out_of_range_values():
    assert DEMO.violation(DEMO.decode(DEMO.encode(demo(angle=0xFFFF)))) is None
    raw = DEMO.pack_unchecked(demo(angle=4000))   # only a corrupt or faulty sender makes this
    assert DEMO.violation(DEMO.decode(raw)) == "DEMO.angle = 4000 is outside 0..3599 or 0xFFFF"


def test_scaled_and_flags():
    lay = Layout("S", (Field("lat", "I4", 1e-7, "deg"), Field("st", "X1", bits=("a", "", "c"))))
    values = lay.decode(lay.encode(lat=-339328000, st=0b101))
    assert math.isclose(lay.scaled(values)["lat"], -33.9328, rel_tol=1e-12)
    assert lay.flags(values) == {"st": ["a", "c"]}


@given(st.floats(allow_nan=False), st.lists(st.floats(), min_size=3, max_size=3))
def test_doubles_survive_bit_exactly(speed, vec):
    out = DEMO.decode(DEMO.encode(demo(speed=speed, vec=vec)))
    assert out["speed"] == speed
    assert [repr(v) for v in out["vec"]] == [repr(v) for v in vec]   # repr: NaN-safe, -0.0-safe


def test_duplicate_or_unknown_types_are_refused_when_the_table_is_built():
    with pytest.raises(ValueError, match="duplicate"):
        Layout("X", (Field("a", "U1"), Field("a", "U1")))
    with pytest.raises(ValueError, match="unknown type 'U3'"):
        Layout("X", (Field("a", "U3"),))
