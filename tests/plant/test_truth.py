"""The truth the sensors see: its fields, and what they read in simple, known situations."""
import dataclasses
import math

import numpy as np
import pytest

from plant import InitialState, Plant, PlantParams, TetherParams, Truth
from plant.wind import ConstantWind

CONTRACT = ["t_s", "position_ned_m", "velocity_ned_mps", "roll_rad", "pitch_rad", "yaw_rad",
            "velocity_body_mps", "rates_body_rps", "specific_force_gondola_mps2",
            "air_velocity_gondola_body_mps", "wind_ned_mps", "wind_ground_ned_mps",
            "tether_tension_n", "on_ground"]


def test_truth_has_the_fields_of_the_architecture_contract():
    names = [f.name for f in dataclasses.fields(Truth)]
    assert names[:len(CONTRACT)] == CONTRACT


def test_accelerometer_at_rest_level_reads_minus_g():
    tr = Plant().truth()
    assert tr.specific_force_gondola_mps2 == pytest.approx((0.0, 0.0, -9.81), abs=1e-9)


def test_anemometer_at_rest_reads_the_wind_in_body_axes():
    # heading east (90 deg) in a 3 m/s wind from the east: the air comes at the nose, -x body
    plant = Plant(wind=ConstantWind(3.0, 90.0), initial=InitialState(yaw_deg=90.0))
    tr = plant.truth()
    assert tr.air_velocity_gondola_body_mps == pytest.approx((-3.0, 0.0, 0.0), abs=1e-12)
    assert tr.heading_deg == pytest.approx(90.0)
    assert tr.wind_ground_ned_mps == pytest.approx(tr.wind_ned_mps)


def test_slack_tether_has_zero_tension_and_ground_contact_is_reported():
    p = Plant(initial=InitialState(on_ground=True))
    tr = p.truth()
    assert tr.on_ground and tr.tether_tension_n == 0.0
    p.advance_to(5.0)
    tr = p.truth()
    assert not tr.on_ground and tr.position_ned_m[2] < -2.0      # lifted off
    assert tr.tether_tension_n == 0.0                            # still below 20 m


def test_heavier_than_air_airship_rests_on_the_ground():
    from plant import AirshipParams
    params = PlantParams(airship=AirshipParams(ballast_kg=6.0))     # 15 N heavier than air
    p = Plant(params, ConstantWind(1.0, 0.0), InitialState(on_ground=True))
    p.advance_to(30.0)
    tr = p.truth()
    assert tr.on_ground
    # friction holds it (mu N ~ 9 N against ~0.5 N of drag): less than 5 cm of drift
    assert math.hypot(*tr.position_ned_m[:2]) < 0.05


def _gondola_track(plant, steps):
    """(gondola position NED, body-to-NED rotation, truth) now and after each of steps - 1 steps."""
    from scipy.spatial.transform import Rotation
    rc = plant.params.airship.gondola_distance_m
    out = []
    for k in range(steps):
        if k:
            plant.step()
        s = plant.state
        rot = Rotation.from_quat([s[4], s[5], s[6], s[3]]).as_matrix()      # scalar-last in scipy
        out.append((np.array(s[:3]) + rot @ np.array([0.0, 0.0, rc]), rot, plant.truth()))
    return out


def test_gondola_specific_force_and_air_velocity_match_finite_differences_of_its_track():
    # Rolling, pitching, yawing and translating in free flight (no tether, no ground: a smooth
    # state), with thrust and a crosswind. The gondola's acceleration is v_dot + w x v + w_dot x r
    # + w x (w x r), its air velocity R^T wind - (v + w x r); both against central differences of
    # the gondola's NED track, computed from the state alone (scipy's rotation, not the plant's).
    from plant import AirshipParams
    from plant.dynamics.equations import make_derivative
    params = PlantParams(airship=AirshipParams(ground_contact=False), tether=TetherParams(model="none"))
    init = InitialState(position_ned_m=(0.0, 0.0, -30.0), roll_deg=12.0, pitch_deg=-8.0, yaw_deg=30.0,
                        velocity_body_mps=(1.2, 0.4, -0.3), rates_body_rps=(0.5, -0.4, 0.6))
    h = 1e-3
    p = Plant(params, ConstantWind(3.0, 250.0), init, step_s=h)
    p.set_thrust(2.0, 0.5)
    p.advance_to(0.2)
    (x0, _, _), (x1, rot, tr), (x2, _, _) = _gondola_track(p, 3)
    accel_ned = (x2 - 2.0 * x1 + x0) / h ** 2
    velocity_ned = (x2 - x0) / (2.0 * h)
    force_fd = rot.T @ (accel_ned - np.array([0.0, 0.0, params.airship.gravity_mps2]))
    air_fd = rot.T @ (np.array(tr.wind_ned_mps) - velocity_ned)
    # Each term a slip could drop is large here: |w x (w x r)| 0.18 m/s^2, |w_dot x r| 2.8 m/s^2,
    # |w x r| 0.33 m/s.
    w = np.array(tr.rates_body_rps)
    r = np.array([0.0, 0.0, params.airship.gondola_distance_m])
    aux = {}
    make_derivative(params)(list(p.state), 2.0, 0.5, *tr.wind_ned_mps, aux=aux)
    w_dot = np.array(aux["accel_body"][3:])
    assert np.linalg.norm(np.cross(w, np.cross(w, r))) > 0.15 and np.linalg.norm(np.cross(w, r)) > 0.3
    assert np.linalg.norm(np.cross(w_dot, r)) > 1.0
    # Central differences at 1 ms: truncation h^2/12 |x''''| and h^2/6 |x'''| plus the second
    # difference's rounding, 4 eps |x| / h^2 ~ 3e-8 m/s^2 at 30 m: measured 2.8e-6 m/s^2 and
    # 7.9e-7 m/s, quartering as h halves. 1e-4 leaves 35x margin and is 1800x below the smallest
    # term checked.
    assert np.array(tr.specific_force_gondola_mps2) == pytest.approx(force_fd, abs=1e-4)
    assert np.array(tr.air_velocity_gondola_body_mps) == pytest.approx(air_fd, abs=1e-4)


def test_forward_thrust_is_a_nose_up_pitch_moment_eq_2_12():
    # eq 2.12: the motors sit 0.65 m below the COV (+z body) and push along +x, so their moment
    # r x F = (0, 0, 0.65) x (T, 0, 0) = (0, +0.65 T, 0): positive M, nose up. Motor 1 (port,
    # y = -0.6) gives N = +0.6 T1: nose to starboard. The motors' generalised force is recovered
    # from the dynamics: at the same state, (M_RB + M_A) times the change of acceleration.
    from plant.dynamics.equations import make_derivative
    from plant.parameters import derive
    params = PlantParams()
    f = make_derivative(params)
    d = derive(params.airship)
    state = Plant(params).state
    acc = []
    for t1, t2 in ((0.0, 0.0), (1.5, 1.5), (1.0, 0.0)):
        aux = {}
        f(state, t1, t2, 0.0, 0.0, 0.0, aux=aux)
        acc.append(np.array(aux["accel_body"]))
    mass = d.mass_rigid + d.added_mass
    both, port = mass @ (acc[1] - acc[0]), mass @ (acc[2] - acc[0])
    # tolerance: the accelerations' rounding, 1e-15 relative, through a matrix of ~50 kg
    assert both == pytest.approx([3.0, 0.0, 0.0, 0.0, 0.65 * 3.0, 0.0], abs=1e-9)
    assert port == pytest.approx([1.0, 0.0, 0.0, 0.0, 0.65, 0.6], abs=1e-9)
