"""Wind models: each a deterministic function of time (and of a seed), in NED, m/s.

The wind's direction is where it blows *from* (meteorological; docs/architecture.md), so a wind
`from_deg = 0` of 3 m/s blows towards the south: (-3, 0, 0) NED. Random models draw their samples on
their own time grid from a numpy Generator, never on the integrator's calls, so the wind at time t is
the same whatever step the plant uses and whatever order it is asked in.
"""
from plant.wind.base import Wind, wind_is_rotational, wind_vector_ned
from plant.wind.constant import ConstantWind
from plant.wind.schedule import WindSchedule
from plant.wind.thesis_random import ThesisRandomWind
from plant.wind.dryden import DrydenTurbulence
from plant.wind.gust import OneMinusCosineGust
from plant.wind.composite import CompositeWind

__all__ = ["Wind", "wind_is_rotational", "wind_vector_ned", "ConstantWind", "WindSchedule", "ThesisRandomWind",
           "DrydenTurbulence", "OneMinusCosineGust", "CompositeWind"]
