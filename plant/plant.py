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

from plant.dynamics.control import thrust_pair_for_yaw_moment
from plant.dynamics.equations import make_derivative
from plant.dynamics.kinematics import euler_from_quaternion, quaternion_from_euler
from plant.initial import InitialState
from plant.integrator import normalise_quaternion, rk4_step
from plant.parameters import PlantParams
from plant.truth import Truth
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
        self._f = make_derivative(self.params)
        self._n = 0
        self._t1 = self._t2 = 0.0
        x, y, z = self.initial.resolved_position(self.params)
        i = self.initial
        q = quaternion_from_euler(math.radians(i.roll_deg), math.radians(i.pitch_deg), math.radians(i.yaw_deg))
        self._s = [x, y, z, *q, *map(float, i.velocity_body_mps), *map(float, i.rates_body_rps)]
        self._w0 = self._wind_at(0.0)

    # --- inputs ---
    def set_thrust(self, motor1_n: float, motor2_n: float) -> None:
        """Motor thrusts along +x body (N), held constant until the next call. Motor 1 is port."""
        if not (math.isfinite(motor1_n) and math.isfinite(motor2_n)):
            raise ValueError(f"set_thrust: thrusts must be finite, got {motor1_n}, {motor2_n}")
        self._t1, self._t2 = float(motor1_n), float(motor2_n)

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
        return tuple(self._s)

    def _wind_at(self, t_s: float):
        return self.wind.velocity_ned(t_s, -self._s[2])

    def step(self) -> None:
        h = self.step_s
        t = self._n * h
        wm = self._wind_at(t + 0.5 * h)
        w1 = self._wind_at((self._n + 1) * h)
        s = rk4_step(self._f, self._s, h, self._t1, self._t2, self._w0, wm, w1)
        self._s = normalise_quaternion(s)
        self._n += 1
        self._w0 = w1
        if not all(map(math.isfinite, s)):
            raise FloatingPointError(f"plant state is not finite at t = {self.t_s:.3f} s: {s}")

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
        x, y, z, q0, q1, q2, q3, u, v, wv, p, q, r = s
        ud, vd, wd, pd, qd, rd = aux["accel_body"]
        a = self.params.airship
        rc = a.gondola_distance_m
        g = a.gravity_mps2
        # R^T e_z: the down direction in body axes
        gx, gy, gz = 2.0 * (q1 * q3 - q0 * q2), 2.0 * (q2 * q3 + q0 * q1), 1.0 - 2.0 * (q1 * q1 + q2 * q2)
        # acceleration of the gondola point (0, 0, rc): v_dot + w x v + w_dot x r + w x (w x r)
        wxv = (q * wv - r * v, r * u - p * wv, p * v - q * u)
        wdxr = (qd * rc, -pd * rc, 0.0)
        wxr = (q * rc, -p * rc, 0.0)
        wxwxr = (q * wxr[2] - r * wxr[1], r * wxr[0] - p * wxr[2], p * wxr[1] - q * wxr[0])
        acc = (ud + wxv[0] + wdxr[0] + wxwxr[0], vd + wxv[1] + wdxr[1] + wxwxr[1],
               wd + wxv[2] + wdxr[2] + wxwxr[2])
        f = (acc[0] - g * gx, acc[1] - g * gy, acc[2] - g * gz)
        # wind in body axes: R^T w
        r11 = 1.0 - 2.0 * (q2 * q2 + q3 * q3)
        r12 = 2.0 * (q1 * q2 - q0 * q3)
        r13 = 2.0 * (q1 * q3 + q0 * q2)
        r21 = 2.0 * (q1 * q2 + q0 * q3)
        r22 = 1.0 - 2.0 * (q1 * q1 + q3 * q3)
        r23 = 2.0 * (q2 * q3 - q0 * q1)
        wb = (r11 * w[0] + r21 * w[1] + gx * w[2], r12 * w[0] + r22 * w[1] + gy * w[2],
              r13 * w[0] + r23 * w[1] + gz * w[2])
        air = (wb[0] - (u + wxr[0]), wb[1] - (v + wxr[1]), wb[2] - (wv + wxr[2]))
        roll, pitch, yaw = euler_from_quaternion(q0, q1, q2, q3)
        contact_depth = z + gz * rc
        return Truth(
            t_s=t, position_ned_m=(x, y, z), velocity_ned_mps=(ds[0], ds[1], ds[2]),
            roll_rad=roll, pitch_rad=pitch, yaw_rad=yaw,
            velocity_body_mps=(u, v, wv), rates_body_rps=(p, q, r),
            specific_force_gondola_mps2=f, air_velocity_gondola_body_mps=air,
            wind_ned_mps=tuple(w), wind_ground_ned_mps=self.wind.velocity_ned(t, self.ground_wind_altitude_m),
            tether_tension_n=aux["tether_tension_n"],
            on_ground=a.ground_contact and contact_depth >= -1e-3,
            heading_deg=math.degrees(yaw) % 360.0, thrust_n=(self._t1, self._t2),
            quaternion=(q0, q1, q2, q3),
        )
