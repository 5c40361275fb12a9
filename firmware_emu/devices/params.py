"""Device parameters from a scenario's TOML tables: every key known, every type right, else an
error that names the field (`compass.heading_noise_deg: expected a number, got "low"`).

Each device's parameters are a frozen dataclass whose defaults are docs/architecture.md's; its
`from_table(table, section)` classmethod comes from `DeviceParams`. The conversion of a table
(types float, int, bool, str, `Literal[...]`, tuples, nested dataclasses) is the plant's
`plant.config.fields.build`, shared, so a scenario's errors read alike in every section. Range
rules live in each class's `check()`, which raises through `require(...)` (run at
construction), so those errors name the field too.
"""
from __future__ import annotations

from typing import Any, Mapping

from plant.config.errors import ScenarioError
from plant.config.fields import build       # the one TOML-table-to-dataclass converter

__all__ = ["ScenarioError", "DeviceParams", "build", "require", "MAX_LATENCY_S"]

# The bound of a link's latency (radio.latency_s, camera.latency_s): the longest timeout anywhere
# in the rig (gondola.motor_timeout_ms, at most 60 000 ms); a later byte shows nothing a 60 s
# one does not, and the line holds every byte in flight until then.
MAX_LATENCY_S = 60.0


def require(section: str, field: str, ok: bool, rule: str, value: Any) -> None:
    """Raise ScenarioError `section.field: rule, got value` unless `ok`."""
    if not ok:
        where = f"{section}.{field}" if section else field
        shown = f'"{value}"' if isinstance(value, str) else repr(value)
        raise ScenarioError(f"{where}: {rule}, got {shown}")


class DeviceParams:
    """Mixin for the frozen parameter dataclasses: loading and a range check at construction."""

    def __post_init__(self) -> None:
        self.check("")

    def check(self, section: str) -> None:  # pragma: no cover - overridden where ranges matter
        pass

    @classmethod
    def from_table(cls, table: Mapping[str, Any] | None, section: str):
        """From a scenario table (None or missing = all defaults)."""
        return build(cls, {} if table is None else table, section)
