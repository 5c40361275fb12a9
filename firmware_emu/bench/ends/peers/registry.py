"""Named in-process ground peers for `airship-emu run --peer NAME`.

A factory takes the Scenario and the flight log to write (a protocol.log.LogWriter or None) and
returns a peer with feed_radio / feed_camera / tick (slot.py). Built in:

- `groundstation`: the ground station's core (ground_station.py), for scenarios with a
  `[groundstation]` section (and `[[operator]]` actions);
- `scripted`: the scripted peer (scripted.py) for `[[script]]` scenarios;
- `auto` (the default): `scripted` when the scenario has `[[script]]` entries, else
  `groundstation` when it has a `[groundstation]` section, else `scripted` (which then sends
  nothing: the firmware's motor timeout holds the motors stopped).

A scripted scenario may still carry a `[groundstation]` section: the scripted peer states its
references for the summary's error statistics. Each peer refuses the other's action list
(`[[operator]]` is the ground station's, `[[script]]` the scripted peer's).
"""
from __future__ import annotations

from typing import Callable

from plant.config import ScenarioError

from firmware_emu.bench.ends.peers.scripted import ScriptedPeer, script_from_scenario

__all__ = ["register_peer", "make_peer", "peer_names", "resolve_peer_name"]

_FACTORIES: dict[str, Callable] = {}


def register_peer(name: str, factory: Callable) -> None:
    """`factory(scenario, log) -> peer`."""
    _FACTORIES[name] = factory


def peer_names() -> list[str]:
    return ["auto"] + sorted(_FACTORIES)


def resolve_peer_name(name: str, scenario) -> str:
    """The peer `auto` stands for in this scenario (other names unchanged)."""
    if name != "auto":
        return name
    if not scenario.script and "groundstation" in scenario.data:
        return "groundstation"
    return "scripted"


def make_peer(name: str, scenario, log=None):
    name = resolve_peer_name(name, scenario)
    try:
        factory = _FACTORIES[name]
    except KeyError:
        raise ValueError(f"--peer {name!r}: unknown peer (known: {', '.join(peer_names())})") from None
    return factory(scenario, log)


def _scripted(scenario, log):
    if scenario.data.get("operator"):
        raise ScenarioError("operator: [[operator]] actions are the ground station's; the scripted "
                            "peer sends [[script]] (use --peer groundstation)")
    from firmware_emu.bench.ends.peers.ground_station import stated_references
    return ScriptedPeer(script_from_scenario(scenario), stated_references(scenario))


def _ground_station(scenario, log):
    from firmware_emu.bench.ends.peers.ground_station import GroundStationPeer
    if scenario.script:
        raise ScenarioError("script: [[script]] is the scripted peer's; the ground station takes "
                            "[[operator]] actions (use --peer scripted, or drop one)")
    return GroundStationPeer(scenario, log=log)


register_peer("scripted", _scripted)
register_peer("groundstation", _ground_station)
