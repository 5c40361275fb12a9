"""Where the yaw damping comes from: each term's share of table 5.1's pulses and of fig 2.8's decay.

    from plant.damping_budget import pulse_budget, sim1_budget
    pulse_budget(6.0)     # turned_deg, each term's angular impulse and its share
    sim1_budget()         # thesis-sim1's settling, each term's work on the yaw motion

A term's yaw moment along a flight is read from the derivative itself: with the mass matrix
M = M_rigid + M_A (eq 2.1), (M V_dot)_N is the sum of every term's yaw moment, so the derivative with
the term switched off, at the same state and inputs, gives that term's moment as
N_i = M[N] . (V_dot - V_dot without i), exactly (the terms add). Only the plant's public API is used
(scenarios, overrides, make_derivative, derive), so the same code measures any revision's plant
(benchmarks/yaw_damping_budget.py --rev).

- **Table 5.1** (thesis 5.1.1): in still air the airship turned 34, 50 and 100 deg after a 1.8 Nm
  yaw moment of 6, 11 and 20 s. The thesis commanded the moment and the motors took about 2 s to
  follow, so the pulse is applied as the rig's motors give it (firmware_emu/devices/motor.py and
  esc.py: the rotor speed follows the set point with a first-order lag of 4/3 s, the thrust goes
  with its square, 2.1 N at full speed forward and 75 % of that in reverse; the ground station asks
  1.8 Nm as 70 % forward on one motor and 100 % reverse on the other, 5.1): the constants are
  restated here because plant/ imports nothing of the rig's, and tests/e2e fly the same pulses
  through the rig itself. From rest the yaw moments' angular impulses add up to none
  (H = (J_zz + M_66) r + ... is zero at both ends), so each damping term's share of the stopping is
  its impulse over the motors' (`share`).
- **Fig 2.8** (thesis-sim1): 2 m/s across the hull, 20 m tether, 600 s; the settling is the yaw
  error's largest excursion in the last 20 % (`last_fifth_max_deg`); each term's work on the yaw
  motion, the integral of N_i r from 20 s (the tether taut, the swing begun) to the end, says
  which terms take the swing's energy out (negative) and which feed it.
"""
from __future__ import annotations

import math

from plant.config import load_scenario, plant_from_scenario
from plant.dynamics.equations import make_derivative
from plant.parameters import derive
from plant.plant import Plant

TABLE_5_1 = ((6.0, 34.0), (11.0, 50.0), (20.0, 100.0))   # pulse length s, turned deg
PULSE_SCENARIO = "thesis-yaw-pulse"
SIM1_SCENARIO = "thesis-sim1"

# The rig's motors (firmware_emu/devices/esc.py MotorParams defaults, motor.py) and the ground
# station's 1.8 Nm (groundstation/control/mixing.py): motor 1 (port) 70 % forward, motor 2 100 %
# reverse.
MOTOR_TAU_S = 2.0 / 1.5
MOTOR_MAX_THRUST_N = 2.1
MOTOR_REVERSE_EFFICIENCY = 0.75
PULSE_COMMANDS = (0.7, -1.0)

# (label, the overrides that switch the term off, or alternatives of them: the first the plant
# knows is used): the terms that can give a yaw moment
TERMS = (
    ("fins (eq 2.41-2.52)", ["airship.aero.fins=false"]),
    ("hull cross flow at the COV (eq 2.29-2.40)", ["airship.aero.hull_viscous=false"]),
    ("hull cross flow in rotation", ["airship.aero.hull_rotation=false"]),
    ("propellers", ["airship.aero.propellers=false"]),
    ("added-mass coupling (eq 2.15)", ["airship.aero.added_mass_coupling=false"]),
    ("tether", (['tether.model="none"', "tether.attachment_body_m=[0.0, 0.0, 0.0]"], ['tether.model="none"'])),
    ("residual N_r", ["airship.yaw_damping_nm_s_per_rad=0"]),
)


def motor_thrusts(t_s: float, length_s: float, start_s: float = 0.0) -> tuple[float, float]:
    """The two motors' thrusts (N) at t_s for a 1.8 Nm command held from start_s for length_s."""
    out = []
    for c in PULSE_COMMANDS:
        target = math.copysign(math.sqrt(abs(c)), c)      # speed for a thrust linear in the command
        tau = t_s - start_s
        if tau <= 0.0:
            n = 0.0
        elif tau <= length_s:
            n = target * (1.0 - math.exp(-tau / MOTOR_TAU_S))
        else:
            n = target * (1.0 - math.exp(-length_s / MOTOR_TAU_S)) * math.exp(-(tau - length_s) / MOTOR_TAU_S)
        thrust = MOTOR_MAX_THRUST_N * n * n
        out.append(thrust if n >= 0.0 else -MOTOR_REVERSE_EFFICIENCY * thrust)
    return out[0], out[1]


def _known(term_overrides, scenario: dict) -> bool:
    """Whether the plant knows the switch (an older revision may not have the term)."""
    from plant.config import ScenarioError
    try:
        plant_from_scenario(_with(scenario, term_overrides))
        return True
    except (ScenarioError, ValueError):
        return False


def _with(scenario: dict, overrides):
    from plant.config.files import apply_overrides
    import copy
    return apply_overrides(copy.deepcopy(scenario), list(overrides))


class _Moments:
    """Each term's yaw moment at a state: N_i = M[N] . (V_dot(all) - V_dot(without i))."""

    def __init__(self, scenario: dict):
        setup = plant_from_scenario(scenario)
        d = derive(setup.params.airship)
        m = d.mass_rigid + d.added_mass
        self.row = [float(x) for x in m[5]]
        self.full = make_derivative(setup.params)
        self.terms = []
        for label, overrides in TERMS:
            for choice in (overrides if isinstance(overrides, tuple) else (overrides,)):
                if _known(choice, scenario):
                    params = plant_from_scenario(_with(scenario, choice)).params
                    self.terms.append((label, make_derivative(params)))
                    break

    def at(self, state, t1, t2, wind):
        a = self.full(state, t1, t2, *wind)
        out = []
        for _, f in self.terms:
            b = f(state, t1, t2, *wind)
            out.append(sum(k * (x - y) for k, x, y in zip(self.row, a[7:13], b[7:13])))
        return out

    def total(self, state, t1, t2, wind):
        a = self.full(state, t1, t2, *wind)
        return sum(k * x for k, x in zip(self.row, a[7:13]))


def _wrap_deg(a: float) -> float:
    return (a + 180.0) % 360.0 - 180.0


def pulse_budget(length_s: float, overrides=(), duration_s: float = 120.0, step_s: float = 0.02,
                 lag: bool = True) -> dict:
    """Table 5.1's pulse of length_s on thesis-yaw-pulse's airship: the angle turned by duration_s,
    the peak yaw rate, and each term's angular impulse (N m s) and share of the motors'."""
    scenario = load_scenario(PULSE_SCENARIO, list(overrides))
    setup = plant_from_scenario(scenario)
    arm = setup.params.airship.motor_yaw_arm_m
    plant = Plant(setup.params, setup.wind, setup.initial, step_s=step_s)
    moments = _Moments(scenario)
    labels = [label for label, _ in moments.terms]
    impulse = [0.0] * len(labels)
    applied = 0.0
    turned, prev, peak = 0.0, plant.truth().heading_deg, 0.0
    n = round(duration_s / step_s)
    for k in range(n):
        t = k * step_s
        if lag:
            t1, t2 = motor_thrusts(t + 0.5 * step_s, length_s)   # held over the step: its middle
        else:
            t1, t2 = (0.9 / arm, -0.9 / arm) if t < length_s - 1e-9 else (0.0, 0.0)
        plant.set_thrust(t1, t2)
        s, w = plant.state, plant.wind.velocity_ned(t, -plant.state[2])
        for i, m in enumerate(moments.at(s, t1, t2, w)):
            impulse[i] += m * step_s          # the step's moment at its start (rectangle rule)
        applied += arm * (t1 - t2) * step_s
        plant.advance_to((k + 1) * step_s)
        tr = plant.truth()
        turned += _wrap_deg(tr.heading_deg - prev)
        prev = tr.heading_deg
        peak = max(peak, abs(tr.rates_body_rps[2]))
    return {"length_s": length_s, "turned_deg": turned, "peak_rate_deg_s": math.degrees(peak),
            "final_rate_deg_s": math.degrees(plant.state[12]), "applied_nms": applied,
            "impulse_nms": dict(zip(labels, impulse)),
            "share": {k: -v / applied for k, v in zip(labels, impulse)}}


def sim1_budget(overrides=(), duration_s: float = 600.0, step_s: float = 0.05, from_s: float = 20.0) -> dict:
    """thesis-sim1 (fig 2.8): the yaw error's largest excursion in each fifth of the flight and in
    its last fifth, and each term's work on the yaw motion (J) from from_s to the end."""
    scenario = load_scenario(SIM1_SCENARIO, list(overrides))
    setup = plant_from_scenario(scenario)
    plant = Plant(setup.params, setup.wind, setup.initial, step_s=step_s)
    moments = _Moments(scenario)
    labels = [label for label, _ in moments.terms]
    work = [0.0] * len(labels)
    wind_from = float(scenario["wind"].get("from_deg", 0.0))
    n = round(duration_s / step_s)
    fifths = [0.0] * 5
    errors = []
    for k in range(n):
        t = k * step_s
        s = plant.state
        if t >= from_s:
            w = plant.wind.velocity_ned(t, -s[2])
            for i, m in enumerate(moments.at(s, 0.0, 0.0, w)):
                work[i] += m * s[12] * step_s
        plant.advance_to((k + 1) * step_s)
        tr = plant.truth()
        e = _wrap_deg(wind_from - tr.heading_deg)
        errors.append(e)
        f = min(4, int(5 * (k + 1) / (n + 1e-9)))
        fifths[f] = max(fifths[f], abs(e))
    last = errors[len(errors) * 4 // 5:]
    return {"fifths_max_deg": fifths, "last_fifth_max_deg": max(map(abs, last)),
            "last_fifth_mean_deg": sum(last) / len(last), "work_j": dict(zip(labels, work))}
