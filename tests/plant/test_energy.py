"""With the dissipative aerodynamics off, no wind and an undamped tether, energy is conserved."""
import numpy as np
import pytest

from plant import AeroSwitches, AirshipParams, InitialState, Plant, PlantParams, TetherParams, derive
from plant.dynamics.kinematics import rotation_matrix
from plant.wind import ConstantWind


def energy(plant: Plant) -> float:
    s = plant.state
    a = plant.params.airship
    d = derive(a)
    nu = np.array(s[7:13])
    kinetic = 0.5 * nu @ (d.mass_rigid + d.added_mass) @ nu
    r = rotation_matrix(*s[3:7])
    z_com = s[2] + r[8] * d.com_below_cov_m
    potential = -d.weight_n * z_com + d.buoyancy_n * s[2]     # NED: gravity pulls to +z
    eta = float(np.linalg.norm(s[:3]))
    te = plant.params.tether
    spring = 0.5 * te.stiffness_n_per_m * max(eta - te.length_m, 0.0) ** 2
    return kinetic + potential + spring


@pytest.mark.parametrize("coupling", [False, True])
def test_energy_is_conserved_without_dissipation(coupling):
    # Added-mass coupling (eq 2.15) and the rigid-body terms (eq 2.9) do no work, so with them on
    # energy must still be conserved.
    aero = AeroSwitches(added_mass_coupling=coupling, hull_viscous=False, fins=False,
                        axial_drag=False, side_force=False, opposing_lift=False, hull_rotation=False,
                        propellers=False)
    params = PlantParams(airship=AirshipParams(aero=aero, ground_contact=False, yaw_damping_nm_s_per_rad=0.0),
                         tether=TetherParams(length_m=20.0, damping_ns_per_m=0.0))
    # swinging, rolling, pitching and yawing on a nearly taut tether, 6 cm past its length
    d = np.array([3.0, -2.0, -19.9])
    init = InitialState(position_ned_m=tuple(20.06 * d / np.linalg.norm(d)), roll_deg=10.0, pitch_deg=-5.0,
                        yaw_deg=30.0, velocity_body_mps=(0.5, 0.3, -0.05), rates_body_rps=(0.1, -0.05, 0.2))
    plant = Plant(params, ConstantWind(0.0), init, step_s=0.02)
    plant.set_thrust(0.0, 0.0)
    e0 = energy(plant)
    drift = []
    for t in range(10, 201, 10):
        plant.advance_to(t)
        drift.append(abs(energy(plant) - e0))
    # ~5 J swing between kinetic and potential. RK4 at 20 ms: measured 1.4e-4 J (coupling on,
    # tether always taut) and 5e-4 J (off: the tether goes slack at times, and each slack-taut
    # crossing costs O(h^2) locally); it falls as h^4-h^5 with the step. 2e-3 J leaves 4x margin;
    # a wrong term (e.g. a sign in eq 2.9 or 2.15) gives joules.
    assert max(drift) < 2e-3
