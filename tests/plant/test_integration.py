"""The fixed-step RK4 plant against scipy's solve_ivp at rtol 1e-9, and the step/advance_to
contract: whole steps on a fixed grid, inputs held, deterministic."""
import math

import numpy as np
import pytest

from plant import InitialState, Plant, PlantParams
from plant.validation import compare_with_solve_ivp
from plant.wind import ConstantWind


@pytest.mark.parametrize("name, tol_m", [("thesis-sim2-4", 1e-5), ("thesis-sim3-thrust-0", 1e-5),
                                         ("thesis-sim3-yaw", 1e-5)])
def test_rk4_at_the_default_step_matches_solve_ivp(name, tol_m):
    # Measured 1e-7 m over 200 s at 50 ms on these smooth cases (docs/plant.md has the table over
    # the full scenarios); 1e-5 m leaves 100x margin for other machines' libm.
    r = compare_with_solve_ivp(name, 60.0)
    assert r["max_position_error_m"] < tol_m
    assert r["max_attitude_error_rad"] < tol_m


@pytest.mark.parametrize("change_s", [10.5, 10.52])
def test_a_thrust_step_between_whole_seconds_changes_both_sides_at_the_same_instant(change_s, tmp_path):
    # 2 N on each motor from 10.5 s (off the 1 s sample grid) or 10.52 s (off the 50 ms step grid:
    # the plant applies it from 10.55 s). Applied at different instants, the two sides differed by
    # 0.44 m; applied at the same grid point the step is a kink RK4 steps over exactly (inputs held
    # over a step), leaving the smooth-case error, 1e-7 m (same 1e-5 m bound and margin as above).
    f = tmp_path / "step.toml"
    f.write_text('[wind]\nspeed_mps = 2.0\n[[thrust.steps]]\nt_s = 0.0\nmotor1_n = 0.0\nmotor2_n = 0.0\n'
                 f'[[thrust.steps]]\nt_s = {change_s}\nmotor1_n = 2.0\nmotor2_n = 2.0\n')
    r = compare_with_solve_ivp(str(f), 20.0)
    assert r["max_position_error_m"] < 1e-5
    assert r["max_velocity_error_mps"] < 1e-5


def test_advance_to_stops_on_the_last_grid_point_at_or_before_t():
    p = Plant(step_s=0.05)
    p.advance_to(0.12)
    assert p.t_s == pytest.approx(0.10)
    p.advance_to(0.15)                       # on the grid (3 steps), despite 0.15/0.05 = 2.9999...
    assert p.t_s == pytest.approx(0.15)
    with pytest.raises(ValueError, match="before the plant's time"):
        p.advance_to(0.1)


def test_trajectory_does_not_depend_on_how_time_is_sliced():
    a, b = Plant(wind=ConstantWind(2.0, 45.0)), Plant(wind=ConstantWind(2.0, 45.0))
    a.set_thrust(1.0, 0.5)
    b.set_thrust(1.0, 0.5)
    a.advance_to(30.0)
    for k in range(1, 301):
        b.advance_to(k * 0.1 + 0.013)        # off-grid requests
    b.advance_to(30.0)
    assert a.state == b.state                # bit for bit


def test_thrust_is_held_until_the_next_call():
    p = Plant()
    p.set_thrust(2.0, 2.0)
    p.advance_to(10.0)
    assert p.truth().thrust_n == (2.0, 2.0)
    x_thrust = p.truth().position_ned_m[0]
    assert x_thrust > 0.1                   # pushed forward (north)


def test_set_yaw_moment_is_a_pure_yaw_moment():
    p = Plant()
    p.set_yaw_moment(1.8)
    assert p.truth().thrust_n == pytest.approx((1.5, -1.5))


def test_bad_inputs_are_refused_with_a_clear_message():
    with pytest.raises(ValueError, match="step_s"):
        Plant(step_s=0.0)
    with pytest.raises(ValueError, match="finite"):
        Plant().set_thrust(float("nan"), 0.0)


@pytest.mark.parametrize("angle_rad", [1e-12, 1e-9, 3e-8, 1e-4, 2.5])
def test_attitude_error_resolves_angles_far_below_the_arccos_floor(angle_rad):
    # 2 arccos(|q . q_ref|) returns 0 or 3e-8 rad for anything below ~3e-8 rad (arccos is flat at
    # 1); the vector-part form is exact to rounding, ~1e-16 relative to the quaternion, so an
    # angle of 1e-12 is resolved to 1e-4 of itself.
    from scipy.spatial.transform import Rotation
    from plant.validation import attitude_error_rad
    ref = Rotation.from_euler("zyx", [0.7, -0.2, 0.3])
    axis = np.array([0.3, -0.8, 0.5]) / np.linalg.norm([0.3, -0.8, 0.5])
    turned = ref * Rotation.from_rotvec(angle_rad * axis)
    as_scalar_first = lambda r: np.roll(r.as_quat(), 1)[None, :]        # noqa: E731
    # -q is the same attitude as q: the error must not see the sign
    for sign in (1.0, -1.0):
        err = attitude_error_rad(sign * as_scalar_first(turned), as_scalar_first(ref))[0]
        assert err == pytest.approx(angle_rad, rel=1e-4, abs=1e-15)
