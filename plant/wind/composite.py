"""A sum of wind models (e.g. a constant wind, Dryden turbulence and a gust)."""
from __future__ import annotations

from plant.wind.base import wind_is_rotational


class CompositeWind:
    def __init__(self, components):
        self.components = tuple(components)
        # rotational if any component is (Dryden's p_g, q_g, r_g); the others add no rotation
        self.rotational = any(wind_is_rotational(c) for c in self.components)
        self._kinds = tuple(wind_is_rotational(c) for c in self.components)

    def velocity_ned(self, t_s: float, altitude_m: float) -> tuple[float, float, float]:
        x = y = z = 0.0
        for c in self.components:
            a, b, d = c.velocity_ned(t_s, altitude_m)
            x += a
            y += b
            z += d
        return x, y, z

    def velocity_rotation_ned(self, t_s: float, altitude_m: float):
        """(vn, ve, vd, pn, pe, pd): the velocities summed in the components' order, as
        velocity_ned does, and the rotating components' angular velocities."""
        x = y = z = p = q = r = 0.0
        for c, rotating in zip(self.components, self._kinds):
            if rotating:
                a, b, d, e, f, g = c.velocity_rotation_ned(t_s, altitude_m)
                p += e
                q += f
                r += g
            else:
                a, b, d = c.velocity_ned(t_s, altitude_m)
            x += a
            y += b
            z += d
        return x, y, z, p, q, r
