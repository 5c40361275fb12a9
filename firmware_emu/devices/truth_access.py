"""One field of the plant's truth, for a device that needs only that.

`component_reader(truth_at, field, index=None)` is `fn(t_s) -> truth_at(t_s).<field>[index]`
(the whole field when index is None). When `truth_at` offers `component(field, index)` (the
bench's truth feed does: firmware_emu/bench/kernel/truth_feed.py), that is used: it interpolates the
one number instead of building a whole Truth (about 1 us instead of 6.7 us, for the ADC's 800
sensor evaluations per virtual second), with the same value to the bit and the same request
counts. Any other `truth_at(t_s) -> Truth` (a test's function) is read through the whole Truth.

`fields_reader(truth_at, fields)` is `fn(t_s) -> (truth_at(t_s).<field> for each field)`, a
tuple, through `truth_at.components(fields)` when offered: one request for a few fields at
one instant (the camera's pose: position and the three angles), without the whole Truth.
"""
from __future__ import annotations

from typing import Callable

__all__ = ["component_reader", "fields_reader"]


def component_reader(truth_at: Callable, field: str, index: int | None = None) -> Callable[[float], object]:
    component = getattr(truth_at, "component", None)
    if component is not None:
        return component(field, index)
    if index is None:
        return lambda t_s: getattr(truth_at(t_s), field)
    return lambda t_s: getattr(truth_at(t_s), field)[index]


def fields_reader(truth_at: Callable, fields: tuple[str, ...]) -> Callable[[float], tuple]:
    components = getattr(truth_at, "components", None)
    if components is not None:
        return components(tuple(fields))
    return lambda t_s: tuple([getattr(truth, f) for truth in (truth_at(t_s),) for f in fields])
