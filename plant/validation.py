"""The plant's RK4 against scipy.integrate.solve_ivp (DOP853, rtol 1e-9, atol 1e-9 per state)
over a scenario: the same derivative, the same inputs, one sample a second."""
from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp

from plant.dynamics.equations import make_derivative
from plant.wind.base import wind_is_rotational
from plant.plant import DEFAULT_STEP_S
from plant.simulate import prepare, thrust_changes


def attitude_error_rad(q: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
    """The angle of the rotation from q_ref to q (rows of scalar-first quaternions, any norm).

    2 atan2(|vector part|, |scalar part|) of q_err = conj(q_ref) q: exact down to the last bit,
    where 2 arccos(|q . q_ref|) cannot resolve angles below ~3e-8 rad (arccos near 1 is flat:
    1 - cos(x/2) drops below the float spacing of 1)."""
    q = q / np.linalg.norm(q, axis=1)[:, None]
    q_ref = q_ref / np.linalg.norm(q_ref, axis=1)[:, None]
    a0, av = q_ref[:, 0], q_ref[:, 1:]
    b0, bv = q[:, 0], q[:, 1:]
    scalar = a0 * b0 + np.sum(av * bv, axis=1)
    vector = a0[:, None] * bv - b0[:, None] * av - np.cross(av, bv)
    return 2.0 * np.arctan2(np.linalg.norm(vector, axis=1), np.abs(scalar))


def compare_with_solve_ivp(scenario: str, duration_s: float | None = None, step_s: float = DEFAULT_STEP_S,
                           rtol: float = 1e-9, atol: float = 1e-9) -> dict:
    run = prepare(scenario, duration_s, step_s=step_s)
    plant, thrust = run.plant, run.thrust
    wind = plant.wind
    rotational = wind_is_rotational(wind)
    f = make_derivative(plant.params, rotational)
    sample = wind.velocity_rotation_ned if rotational else wind.velocity_ned
    t_end = int(run.duration_s)
    samples = np.arange(1, t_end + 1, dtype=float)

    s0 = np.array(plant.state)
    # Both sides change the thrust at the same grid instant (simulate.thrust_changes): the plant
    # holds an input over a step, so a change at 10.5 s on a 1 s sample grid or at 10.52 s on a
    # 50 ms step acts from the next grid point, and solve_ivp's pieces start there too.
    changes = [(n * step_s, pair) for n, pair in thrust_changes(thrust, step_s) if 0 < n * step_s < t_end]
    t0 = time.perf_counter()
    rk = []
    plant.set_thrust(*thrust.at(1e-9 * step_s))           # the value from step 0 on
    events = sorted([(t, 1, None) for t in samples] + [(t, 0, pair) for t, pair in changes],
                    key=lambda e: (e[0], e[1]))
    for t, is_sample, pair in events:
        plant.advance_to(t)
        if is_sample:
            rk.append(plant.state)
        else:
            plant.set_thrust(*pair)
    rk_wall = time.perf_counter() - t0

    # solve_ivp piecewise between the same change instants (inputs held, as in the plant)
    edges = [0.0] + [t for t, _ in changes] + [float(t_end)]
    pairs = [thrust.at(1e-9 * step_s)] + [pair for _, pair in changes]
    t0 = time.perf_counter()
    ref, nfev, s = [], 0, s0
    for (a, b), (t1, t2) in zip(zip(edges, edges[1:]), pairs):
        inside = samples[(samples > a) & (samples <= b)]
        t_eval = inside if inside.size and inside[-1] == b else np.append(inside, b)
        sol = solve_ivp(lambda t, y: f(y, t1, t2, *sample(t, -y[2])), (a, b), s,
                        method="DOP853", rtol=rtol, atol=atol, t_eval=t_eval)
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed on {scenario}: {sol.message}")
        ref.extend(sol.y.T[:inside.size])
        nfev += sol.nfev
        s = sol.y[:, -1]
    ivp_wall = time.perf_counter() - t0
    rk, ref = np.array(rk), np.array(ref)
    return {
        "scenario": scenario, "duration_s": float(t_end), "step_s": step_s,
        "max_position_error_m": float(np.max(np.linalg.norm(rk[:, :3] - ref[:, :3], axis=1))),
        "max_attitude_error_rad": float(np.max(attitude_error_rad(rk[:, 3:7], ref[:, 3:7]))),
        "max_velocity_error_mps": float(np.max(np.abs(rk[:, 7:10] - ref[:, 7:10]))),
        "rk4_wall_s": rk_wall, "solve_ivp_wall_s": ivp_wall, "solve_ivp_nfev": nfev,
    }
