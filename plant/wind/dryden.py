"""Dryden turbulence, MIL-F-8785C low-altitude form (sec 3.7.2.1, 3.7.2.3; MIL-HDBK-1797 for
h < 1000 ft), as a random wind added to a mean wind: the three gust velocities and the three
rotational gust rates.

With h in feet (>= 10 ft) and W20 the mean wind at 20 ft:
  L_w = h,  L_u = L_v = h / (0.177 + 0.000823 h)^1.2
  sigma_w = 0.1 W20,  sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4
  H_u(s) = sigma_u sqrt(2 L_u / (pi V)) / (1 + (L_u/V) s)
  H_v(s) = sigma_v sqrt(L_v / (pi V)) (1 + sqrt(3) (L_v/V) s) / (1 + (L_v/V) s)^2, H_w alike,
u along the mean wind, v to its right, w down. The frozen pattern is carried past the (nearly
stationary) airship by the mean wind, so V is the mean wind speed (at least `min_advection_mps`).

The rotational gusts (sec 3.7.2.1; b the span, `span_m`), as one-sided spectra in rad/s
(sigma^2 = int_0^inf Phi(omega) d omega, omega = V Omega):
  Phi_p(omega) = sigma_w^2 / (V L_w) 0.8 (pi L_w / (4 b))^(1/3) / (1 + (4 b omega / (pi V))^2)
  Phi_q(omega) = (omega/V)^2 / (1 + (4 b omega / (pi V))^2) Phi_w(omega)
  Phi_r(omega) = (omega/V)^2 / (1 + (3 b omega / (pi V))^2) Phi_v(omega)
p_g is its own process; q_g and r_g are the gradients of w and v along the wind, d/dx = -(1/V) d/dt
for the frozen pattern (Taylor), averaged over the span by the first-order filters:
  q_g(s) = (s / V) / (1 + 4 b s / (pi V)) w(s),   r_g(s) = -(s / V) / (1 + 3 b s / (pi V)) v(s).
They are the air's angular velocity in the wind's axes, (p_g, q_g, r_g) = (dw/dy, -dw/dx, dv/dx)
(x along the wind, y to its right, z down): the rotation of the body relative to the air, omega - R^T
omega_g, is what moves the fins and the hull through the air as the gradients do (the air's local
velocity relative to a point r of the body is v_r + (omega - omega_g) x r). The signs follow from
that; the spectra are the specification's (tests/plant/test_dryden_spectra.py: Welch's estimate
against them).

Each filter is discretised exactly on its own grid of `sample_s` (Van Loan's method for the white
noise's covariance over a sample), started in its stationary state and scaled so that each
component's variance is exactly sigma^2. Between samples the wind is interpolated linearly, so it is
continuous. The rotational parts draw their own noise (a second generator), so u, v, w are the same
numbers with `rotational` on or off. The altitude that sets the scales is a parameter (the tethered
airship's altitude hardly changes), which keeps the wind a function of time alone.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm, solve_discrete_lyapunov

from plant.wind.sampled import SampledSequence

FT = 0.3048


def dryden_scales(altitude_m: float, w20_mps: float) -> tuple[float, float, float, float]:
    """(L_u = L_v, L_w) in metres and (sigma_u = sigma_v, sigma_w) in m/s at altitude_m."""
    h = max(altitude_m / FT, 10.0)
    f = 0.177 + 0.000823 * h
    sigma_w = 0.1 * w20_mps
    return h / f ** 1.2 * FT, h * FT, sigma_w / f ** 0.4, sigma_w


def _van_loan(a, b, dt):
    """(A_d, Q_d): the exact discretisation of x' = a x + b e, e unit white noise, over dt."""
    n = a.shape[0]
    m = expm(np.block([[-a, b @ b.T], [np.zeros((n, n)), a.T]]) * dt)
    ad = m[n:, n:].T
    qd = ad @ m[:n, n:]
    return ad, 0.5 * (qd + qd.T)


def _second_order(tau: float, dt: float, sigma: float):
    """Exact discretisation of (1 + sqrt3 tau s)/(1 + tau s)^2 driven by unit white noise."""
    a = np.array([[0.0, 1.0], [-1.0 / tau ** 2, -2.0 / tau]])
    b = np.array([[0.0], [1.0]])
    c = np.array([1.0 / tau ** 2, math.sqrt(3.0) / tau])
    ad, qd = _van_loan(a, b, dt)
    p = solve_discrete_lyapunov(ad, qd)
    c = c * sigma / math.sqrt(float(c @ p @ c))
    return ad, np.linalg.cholesky(qd), c, np.linalg.cholesky(p)


def _gradient(tau: float, dt: float, c, span_tau: float):
    """The span-filtered time derivative of the second-order filter's output c x:
    y' = (-y + c (A x + B e)) / span_tau, appended to the filter's two states and driven by the
    same noise e. Returns the third rows (of A_d and of the Cholesky factor of Q_d, whose first two
    rows are the second-order filter's own) and the stationary (P_yx P_xx^-1, sqrt of P_y|x).
    `c`: the filter's (scaled) output row."""
    a2 = np.array([[0.0, 1.0], [-1.0 / tau ** 2, -2.0 / tau]])
    b2 = np.array([[0.0], [1.0]])
    ca = c @ a2
    a = np.zeros((3, 3))
    a[:2, :2] = a2
    a[2, :2] = ca / span_tau
    a[2, 2] = -1.0 / span_tau
    b = np.array([[0.0], [1.0], [float(c @ b2[:, 0]) / span_tau]])
    ad, qd = _van_loan(a, b, dt)
    ad2, qd2 = _van_loan(a2, b2, dt)
    l2 = np.linalg.cholesky(qd2)
    # the third row of chol(Q_d) given its first two (= chol of the 2x2 block, as _second_order)
    l30 = float(qd[2, 0] / l2[0, 0])
    l31 = float((qd[2, 1] - l30 * l2[1, 0]) / l2[1, 1])
    l32 = math.sqrt(max(float(qd[2, 2]) - l30 * l30 - l31 * l31, 0.0))
    p = solve_discrete_lyapunov(ad, qd)
    gain = np.linalg.solve(p[:2, :2], p[:2, 2])              # E[y | x] = gain . x
    cond = math.sqrt(max(float(p[2, 2]) - float(p[2, :2] @ gain), 0.0))
    return ad[2].tolist(), (l30, l31, l32), gain.tolist(), cond


class DrydenTurbulence:
    """The turbulent part only (zero mean); add the mean wind with CompositeWind.

    `rotational` (default True) adds p_g, q_g, r_g over a span `span_m` (default 2.2 m, the fins'
    tip to tip: 2 x their semi-span b of eq 2.25, the airship's nearest thing to a wing span)."""

    def __init__(self, mean_speed_mps: float, from_deg: float, seed: int, altitude_m: float = 20.0,
                 w20_mps: float | None = None, sample_s: float = 0.05,
                 min_advection_mps: float = 0.5, rotational: bool = True, span_m: float = 2.2):
        if not sample_s > 0:
            raise ValueError(f"wind.sample_s: must be > 0, got {sample_s}")
        if mean_speed_mps < 0:
            raise ValueError(f"wind.speed_mps: must be >= 0, got {mean_speed_mps}")
        if not span_m > 0:
            raise ValueError(f"wind.span_m: must be > 0, got {span_m}")
        self.sample_s = sample_s
        self.from_deg = from_deg
        self.rotational = bool(rotational)
        w20 = mean_speed_mps if w20_mps is None else w20_mps
        lu, lw, su, sw = dryden_scales(altitude_m, w20)
        speed = max(mean_speed_mps, min_advection_mps)
        self.advection_mps = speed
        self.span_m = span_m
        # sigma_p^2 = int_0^inf Phi_p: (sigma_w^2 / (V L_w)) 0.8 (pi L_w / 4b)^(1/3) pi^2 V / (8 b)
        sp = sw * math.sqrt(0.8 * (math.pi * lw / (4.0 * span_m)) ** (1.0 / 3.0) * math.pi ** 2
                            / (8.0 * span_m * lw))
        self.scales = {"L_u_m": lu, "L_w_m": lw, "sigma_u_mps": su, "sigma_w_mps": sw,
                       "sigma_p_rps": sp}
        au = math.exp(-speed * sample_s / lu)              # exact AR(1) of the first-order H_u
        bu = su * math.sqrt(1.0 - au * au)
        fv = _second_order(lu / speed, sample_s, su)
        fw = _second_order(lw / speed, sample_s, sw)
        a = math.radians(from_deg)
        self._rot = (-math.cos(a), math.sin(a), -math.sin(a), -math.cos(a))   # (u, v) -> (north, east)

        rng0 = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
        state = {"u": su * float(rng0.standard_normal())}
        for name, (ad, lq, c, lp) in (("v", fv), ("w", fw)):
            state[name] = (lp @ rng0.standard_normal(2)).tolist()

        (v00, v01), (v10, v11) = fv[0].tolist()
        (vq00, vq01), (vq10, vq11) = fv[1].tolist()
        vc0, vc1 = fv[2].tolist()
        (w00, w01), (w10, w11) = fw[0].tolist()
        (wq00, wq01), (wq10, wq11) = fw[1].tolist()
        wc0, wc1 = fw[2].tolist()

        if self.rotational:
            # r_g = -(s/V)/(1 + 3b s/(pi V)) v, q_g = (s/V)/(1 + 4b s/(pi V)) w, p_g first order
            tr, tq, tp = 3.0 * span_m / (math.pi * speed), 4.0 * span_m / (math.pi * speed), 4.0 * span_m / (math.pi * speed)
            (y0, y1, y2), (ly0, ly1, ly2), gy, cy = _gradient(lu / speed, sample_s, fv[2], tr)
            (z0, z1, z2), (lz0, lz1, lz2), gz, cz = _gradient(lw / speed, sample_s, fw[2], tq)
            ap = math.exp(-sample_s / tp)
            bp = sp * math.sqrt(1.0 - ap * ap)
            kr, kq = -1.0 / speed, 1.0 / speed
            self.scales.update({"span_m": span_m})
            seeds = np.random.SeedSequence(seed).spawn(3)
            rng1 = np.random.default_rng(seeds[2])                 # the rotational parts' noise
            e = rng1.standard_normal(3).tolist()
            xv, xw = state["v"], state["w"]
            state["p"] = sp * e[0]
            state["yv"] = gy[0] * xv[0] + gy[1] * xv[1] + cy * e[1]
            state["yw"] = gz[0] * xw[0] + gz[1] * xw[1] + cz * e[2]

        def block(rng: np.random.Generator, n: int):
            noise = rng.standard_normal((n, 5)).tolist()
            u = state["u"]
            x0, x1 = state["v"]
            y0_, y1_ = state["w"]
            out = []
            if not self.rotational:
                for e0, e1, e2, e3, e4 in noise:
                    out.append((u, vc0 * x0 + vc1 * x1, wc0 * y0_ + wc1 * y1_))
                    u = au * u + bu * e0
                    x0, x1 = v00 * x0 + v01 * x1 + vq00 * e1, v10 * x0 + v11 * x1 + vq10 * e1 + vq11 * e2
                    y0_, y1_ = w00 * y0_ + w01 * y1_ + wq00 * e3, w10 * y0_ + w11 * y1_ + wq10 * e3 + wq11 * e4
            else:
                extra = rng1.standard_normal((n, 3)).tolist()
                pg, yv, yw = state["p"], state["yv"], state["yw"]
                for (e0, e1, e2, e3, e4), (e5, e6, e7) in zip(noise, extra):
                    out.append((u, vc0 * x0 + vc1 * x1, wc0 * y0_ + wc1 * y1_, pg, kq * yw, kr * yv))
                    u = au * u + bu * e0
                    pg = ap * pg + bp * e5
                    yv = y0 * x0 + y1 * x1 + y2 * yv + ly0 * e1 + ly1 * e2 + ly2 * e6
                    yw = z0 * y0_ + z1 * y1_ + z2 * yw + lz0 * e3 + lz1 * e4 + lz2 * e7
                    x0, x1 = v00 * x0 + v01 * x1 + vq00 * e1, v10 * x0 + v11 * x1 + vq10 * e1 + vq11 * e2
                    y0_, y1_ = w00 * y0_ + w01 * y1_ + wq00 * e3, w10 * y0_ + w11 * y1_ + wq10 * e3 + wq11 * e4
                state["p"], state["yv"], state["yw"] = pg, yv, yw
            state["u"], state["v"], state["w"] = u, (x0, x1), (y0_, y1_)
            return out

        self._samples = SampledSequence(block, np.random.SeedSequence(seed).spawn(2)[1])

    def sample_points(self, n: int) -> list[tuple]:
        """The first n samples, at t = k sample_s: (u, v, w) in wind axes, and (p_g, q_g, r_g)
        after them if `rotational` (for checking the spectra)."""
        self._samples[n]
        return [self._samples[k] for k in range(n)]

    def _at(self, t_s: float):
        x = max(t_s, 0.0) / self.sample_s
        k = int(math.floor(x))
        f = x - k
        return self._samples[k], self._samples[k + 1], f, 1.0 - f

    def components(self, t_s: float) -> tuple[float, float, float]:
        """(u, v, w) in wind axes (along the mean wind, to its right, down) at t_s."""
        a, b, f, g = self._at(t_s)
        return g * a[0] + f * b[0], g * a[1] + f * b[1], g * a[2] + f * b[2]

    def rotation_components(self, t_s: float) -> tuple[float, float, float]:
        """(p_g, q_g, r_g) in wind axes (rad/s) at t_s; zeros unless `rotational`."""
        if not self.rotational:
            return 0.0, 0.0, 0.0
        a, b, f, g = self._at(t_s)
        return g * a[3] + f * b[3], g * a[4] + f * b[4], g * a[5] + f * b[5]

    def velocity_ned(self, t_s: float, altitude_m: float) -> tuple[float, float, float]:
        u, v, w = self.components(t_s)
        c0, c1, c2, c3 = self._rot
        return c0 * u + c1 * v, c2 * u + c3 * v, w

    def velocity_rotation_ned(self, t_s: float, altitude_m: float):
        """The gust velocity and the air's angular velocity, both NED: (vn, ve, vd, pn, pe, pd)."""
        a, b, f, g = self._at(t_s)
        c0, c1, c2, c3 = self._rot
        u, v = g * a[0] + f * b[0], g * a[1] + f * b[1]
        if not self.rotational:
            return c0 * u + c1 * v, c2 * u + c3 * v, g * a[2] + f * b[2], 0.0, 0.0, 0.0
        p, q = g * a[3] + f * b[3], g * a[4] + f * b[4]
        return (c0 * u + c1 * v, c2 * u + c3 * v, g * a[2] + f * b[2],
                c0 * p + c1 * q, c2 * p + c3 * q, g * a[5] + f * b[5])
