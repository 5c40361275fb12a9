"""The two tether models: unilateral (never pushes), slack below the length, the thesis's model
bounded in wind."""
import math

import numpy as np
import pytest

from plant import InitialState, Plant, PlantParams, TetherParams
from plant.dynamics.tether import make_tether
from plant.wind import ConstantWind


@pytest.mark.parametrize("model", ["elastic", "thesis"])
def test_slack_below_its_length(model):
    t = make_tether(model, 20.0, 1000.0, 60.0)
    assert t(0.0, 0.0, -19.99, 0.0, 0.0, -5.0, 0.0, 0.0, -50.0) == (0.0, 0.0, 0.0, 0.0)


def test_elastic_tether_pulls_towards_the_anchor_and_never_pushes():
    t = make_tether("elastic", 20.0, 1000.0, 60.0)
    fx, fy, fz, tension = t(0.0, 0.0, -20.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert tension == pytest.approx(100.0) and fz == pytest.approx(100.0)     # down, towards the anchor
    # stretched but moving in fast: the damper would push; a rope cannot
    assert t(0.0, 0.0, -20.01, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)[3] == 0.0


def test_thesis_tether_cancels_the_total_force_and_adds_its_stretch():
    t = make_tether("thesis", 20.0, 1000.0, 0.0)
    fx, fy, fz, tension = t(0.0, 0.0, -20.002, 0.0, 0.0, 0.0, 30.0, 0.0, -40.0)
    assert tension == pytest.approx(50.0 + 2.0)                               # eq 2.69: |F| + 1000 x 2 mm


def test_thesis_tether_model_stays_on_its_sphere_in_a_head_wind():
    params = PlantParams(tether=TetherParams(model="thesis"))
    p = Plant(params, ConstantWind(4.0, 0.0), InitialState())
    eta = []
    for k in range(1, 1201):
        p.advance_to(k * 0.1)
        eta.append(math.dist(p.truth().position_ned_m, (0.0, 0.0, 0.0)))
    eta = np.array(eta)
    # it chatters about eta = L (slack inside, |F| + stretch outside): measured 19.98-20.04 m over
    # 120 s at 4 m/s; bounds 0.1 m either side. It never drifts off.
    assert np.all(np.isfinite(eta))
    assert eta.min() > 19.9 and eta.max() < 20.1
    assert p.truth().position_ned_m[0] < -0.5                                  # blown downwind


def test_a_tether_at_the_gondola_holds_the_gondola_over_the_anchor_and_pulls_there():
    # a single line to the gondola (attachment (0, 0, r_gc)): at rest the COV sits r_gc above the
    # tether's end; in a steady head wind the tether leans and its forward pull, 1 m below the COV,
    # pitches the nose up (the moment r_a x F, as the motors' thrust below the COV does, eq 2.12);
    # at the COV (eq 2.71) it has no moment
    from plant import AirshipParams
    air = AirshipParams(ballast_kg=2.25)
    at_gondola = PlantParams(air, TetherParams(attachment_body_m=(0.0, 0.0, 1.0)))
    p = Plant(at_gondola, ConstantWind(0.0), InitialState(), step_s=0.02)
    x, y, z = p.state[:3]
    assert (x, y) == (0.0, 0.0) and z == pytest.approx(-(20.0 + 22.07 / 1000.0) - 1.0, abs=1e-3)
    p.advance_to(20.0)
    assert p.truth().tether_tension_n == pytest.approx(22.07, rel=1e-3)     # still the net lift
    pitch = {}
    for label, params in (("cov", PlantParams(air, TetherParams())), ("gondola", at_gondola)):
        p = Plant(params, ConstantWind(4.0, 0.0), InitialState(), step_s=0.05)
        p.advance_to(400.0)
        pitch[label] = math.degrees(p.truth().pitch_rad)
    # the pull's forward part (the drag, 2.9 N at 4 m/s) 1 m below the COV against the pendulum
    # (m g z_g = 135 N m/rad and the tether's own 22 N at 1 m): about a degree; measured 0.0 and
    # +0.58 deg
    assert abs(pitch["cov"]) < 0.01 and 0.3 < pitch["gondola"] < 1.2


def test_the_attachment_point_is_rejected_with_the_thesis_tether_model():
    from plant.parameters.checks import ParameterError
    with pytest.raises(ParameterError, match=r"^attachment_body_m: must be \[0, 0, 0\] unless model is"):
        TetherParams(model="thesis", attachment_body_m=(0.0, 0.0, 1.0))
