"""The plant: the airship on its tether in wind, advanced by fixed RK4 steps.

    plant = Plant(params, wind, initial)
    plant.set_thrust(motor1_n, motor2_n)     # held until the next call
    plant.advance_to(t_s)                    # whole steps up to the last grid point <= t_s
    truth = plant.truth()

Time is a whole number of steps times `step_s` (no accumulated rounding). advance_to(t) stops at
the last grid point at or before t (within 1e-9 of a step), so the trajectory never depends on how
the caller slices time; truth().t_s says where the plant is. A thrust set between grid points
takes effect from the next step.
"""
from __future__ import annotations

import math
from math import copysign, fsum, isfinite

from plant.dynamics.control import thrust_pair_for_yaw_moment
from plant.dynamics.equations import derivative_closure, derivative_with_extras
from plant.dynamics.kinematics import quaternion_from_euler
from plant.dynamics.specialise import specialise
from plant.initial import InitialState
from plant.integrator import make_rk4_step
from plant.parameters import PlantParams
from plant.truth import Truth, build_truth, make_measures
from plant.wind.base import wind_is_rotational
from plant.wind.constant import ConstantWind

DEFAULT_STEP_S = 0.05   # RK4; error vs solve_ivp in docs/plant.md


class Plant:
    def __init__(self, params: PlantParams | None = None, wind=None, initial: InitialState | None = None,
                 step_s: float = DEFAULT_STEP_S, ground_wind_altitude_m: float = 2.0):
        if not (step_s > 0 and math.isfinite(step_s)):
            raise ValueError(f"step_s: must be > 0, got {step_s}")
        self.params = params or PlantParams()
        self.wind = wind if wind is not None else ConstantWind()
        self.initial = initial or InitialState()
        self.initial.check_above_ground(self.params)
        self.step_s = float(step_s)
        self.ground_wind_altitude_m = ground_wind_altitude_m
        # a wind with rotational gusts (Dryden's p_g, q_g, r_g) gives 6 numbers a sample, the others 3
        rotational = wind_is_rotational(self.wind)
        self._sample = self.wind.velocity_rotation_ned if rotational else self.wind.velocity_ned
        full = derivative_with_extras(self.params, rotational)
        f = derivative_closure(self.params, full, rotational)
        self._f = specialise(f)                     # = make_derivative(params, rotational)
        self._rk4 = make_rk4_step(f, self.step_s, rotational)   # f inlined at its four stages
        a = self.params.airship
        self._measures = specialise(make_measures(full, a.gondola_distance_m, a.gravity_mps2, rotational))
        self._n = 0
        self._t1 = self._t2 = 0.0
        self._k1 = None     # f at (state, thrust, wind) as truth() computed it: the next step's k1
        x, y, z = self.initial.resolved_position(self.params)
        i = self.initial
        q = quaternion_from_euler(math.radians(i.roll_deg), math.radians(i.pitch_deg), math.radians(i.yaw_deg))
        self._s = (x, y, z, *q, *map(float, i.velocity_body_mps), *map(float, i.rates_body_rps))
        self._w0 = self._wind_at(0.0)
        self._ground_contact = a.ground_contact

    # --- inputs ---
    def set_thrust(self, motor1_n: float, motor2_n: float) -> None:
        """Motor thrusts along +x body (N), held constant until the next call. Motor 1 is port."""
        if not (math.isfinite(motor1_n) and math.isfinite(motor2_n)):
            raise ValueError(f"set_thrust: thrusts must be finite, got {motor1_n}, {motor2_n}")
        t1, t2 = float(motor1_n), float(motor2_n)
        if self._k1 is not None and (t1 != self._t1 or t2 != self._t2 or (t1 == 0.0 and copysign(1.0, t1) != copysign(1.0, self._t1))
                                     or (t2 == 0.0 and copysign(1.0, t2) != copysign(1.0, self._t2))):
            self._k1 = None     # computed with another thrust (0.0 and -0.0 differ here too)
        self._t1, self._t2 = t1, t2

    def set_yaw_moment(self, moment_nm: float) -> None:
        """A pure yaw moment (positive = nose clockwise from above) as the thrust pair
        (M/2a, -M/2a), a = the motors' yaw arm: no net force and no pitch moment (eq 2.12)."""
        self.set_thrust(*thrust_pair_for_yaw_moment(moment_nm, self.params.airship.motor_yaw_arm_m))

    # --- time ---
    @property
    def t_s(self) -> float:
        return self._n * self.step_s

    @property
    def state(self) -> tuple[float, ...]:
        """(x, y, z, q0, q1, q2, q3, u, v, w, p, q, r)."""
        return self._s

    def _wind_at(self, t_s: float):
        return self._sample(t_s, -self._s[2])

    def step(self) -> None:
        self._run(1)

    def advance_to(self, t_s: float) -> None:
        """Step until the plant is at the last grid point at or before t_s."""
        target = math.floor(t_s / self.step_s + 1e-9)
        if target < self._n:
            raise ValueError(f"advance_to: t_s = {t_s} is before the plant's time {self.t_s}")
        if target > self._n:
            self._run(target - self._n)

    def _run(self, steps: int) -> None:
        """`steps` RK4 steps, the inputs held; the wind at t, t + h/2, t + h of each, at the
        altitude the step starts from."""
        h = self.step_s
        n = self._n
        s = self._s
        t1, t2 = self._t1, self._t2
        rk4 = self._rk4
        velocity_ned = self._sample
        w0 = self._w0
        k1 = self._k1
        self._k1 = None
        for n in range(n, n + steps):
            altitude_m = -s[2]
            wm = velocity_ned(n * h + 0.5 * h, altitude_m)
            w1 = velocity_ned((n + 1) * h, altitude_m)
            s = rk4(s, t1, t2, w0, wm, w1, k1)
            k1 = None
            self._s, self._n, self._w0 = s, n + 1, w1
            w0 = w1
            try:
                finite = isfinite(fsum(s))      # all finite, unless the exact sum overflows:
            except OverflowError:
                finite = False
            if not (finite or all(map(isfinite, s))):   # then each is asked
                raise FloatingPointError(f"plant state is not finite at t = {self.t_s:.3f} s: {list(s)}")

    # --- outputs ---
    def truth(self) -> Truth:
        s = self._s
        t = self._n * self.step_s
        w = self._w0
        m = self._measures(s, self._t1, self._t2, w)
        self._k1 = m[:13]                   # the next step's k1 while the thrust stays
        roll, pitch, yaw = m[20:23]
        return build_truth({
            "t_s": t, "position_ned_m": s[0:3], "velocity_ned_mps": m[0:3],
            "roll_rad": roll, "pitch_rad": pitch, "yaw_rad": yaw,
            "velocity_body_mps": s[7:10], "rates_body_rps": s[10:13],
            "specific_force_gondola_mps2": m[14:17], "air_velocity_gondola_body_mps": m[17:20],
            "wind_ned_mps": tuple(w[:3]), "wind_ground_ned_mps": self.wind.velocity_ned(t, self.ground_wind_altitude_m),
            "tether_tension_n": m[13], "on_ground": self._ground_contact and m[23] >= -1e-3,
            "heading_deg": math.degrees(yaw) % 360.0, "thrust_n": (self._t1, self._t2),
            "quaternion": s[3:7]})
