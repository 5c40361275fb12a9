"""Static equilibria: the vertical tether at rest, and the blow-down angle in steady wind."""
import math

import numpy as np
import pytest

from plant import AirshipParams, InitialState, Plant, PlantParams, TetherParams, derive
from plant.wind import ConstantWind


@pytest.mark.parametrize("model", ["elastic", "thesis"])
def test_tether_at_rest_is_vertical_with_tension_buoyancy_minus_weight(model):
    params = PlantParams(tether=TetherParams(length_m=20.0, model=model))
    plant = Plant(params, ConstantWind(0.0), InitialState())
    plant.advance_to(60.0)
    tr = plant.truth()
    d = derive(params.airship)
    x, y, z = tr.position_ned_m
    # Started at its static equilibrium, nothing moves it: 1e-6 m and 1e-6 of the tension are
    # integration round-off (the thesis model's tension jumps at eta = L, hence 1e-3 there).
    tol = 1e-6 if model == "elastic" else 1e-3
    assert math.hypot(x, y) < tol
    assert tr.tether_tension_n == pytest.approx(d.buoyancy_n - d.weight_n, rel=tol)


@pytest.mark.parametrize("model", ["elastic", "thesis"])
def test_tether_displaced_at_rest_swings_back_to_the_vertical_with_mean_tension_the_net_lift(model):
    # Swung 1.16 m (3.3 deg) off the vertical, rolled 5 deg and yawed 40, in still air: the pendulum
    # (0.26 rad/s) is damped only by quadratic drag, so its swing decays slowly (1.16 -> 0.29 m
    # in 300 s, measured); it swings about the vertical with tension = buoyancy - weight on average.
    params = PlantParams(tether=TetherParams(length_m=20.0, model=model))
    d = derive(params.airship)
    net_lift_n = d.buoyancy_n - d.weight_n
    direction = np.array([1.0, -0.5, -19.9])
    init = InitialState(position_ned_m=tuple(20.0 * direction / np.linalg.norm(direction)), roll_deg=5.0,
                        yaw_deg=40.0)
    plant = Plant(params, ConstantWind(0.0), init)
    rows = []
    for _ in range(round(300.0 / plant.step_s)):
        plant.step()
        tr = plant.truth()
        rows.append((tr.t_s, *tr.position_ned_m[:2], tr.tether_tension_n))
    t, x, y, tension = np.array(rows).T
    first, last = t <= 30.0, t > 200.0
    offset = np.hypot(x, y)
    assert offset[first].max() > 1.1
    assert offset[last].max() < 0.35 * offset[first].max()           # measured 0.25
    # the swing is about the vertical: its mean over ~4 periods, measured 5-8 mm
    assert abs(x[last].mean()) < 0.05 and abs(y[last].mean()) < 0.05
    if model == "elastic":
        # smooth: the mean is the net lift to measured 1e-5 of it (the swing adds m v^2 / L ~ 1e-3 N)
        assert tension[last].mean() == pytest.approx(net_lift_n, rel=1e-3)
    else:
        # The thesis's model chatters: slack inside L, |F| + 1000 N/m x stretch outside, so samples
        # jump between 0 and ~100 N (std 10-45 N). Only its mean is the net lift: measured within
        # 3.3 % over 100 s windows (the grid-point samples weight the two states unevenly).
        assert tension[last].std() > 5.0
        assert tension[last].mean() == pytest.approx(net_lift_n, rel=0.05)


@pytest.mark.parametrize("speed_mps", [1.0, 2.5, 4.0])
def test_blow_down_angle_satisfies_tan_theta_is_drag_over_net_lift(speed_mps):
    params = PlantParams(airship=AirshipParams(ballast_kg=2.25))
    plant = Plant(params, ConstantWind(speed_mps, 0.0), InitialState())
    plant.advance_to(400.0)           # 16 pendulum periods: the transient has decayed below 1e-3
    tr = plant.truth()
    x, y, z = tr.position_ned_m
    theta = math.atan2(math.hypot(x, y), -z)
    d = derive(params.airship)
    drag = 0.5 * 1.225 * speed_mps ** 2 * 0.05 * d.surface_area_m2     # eq 2.56 at alpha = 0
    assert math.tan(theta) == pytest.approx(drag / d.net_lift_n, rel=0.02)
    assert x < 0 and abs(y) < 1e-6          # blown downwind (south), straight
