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
from math import copysign, isfinite

from plant.dynamics.control import thrust_pair_for_yaw_moment
from plant.dynamics.equations import derivative_closure
from plant.dynamics.kinematics import euler_from_rotation, quaternion_from_euler, rotation_matrix
from plant.dynamics.specialise import specialise
from plant.initial import InitialState
from plant.integrator import make_rk4_step
from plant.parameters import PlantParams
from plant.truth import Truth, build_truth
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
        f = derivative_closure(self.params)
        self._f = specialise(f)                     # = make_derivative(params)
        self._rk4 = make_rk4_step(f, self.step_s)   # f inlined at its four stages
        self._n = 0
        self._t1 = self._t2 = 0.0
        self._k1 = None     # f at (state, thrust, wind) as truth() computed it: the next step's k1
        x, y, z = self.initial.resolved_position(self.params)
        i = self.initial
        q = quaternion_from_euler(math.radians(i.roll_deg), math.radians(i.pitch_deg), math.radians(i.yaw_deg))
        self._s = (x, y, z, *q, *map(float, i.velocity_body_mps), *map(float, i.rates_body_rps))
        self._w0 = self._wind_at(0.0)
        a = self.params.airship
        self._rc, self._g, self._ground_contact = a.gondola_distance_m, a.gravity_mps2, a.ground_contact

    # --- inputs ---
    def set_thrust(self, motor1_n: float, motor2_n: float) -> None:
        """Motor thrusts along +x body (N), held constant until the next call. Motor 1 is port."""
        if not (math.isfinite(motor1_n) and math.isfinite(motor2_n)):
            raise ValueError(f"set_thrust: thrusts must be finite, got {motor1_n}, {motor2_n}")
        t1, t2 = float(motor1_n), float(motor2_n)
        if self._k1 is not None and not (t1 == self._t1 and t2 == self._t2 and copysign(1.0, t1) ==
                                         copysign(1.0, self._t1) and copysign(1.0, t2) == copysign(1.0, self._t2)):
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
        return self.wind.velocity_ned(t_s, -self._s[2])

    def step(self) -> None:
        h = self.step_s
        n = self._n
        s = self._s
        altitude_m = -s[2]
        velocity_ned = self.wind.velocity_ned
        w0x, w0y, w0z = self._w0
        wmx, wmy, wmz = velocity_ned(n * h + 0.5 * h, altitude_m)
        w1 = velocity_ned((n + 1) * h, altitude_m)
        w1x, w1y, w1z = w1
        s = self._rk4(s, self._t1, self._t2, w0x, w0y, w0z, wmx, wmy, wmz, w1x, w1y, w1z, self._k1)
        self._s = s
        self._k1 = None
        self._n = n + 1
        self._w0 = w1
        if not all(map(isfinite, s)):
            raise FloatingPointError(f"plant state is not finite at t = {self.t_s:.3f} s: {list(s)}")

    def advance_to(self, t_s: float) -> None:
        """Step until the plant is at the last grid point at or before t_s."""
        target = math.floor(t_s / self.step_s + 1e-9)
        if target < self._n:
            raise ValueError(f"advance_to: t_s = {t_s} is before the plant's time {self.t_s}")
        step = self.step
        for _ in range(target - self._n):
            step()

    # --- outputs ---
    def truth(self) -> Truth:
        s = self._s
        t = self.t_s
        w = self._w0
        aux: dict = {}
        ds = self._f(s, self._t1, self._t2, *w, aux=aux)
        self._k1 = ds                       # the next step's k1 while the thrust stays
        x, y, z, q0, q1, q2, q3, u, v, wv, p, q, r = s
        ud, vd, wd, pd, qd, rd = aux["accel_body"]
        rc = self._rc
        g = self._g
        # R, body -> NED; its last row R^T e_z is the down direction in body axes
        r11, r12, r13, r21, r22, r23, gx, gy, gz = rotation_matrix(q0, q1, q2, q3)
        # acceleration of the gondola point (0, 0, rc): v_dot + w x v + w_dot x r + w x (w x r),
        # the vectors' components as locals (x, y, z); w_dot x r and w x r have z = 0.0
        wxv_x, wxv_y, wxv_z = q * wv - r * v, r * u - p * wv, p * v - q * u
        wdxr_x, wdxr_y = qd * rc, -pd * rc
        wxr_x, wxr_y = q * rc, -p * rc
        wxwxr_x, wxwxr_y, wxwxr_z = q * 0.0 - r * wxr_y, r * wxr_x - p * 0.0, p * wxr_y - q * wxr_x
        f = (ud + wxv_x + wdxr_x + wxwxr_x - g * gx, vd + wxv_y + wdxr_y + wxwxr_y - g * gy,
             wd + wxv_z + 0.0 + wxwxr_z - g * gz)
        # wind in body axes: R^T w
        wn, we, wdown = w
        air = (r11 * wn + r21 * we + gx * wdown - (u + wxr_x), r12 * wn + r22 * we + gy * wdown - (v + wxr_y),
               r13 * wn + r23 * we + gz * wdown - (wv + 0.0))
        roll, pitch, yaw = euler_from_rotation(r11, r21, gx, gy, gz)
        return build_truth({
            "t_s": t, "position_ned_m": (x, y, z), "velocity_ned_mps": (ds[0], ds[1], ds[2]),
            "roll_rad": roll, "pitch_rad": pitch, "yaw_rad": yaw,
            "velocity_body_mps": (u, v, wv), "rates_body_rps": (p, q, r),
            "specific_force_gondola_mps2": f, "air_velocity_gondola_body_mps": air,
            "wind_ned_mps": tuple(w), "wind_ground_ned_mps": self.wind.velocity_ned(t, self.ground_wind_altitude_m),
            "tether_tension_n": aux["tether_tension_n"],
            "on_ground": self._ground_contact and z + gz * rc >= -1e-3,
            "heading_deg": math.degrees(yaw) % 360.0, "thrust_n": (self._t1, self._t2),
            "quaternion": (q0, q1, q2, q3)})
