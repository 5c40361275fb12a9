"""truth_at between plant samples: held and interpolated, angles the short way, history, and
requests outside it counted."""
import dataclasses
import math

import pytest

from firmware_emu.bench.kernel.truth_feed import TruthFeed, contract_truth, truth_from_fields
from plant import Plant
from plant.truth import Truth


def _truth(t, yaw=0.0, x=0.0, r=0.0, on_ground=False):
    z3 = (0.0, 0.0, 0.0)
    return Truth(t_s=t, position_ned_m=(x, 0.0, -20.0), velocity_ned_mps=z3, roll_rad=0.0, pitch_rad=0.0,
                 yaw_rad=yaw, velocity_body_mps=z3, rates_body_rps=(0.0, 0.0, r),
                 specific_force_gondola_mps2=(0.0, 0.0, -9.81), air_velocity_gondola_body_mps=z3,
                 wind_ned_mps=z3, wind_ground_ned_mps=z3, tether_tension_n=10.0 + t, on_ground=on_ground,
                 heading_deg=math.degrees(yaw) % 360.0)


def test_interpolated_truth_is_linear_between_samples():
    f = TruthFeed("interpolated")
    f.push(_truth(0.0, x=1.0, r=0.1))
    f.push(_truth(0.02, x=2.0, r=0.3))
    t = f.truth_at(0.005)
    # exact to float rounding (1e-12): the interpolation is one multiply-add
    assert t.position_ned_m[0] == pytest.approx(1.25, abs=1e-12)
    assert t.rates_body_rps[2] == pytest.approx(0.15, abs=1e-12)
    assert t.tether_tension_n == pytest.approx(10.005, abs=1e-12)
    assert t.t_s == 0.005
    assert f.truth_at(0.0) is f._samples[0] and f.truth_at(0.02) is f._samples[1]


def test_an_interpolated_truth_is_a_complete_ordinary_truth():
    f = TruthFeed()
    f.push(_truth(0.0, x=1.0, yaw=0.3))
    f.push(_truth(0.02, x=2.0, yaw=0.4))
    t = f.truth_at(0.01)
    d = dataclasses.asdict(t)
    assert set(d) == {x.name for x in dataclasses.fields(Truth)}
    assert Truth(**d) == t and hash(Truth(**d)) == hash(t)
    with pytest.raises(dataclasses.FrozenInstanceError):
        t.t_s = 1.0


def test_held_truth_is_the_earlier_sample_until_the_next():
    f = TruthFeed("held")
    a, b = _truth(0.0, x=1.0), _truth(0.02, x=2.0)
    f.push(a)
    f.push(b)
    assert f.truth_at(0.0) is a
    assert f.truth_at(0.0199) is a
    assert f.truth_at(0.02) is b


def test_yaw_is_interpolated_the_short_way_round():
    f = TruthFeed()
    f.push(_truth(0.0, yaw=math.radians(179.0)))
    f.push(_truth(0.02, yaw=math.radians(-179.0)))
    mid = f.truth_at(0.01)
    # through 180 deg (1e-9 deg: float rounding of the wrap), not through 0
    assert abs(abs(math.degrees(mid.yaw_rad)) - 180.0) < 1e-9
    assert mid.heading_deg == pytest.approx(180.0, abs=1e-9)


def test_on_ground_comes_from_the_earlier_sample():
    f = TruthFeed()
    f.push(_truth(0.0, on_ground=True))
    f.push(_truth(0.02, on_ground=False))
    assert f.truth_at(0.019).on_ground is True


def test_late_evaluations_within_the_history_are_exact():
    f = TruthFeed(history=4)
    for k in range(6):
        f.push(_truth(0.02 * k, x=float(k)))
    # history 4 keeps samples 2..5: an ADC hold instant one step back is still exact
    assert f.truth_at(0.05).position_ned_m[0] == pytest.approx(2.5, abs=1e-12)
    assert f.stale_requests == 0
    f.truth_at(0.01)
    assert f.stale_requests == 1


def test_a_request_for_the_future_is_answered_with_the_newest_and_counted():
    f = TruthFeed()
    f.push(_truth(0.0))
    f.push(_truth(0.02, x=5.0))
    assert f.truth_at(0.03).position_ned_m[0] == 5.0
    assert f.future_requests == 1


def test_samples_must_move_forward():
    f = TruthFeed()
    f.push(_truth(0.02))
    with pytest.raises(ValueError, match="not after"):
        f.push(_truth(0.02))
    with pytest.raises(ValueError, match="truth mode"):
        TruthFeed("spline")


def test_contract_truth_rederives_the_extras_from_the_contract_fields():
    p = Plant(step_s=0.02)
    p.set_thrust(1.0, -0.5)
    p.advance_to(1.0)
    t = p.truth()
    c = contract_truth(t, (1.0, -0.5))
    for f in ("t_s", "position_ned_m", "yaw_rad", "specific_force_gondola_mps2", "on_ground", "heading_deg",
              "thrust_n"):
        assert getattr(c, f) == getattr(t, f), f
    # the quaternion from Euler angles equals the state's within rounding (1e-12), maybe negated
    dq = min(max(abs(a - b) for a, b in zip(c.quaternion, t.quaternion)),
             max(abs(a + b) for a, b in zip(c.quaternion, t.quaternion)))
    assert dq < 1e-12
    assert truth_from_fields(dataclasses.asdict(c), (1.0, -0.5)) == c


def _random_truth(rng, t):
    def v3():
        return tuple(float(x) for x in rng.normal(0.0, 3.0, 3))
    return Truth(t_s=t, position_ned_m=v3(), velocity_ned_mps=v3(),
                 roll_rad=float(rng.uniform(-math.pi, math.pi)), pitch_rad=float(rng.uniform(-1.5, 1.5)),
                 yaw_rad=float(rng.uniform(-math.pi, math.pi)), velocity_body_mps=v3(), rates_body_rps=v3(),
                 specific_force_gondola_mps2=v3(), air_velocity_gondola_body_mps=v3(), wind_ned_mps=v3(),
                 wind_ground_ned_mps=v3(), tether_tension_n=float(rng.uniform(0.0, 50.0)), on_ground=False,
                 heading_deg=0.0)


@pytest.mark.parametrize("mode", ["interpolated", "held"])
def test_a_component_reader_gives_the_whole_truth_s_field_to_the_bit_and_counts_alike(mode):
    """The devices' per-field path (one interpolated number) must be indistinguishable from
    truth_at: equal floats (==, no tolerance: the bench's runs must stay byte-identical), and
    the same requests, future and stale counts, also for repeated instants and instants outside
    the history."""
    import numpy as np
    from firmware_emu.bench.kernel.truth_feed import COMPONENT_FIELDS, VECTORS

    rng = np.random.default_rng(5)
    whole, parts = TruthFeed(mode), TruthFeed(mode)
    readers = {}
    for field in COMPONENT_FIELDS:
        readers[(field, None)] = parts.truth_at.component(field)
        if field in VECTORS:
            for i in range(3):
                readers[(field, i)] = parts.truth_at.component(field, i)
    keys = list(readers)
    for k in range(8):
        t = _random_truth(rng, 0.02 * k)
        whole.push(t)
        parts.push(t)
        # instants: inside the newest step, its ends, older steps, the future, before the history
        ts = [0.02 * k - 0.02 * float(x) for x in rng.uniform(0.0, 2.5, 12)] + [0.02 * k, 0.02 * k - 0.02,
                                                                                 0.02 * k + 0.001, -0.5]
        for t_s in ts:
            for repeat in range(2):
                if rng.random() < 0.3:          # a device asking for the whole Truth in between
                    assert parts.truth_at(t_s) == whole.truth_at(t_s)
                    continue
                field, i = keys[int(rng.integers(len(keys)))]
                want = getattr(whole.truth_at(t_s), field)
                if i is not None:
                    want = want[i]
                got = readers[(field, i)](t_s)
                assert got == want and type(got) is type(want), (field, i, t_s)
    assert (parts.requests, parts.future_requests, parts.stale_requests) == \
           (whole.requests, whole.future_requests, whole.stale_requests)
    assert parts.future_requests > 0 and parts.stale_requests > 0


def test_a_component_reader_names_a_field_it_cannot_read():
    f = TruthFeed()
    with pytest.raises(ValueError, match="on_ground"):
        f.truth_at.component("on_ground")
    with pytest.raises(ValueError, match=r"tether_tension_n\[0\]"):
        f.truth_at.component("tether_tension_n", 0)


def test_every_interpolated_field_lies_between_its_own_two_samples():
    """Each field is interpolated from its own samples (the flattened order cannot mix fields up):
    at the midpoint every vector element and scalar is the mean of the two samples, to float
    rounding (1e-12 on values of a few units)."""
    import numpy as np
    from firmware_emu.bench.kernel.truth_feed import SCALARS, VECTORS

    rng = np.random.default_rng(2)
    f = TruthFeed()
    a, b = _random_truth(rng, 0.0), _random_truth(rng, 0.02)
    f.push(a)
    f.push(b)
    mid = f.truth_at(0.01)
    for name in VECTORS:
        assert getattr(mid, name) == pytest.approx(
            tuple((x + y) / 2 for x, y in zip(getattr(a, name), getattr(b, name))), abs=1e-12), name
    for name in SCALARS:
        assert getattr(mid, name) == pytest.approx((getattr(a, name) + getattr(b, name)) / 2, abs=1e-12)


@pytest.mark.parametrize("mode", ["interpolated", "held"])
def test_a_fields_reader_gives_the_whole_truth_s_fields_to_the_bit_in_one_request(mode):
    """truth_at.components (the camera's pose): each field == the whole Truth's, one request
    per call, future and stale counted alike, also right after a whole Truth at that instant."""
    import numpy as np

    rng = np.random.default_rng(9)
    fields = ("position_ned_m", "roll_rad", "pitch_rad", "yaw_rad", "tether_tension_n")
    whole, parts = TruthFeed(mode), TruthFeed(mode)
    read = parts.truth_at.components(fields)
    for k in range(6):
        t = _random_truth(rng, 0.02 * k)
        whole.push(t)
        parts.push(t)
        for t_s in [0.02 * k - 0.02 * float(x) for x in rng.uniform(0.0, 2.5, 10)] + [0.02 * k + 0.01, -1.0]:
            if rng.random() < 0.3:
                assert parts.truth_at(t_s) == whole.truth_at(t_s)
            truth = whole.truth_at(t_s)
            got = read(t_s)
            assert got == tuple(getattr(truth, f) for f in fields), t_s
    assert (parts.requests, parts.future_requests, parts.stale_requests) == \
           (whole.requests, whole.future_requests, whole.stale_requests)
    assert parts.future_requests > 0 and parts.stale_requests > 0
